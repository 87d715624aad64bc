// Headless-Chromium check of a page `duet report` wrote: it loads with no console
// error, uncaught exception or network request (browser.cjs), sets window.duetReport.ready
// with the expected number of charts, every chart holds a rendered SVG with marks, the
// transition heat-map has states² cells, the PCA chart one outline a state and one line per
// drawn transition, and every still decodes. One page load.
// Usage: node report_check.cjs PAGE.html CHARTS STATES TRANSITIONS STILLS
'use strict';
const { checkPage } = require('./browser.cjs');

const [file, charts, states, transitions, stills] = process.argv.slice(2);
const expectedCharts = Number(charts);
const n = Number(states);

checkPage(file, async (page, report) => {
  await page.waitForFunction(() => window.duetReport && (window.duetReport.ready || window.duetReport.error), null, { timeout: 60000 });
  const state = await page.evaluate(() => window.duetReport);
  report.expect(state.ready === true, `window.duetReport.ready (got ${JSON.stringify(state)})`);
  report.expect(state.charts === expectedCharts, `window.duetReport.charts = ${expectedCharts} (got ${state.charts})`);
  const found = await page.evaluate(() => {
    const charts = [...document.querySelectorAll('.duet-chart')];
    const count = (root, selector) => (root ? root.querySelectorAll(selector).length : -1);
    const kind = (k) => document.querySelector(`.duet-chart[data-kind="${k}"]`);
    return {
      containers: charts.length,
      // Every chart: an <svg> with at least one drawn mark item.
      marks: charts.map((c) => count(c.querySelector('svg'), 'g.role-mark path, g.role-mark line, g.role-mark text')),
      svgs: charts.map((c) => (c.querySelector('svg') ? 1 : 0)),
      heatCells: count(kind('transition'), 'g.mark-rect.role-mark path'),
      ellipses: count(kind('pca'), 'g.mark-line.role-mark path'),
      rules: count(kind('pca'), 'g.mark-rule.role-mark line'),
      stills: [...document.querySelectorAll('.gallery img')].map((img) => img.complete && img.naturalWidth > 0),
      iframes: document.querySelectorAll('iframe.viewer').length,
    };
  });
  report.expect(found.containers === expectedCharts, `${expectedCharts} chart containers (got ${found.containers})`);
  found.svgs.forEach((s, i) => report.expect(s === 1, `chart ${i} has an svg`));
  found.marks.forEach((m, i) => report.expect(m > 0, `chart ${i} has drawn marks (got ${m})`));
  if (n > 0) {
    report.expect(found.heatCells === n * n, `heat-map has ${n * n} cells (got ${found.heatCells})`);
    report.expect(found.ellipses === n, `PCA chart has ${n} ellipse outlines (got ${found.ellipses})`);
    report.expect(found.rules === Number(transitions), `PCA chart has ${transitions} transition lines (got ${found.rules})`);
  }
  report.expect(found.stills.length === Number(stills), `${stills} stills (got ${found.stills.length})`);
  found.stills.forEach((ok, i) => report.expect(ok, `still ${i} decoded`));
});
