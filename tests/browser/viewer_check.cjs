// Headless-Chromium check of a page `duet view` wrote (run by
// tests/cli/view_cli_test.cpp): it loads with no console error or network request, the canvas
// draws both figures where duetViewer.project() says (pixels differ from the background; corners
// do not), scrubbing the range input changes the frame, its label and the pixels of a joint
// that moves, clicking the error curve seeks, and play advances frames.
//
// usage: node viewer_check.cjs PAGE MOVING_PERSON MOVING_POINT SCRUB_TO [SCREENSHOT.png]
'use strict';
const { checkPage } = require('./browser.cjs');

const [page, movingPerson, movingPoint, scrubTo, screenshot] = process.argv.slice(2);
const person = Number(movingPerson);
const point = Number(movingPoint);
const target = Number(scrubTo);

// The WebGL canvas (preserveDrawingBuffer) copied into a 2D canvas; RGB at CSS pixel (x, y).
async function pixels(p, where) {
  return p.evaluate((spots) => {
    const gl = document.querySelector('.dv-stage canvas');
    const copy = document.createElement('canvas');
    copy.width = gl.width;
    copy.height = gl.height;
    const ctx = copy.getContext('2d');
    ctx.drawImage(gl, 0, 0);
    const scale = gl.width / gl.clientWidth;
    return spots.map(({ x, y }) => {
      const d = ctx.getImageData(Math.round(x * scale), Math.round(y * scale), 1, 1).data;
      return [d[0], d[1], d[2]];
    });
  }, where);
}

const distance = (a, b) => Math.abs(a[0] - b[0]) + Math.abs(a[1] - b[1]) + Math.abs(a[2] - b[2]);

checkPage(page, async (p, report) => {
  await p.waitForFunction(() => window.duetViewer && window.duetViewer.ready, null, { timeout: 30000 });
  const info = await p.evaluate(() => ({
    frameCount: window.duetViewer.frameCount,
    background: window.duetViewer.background,
    people: DUET_DATA.people.map((q) => ({ points: q.points.length, colour: q.colour })),
    frames: DUET_DATA.frames,
    width: document.querySelector('.dv-stage canvas').clientWidth,
    height: document.querySelector('.dv-stage canvas').clientHeight,
  }));
  report.expect(info.frameCount === info.frames, `frameCount ${info.frameCount} is DUET_DATA.frames ${info.frames}`);
  report.expect(info.people.length === 2, `two people, got ${info.people.length}`);

  // Both figures are drawn: the pixel at every projected joint is not the background, and has
  // its person's hue (A blue: b > r; B orange: r > b).
  const projected = await p.evaluate(
    (people) => people.map((q, k) => Array.from({ length: q.points }, (_, i) => window.duetViewer.project(k, i))),
    info.people,
  );
  for (let k = 0; k < projected.length; ++k) {
    const spots = projected[k].filter((s) => s !== null);
    report.expect(spots.length === info.people[k].points, `person ${k}: every joint projects (${spots.length})`);
    const inside = spots.filter((s) => s.x >= 0 && s.y >= 0 && s.x < info.width && s.y < info.height);
    report.expect(inside.length === spots.length, `person ${k}: every joint inside the canvas`);
    const colours = await pixels(p, inside);
    const drawn = colours.filter((c) => distance(c, info.background) > 40).length;
    report.expect(drawn === colours.length, `person ${k}: ${drawn} of ${colours.length} joint pixels differ from the background`);
    const hue = colours.filter((c) => (k === 0 ? c[2] - c[0] > 40 : c[0] - c[2] > 40)).length;
    report.expect(hue === colours.length, `person ${k}: ${hue} of ${colours.length} joint pixels have the person's colour`);
  }
  const corners = await pixels(p, [
    { x: 3, y: 3 },
    { x: info.width - 4, y: 3 },
  ]);
  for (const c of corners)
    report.expect(distance(c, info.background) <= 6, `a top corner is the background ${info.background}, got ${c}`);

  // Scrubbing: the range input's 'input' event sets the frame, the label and moves the joint.
  const before = await p.evaluate(([k, i]) => window.duetViewer.project(k, i), [person, point]);
  await p.evaluate((f) => {
    const range = document.querySelector('.dv-range');
    range.value = String(f);
    range.dispatchEvent(new Event('input', { bubbles: true }));
  }, target);
  const after = await p.evaluate(([k, i]) => ({
    frame: window.duetViewer.frame,
    label: document.querySelector('.dv-label').textContent,
    at: window.duetViewer.project(k, i),
  }), [person, point]);
  report.expect(after.frame === target, `scrubbed to frame ${target}, viewer is at ${after.frame}`);
  report.expect(after.label.startsWith(`frame ${target} /`), `the label says frame ${target}: '${after.label}'`);
  const moved = Math.hypot(after.at.x - before.x, after.at.y - before.y);
  report.expect(moved > 20, `the moving joint moved ${moved.toFixed(1)} px on screen`);
  const [oldPlace, newPlace] = await pixels(p, [before, after.at]);
  report.expect(newPlace[2] - newPlace[0] > 40, `the moving joint is drawn at its new place: ${newPlace}`);
  report.expect(oldPlace[2] - oldPlace[0] < 40, `its old place no longer shows A: ${oldPlace}`);

  // Clicking the error curve seeks to the frame under the mouse.
  const over = await p.$('.u-over');
  report.expect(over !== null, 'the error curve is drawn');
  if (over) {
    const box = await over.boundingBox();
    const seekTo = 10;
    await p.mouse.click(box.x + (box.width * seekTo) / (info.frameCount - 1), box.y + box.height / 2);
    await p.mouse.move(box.x + box.width / 2, box.y - 40); // away again: the cursor follows the player
    const frame = await p.evaluate(() => window.duetViewer.frame);
    report.expect(Math.abs(frame - seekTo) <= 1, `a click on the curve at frame ${seekTo} seeks to ${frame}`);
  }

  if (screenshot) await p.screenshot({ path: screenshot });

  // Play advances the frame; the button pauses it again.
  const start = await p.evaluate(() => window.duetViewer.frame);
  await p.click('.dv-play');
  const advanced = await p
    .waitForFunction((f) => window.duetViewer.frame !== f, start, { timeout: 15000 })
    .then(() => true, () => false);
  report.expect(advanced, 'play advances the frame');
  report.expect(await p.evaluate(() => window.duetViewer.playing), 'the play button starts playback');
  await p.click('.dv-play');
  const paused = await p.evaluate(() => window.duetViewer.frame);
  await p.waitForTimeout(300);
  const still = await p.evaluate(() => window.duetViewer.frame);
  report.expect(paused === still, `pause holds the frame (${paused} then ${still})`);
});
