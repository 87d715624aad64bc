// The browser viewer of `duet view` (docs/cli.md §Pages): plays two people (A real, B generated)
// in 3D with three.js from the page's DUET_DATA, with play/pause, a timeline scrubber, an orbit
// camera and the error curve (uPlot) under it. Everything is bundled into the page: no network.
//
// DUET_DATA = {title, fps, frames, note?, people: [{name, colour, points: [names],
//   bones: [[i, j], …], frames: [[x, y, z, …] per frame, mm, world +Y up, null = missing]}],
//   errors?: {label, series: [{name, values: [mm or null per frame]}]}}
//
// For tests, window.duetViewer = {ready, frameCount, frame, setFrame(i), play(), pause(),
// playing, project(person, point) -> {x, y} CSS px of the canvas or null, background: [r,g,b]}.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
// uPlot's stylesheet as text (esbuild's built-in import-attribute loader): the exact CSS of the
// pinned uPlot, with no copy to drift and no extra esbuild flags in cmake/DuetWeb.cmake.
import uplotCss from 'uplot/dist/uPlot.min.css' with { type: 'text' };
import { viewerCss } from './viewer/style.js';
import { createErrorPlot } from './viewer/plot.js';

const MM = 0.001; // the scene is in metres: mm coordinates would strain near/far planes
const BACKGROUND = '#eef1f5';
const JOINT_RADIUS = 0.032;
const BONE_RADIUS = 0.019;
const FLOOR_SIZE = 60; // m, whole metres so the texture's 1 m cells line up with the world

function addStyle(text) {
  const style = document.createElement('style');
  style.textContent = text;
  document.head.appendChild(style);
}

function element(tag, className, parent, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}

function hexToRgb(hex) {
  const c = new THREE.Color(hex);
  const s = c.getStyle(THREE.SRGBColorSpace); // "rgb(r,g,b)"
  return s.match(/\d+/g).slice(0, 3).map(Number);
}

// The point p of a flat frame array in scene metres, or null when missing.
function pointOf(frame, p, out) {
  const x = frame[3 * p];
  const y = frame[3 * p + 1];
  const z = frame[3 * p + 2];
  if (x == null || y == null || z == null) return null;
  return out.set(x * MM, y * MM, z * MM);
}

// Bounds of every present point (sampling at most ~600 frames of long clips), the mean position
// of each person, and the floor height (the lowest point).
function sceneBounds(people, frameCount) {
  const box = new THREE.Box3();
  const step = Math.max(1, Math.floor(frameCount / 600));
  const v = new THREE.Vector3();
  const means = people.map((person) => {
    const sum = new THREE.Vector3();
    let n = 0;
    for (let f = 0; f < frameCount; f += step) {
      const frame = person.frames[f];
      for (let p = 0; p < person.points.length; ++p) {
        if (!pointOf(frame, p, v)) continue;
        box.expandByPoint(v);
        sum.add(v);
        ++n;
      }
    }
    return n > 0 ? sum.divideScalar(n) : null;
  });
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, 0, -1), new THREE.Vector3(1, 1.8, 1));
  return { box, means };
}

// One person: a sphere per point and a cylinder per bone, sharing geometry and one material.
class Figure {
  constructor(person, scene, sphere, cylinder, shadowTexture) {
    this.person = person;
    const colour = new THREE.Color(person.colour);
    this.material = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.55, metalness: 0.05 });
    this.boneMaterial = new THREE.MeshStandardMaterial({
      color: colour.clone().lerp(new THREE.Color('#ffffff'), 0.25),
      roughness: 0.6,
      metalness: 0.0,
    });
    this.joints = person.points.map(() => {
      const mesh = new THREE.Mesh(sphere, this.material);
      mesh.scale.setScalar(JOINT_RADIUS);
      scene.add(mesh);
      return mesh;
    });
    this.bones = person.bones.map(() => {
      const mesh = new THREE.Mesh(cylinder, this.boneMaterial);
      scene.add(mesh);
      return mesh;
    });
    // A soft round shadow under the person keeps the figure on the ground without a shadow map.
    this.shadow = new THREE.Mesh(
      new THREE.PlaneGeometry(1, 1),
      new THREE.MeshBasicMaterial({ map: shadowTexture, transparent: true, depthWrite: false, opacity: 0.55 }),
    );
    this.shadow.rotation.x = -Math.PI / 2;
    this.shadow.scale.setScalar(0.9);
    this.shadow.renderOrder = -1;
    scene.add(this.shadow);
    this.positions = person.points.map(() => new THREE.Vector3());
    this.present = person.points.map(() => false);
  }

  show(f, floorY) {
    const frame = this.person.frames[f];
    const centre = new THREE.Vector3();
    let n = 0;
    this.joints.forEach((mesh, p) => {
      const ok = pointOf(frame, p, this.positions[p]) !== null;
      this.present[p] = ok;
      mesh.visible = ok;
      if (ok) {
        mesh.position.copy(this.positions[p]);
        centre.add(this.positions[p]);
        ++n;
      }
    });
    const up = new THREE.Vector3(0, 1, 0);
    const dir = new THREE.Vector3();
    this.bones.forEach((mesh, b) => {
      const [i, j] = this.person.bones[b];
      if (!this.present[i] || !this.present[j]) {
        mesh.visible = false;
        return;
      }
      const a = this.positions[i];
      const c = this.positions[j];
      dir.subVectors(c, a);
      const length = dir.length();
      mesh.visible = length > 1e-6;
      if (!mesh.visible) return;
      mesh.position.addVectors(a, c).multiplyScalar(0.5);
      mesh.quaternion.setFromUnitVectors(up, dir.divideScalar(length));
      mesh.scale.set(BONE_RADIUS, length, BONE_RADIUS);
    });
    this.shadow.visible = n > 0;
    if (n > 0) {
      centre.divideScalar(n);
      this.shadow.position.set(centre.x, floorY + 0.002, centre.z);
    }
  }
}

// The ground: a large plane with a 1 m grid (0.5 m minor lines) in a repeating texture, fading
// into the background with the scene's fog. A plane rather than THREE.GridHelper: grid lines
// that pass under the camera vanished in headless Chromium's SwiftShader, triangles clip well.
function floorMesh(renderer) {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = 256;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#e4e8ee';
  ctx.fillRect(0, 0, 256, 256);
  ctx.fillStyle = '#ccd3dc';
  ctx.fillRect(127, 0, 2, 256);
  ctx.fillRect(0, 127, 256, 2);
  ctx.fillStyle = '#b3bcc8';
  ctx.fillRect(0, 0, 256, 3);
  ctx.fillRect(0, 0, 3, 256);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  texture.wrapS = texture.wrapT = THREE.RepeatWrapping;
  texture.repeat.set(FLOOR_SIZE, FLOOR_SIZE);
  texture.anisotropy = renderer.capabilities.getMaxAnisotropy();
  const mesh = new THREE.Mesh(
    new THREE.PlaneGeometry(FLOOR_SIZE, FLOOR_SIZE),
    new THREE.MeshBasicMaterial({ map: texture, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 }),
  );
  mesh.rotation.x = -Math.PI / 2;
  return mesh;
}

function shadowTexture() {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = 64;
  const ctx = canvas.getContext('2d');
  const g = ctx.createRadialGradient(32, 32, 0, 32, 32, 32);
  g.addColorStop(0, 'rgba(20,30,45,0.55)');
  g.addColorStop(0.6, 'rgba(20,30,45,0.18)');
  g.addColorStop(1, 'rgba(20,30,45,0)');
  ctx.fillStyle = g;
  ctx.fillRect(0, 0, 64, 64);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  return texture;
}

// Places the camera so every figure is in view: looking across the line between the first two
// people (A on the left), from slightly above; straight along −Z for one person.
function frameCamera(camera, controls, bounds) {
  const { box, means } = bounds;
  const centre = box.getCenter(new THREE.Vector3());
  const up = new THREE.Vector3(0, 1, 0);
  let view = new THREE.Vector3(0, 0, 1);
  const [a, b] = means;
  if (a && b) {
    const across = new THREE.Vector3(b.x - a.x, 0, b.z - a.z);
    if (across.length() > 0.2) {
      view = new THREE.Vector3(-across.z, 0, across.x).normalize();
      // Seen from +view, the camera's right is up × view; A must lie to the left of the centre.
      const right = new THREE.Vector3().crossVectors(up, view);
      if (new THREE.Vector3().subVectors(a, centre).dot(right) > 0) view.negate();
    }
  }
  const elevation = THREE.MathUtils.degToRad(14);
  view.multiplyScalar(Math.cos(elevation)).addScaledVector(up, Math.sin(elevation)).normalize();
  const right = new THREE.Vector3().crossVectors(up, view).normalize();
  const camUp = new THREE.Vector3().crossVectors(view, right).normalize();
  const tanV = Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
  const tanH = tanV * camera.aspect;
  let distance = 0.5;
  const corner = new THREE.Vector3();
  for (let k = 0; k < 8; ++k) {
    corner.set(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z);
    corner.sub(centre);
    const depth = corner.dot(view); // towards the camera
    distance = Math.max(distance, depth + Math.abs(corner.dot(right)) / tanH, depth + Math.abs(corner.dot(camUp)) / tanV);
  }
  distance *= 1.12;
  camera.position.copy(centre).addScaledVector(view, distance);
  camera.near = Math.max(0.01, distance / 200);
  camera.far = distance * 50;
  camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
}

function formatTime(seconds) {
  return seconds < 60 ? `${seconds.toFixed(2)} s` : `${Math.floor(seconds / 60)}:${(seconds % 60).toFixed(1).padStart(4, '0')}`;
}

function start(data) {
  addStyle(uplotCss);
  addStyle(viewerCss);
  const people = data.people || [];
  const frameCount = people.length > 0
    ? Math.max(0, Math.min(data.frames ?? Infinity, ...people.map((p) => p.frames.length)))
    : 0;
  const fps = data.fps > 0 ? data.fps : 30;

  const root = document.getElementById('duet-viewer') || element('div', '', document.body);
  root.className = 'dv-app';
  const head = element('header', 'dv-head', root);
  element('h1', '', head, data.title || 'duet viewer');
  const legend = element('div', 'dv-people', head);
  people.forEach((person) => {
    const item = element('span', 'dv-person', legend);
    element('span', 'dv-swatch', item).style.background = person.colour;
    element('span', '', item, person.name);
  });
  if (data.note) element('div', 'dv-note', root, data.note);
  const stage = element('div', 'dv-stage', root);
  const canvas = element('canvas', '', stage);
  canvas.tabIndex = 0;
  canvas.setAttribute('aria-label', '3D view of the two people; drag to orbit, scroll to zoom');
  element('div', 'dv-hint', stage, 'drag: orbit · right-drag: pan · wheel: zoom · space: play');
  const controlsBar = element('div', 'dv-controls', root);
  const playButton = element('button', 'dv-play', controlsBar, '▶');
  playButton.type = 'button';
  playButton.title = 'play (space)';
  playButton.setAttribute('aria-label', 'play');
  const range = element('input', 'dv-range', controlsBar);
  range.type = 'range';
  range.min = '0';
  range.max = String(Math.max(0, frameCount - 1));
  range.step = '1';
  range.value = '0';
  range.setAttribute('aria-label', 'frame');
  const label = element('span', 'dv-label', controlsBar);
  const speed = element('select', 'dv-speed', controlsBar);
  speed.title = 'playback speed';
  for (const s of [0.25, 0.5, 1, 2]) {
    const option = element('option', '', speed, `${s}×`);
    option.value = String(s);
    if (s === 1) option.selected = true;
  }
  let plot = null;
  if (data.errors && data.errors.series && data.errors.series.length > 0 && frameCount > 0) {
    const box = element('div', 'dv-plot', root);
    element('div', 'dv-plot-title', box, 'error per frame — click or drag to seek');
    const holder = element('div', '', box);
    plot = createErrorPlot(holder, data.errors, frameCount, (f) => setFrame(f));
  }

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
  scene.add(new THREE.HemisphereLight('#ffffff', '#b9c0c9', 1.6));
  const sun = new THREE.DirectionalLight('#ffffff', 1.8);
  sun.position.set(2, 5, 3);
  scene.add(sun);

  const bounds = sceneBounds(people, frameCount);
  // The floor is under the lowest point — unless the clips are upper bodies only (hhi's 8
  // joints span ~0.7 m): then it is where the feet of a 1.75 m person with that head would be.
  const span = bounds.box.max.y - bounds.box.min.y;
  const floorY = span < 1.2 ? Math.min(bounds.box.min.y, bounds.box.max.y - 1.75) : bounds.box.min.y;
  const centre = bounds.box.getCenter(new THREE.Vector3());
  const floor = floorMesh(renderer);
  floor.position.set(Math.round(centre.x), floorY, Math.round(centre.z));
  scene.add(floor);

  const sphere = new THREE.SphereGeometry(1, 20, 14);
  const cylinder = new THREE.CylinderGeometry(1, 1, 1, 14, 1);
  const shadow = shadowTexture();
  const figures = people.map((person) => new Figure(person, scene, sphere, cylinder, shadow));

  const controls = new OrbitControls(camera, canvas);
  controls.enableDamping = true;
  controls.dampingFactor = 0.12;

  let frame = 0;
  let playing = false;
  let clockStart = 0; // performance.now() at which `clockFrame` was shown
  let clockFrame = 0;
  let needsRender = true;

  function resize() {
    const w = Math.max(1, stage.clientWidth);
    const h = Math.max(1, stage.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    needsRender = true;
    if (plot) plot.resize();
  }

  function render() {
    renderer.render(scene, camera);
    needsRender = false;
  }

  function show(f) {
    frame = f;
    for (const figure of figures) figure.show(f, floorY);
    range.value = String(f);
    label.textContent = frameCount > 0
      ? `frame ${f} / ${frameCount - 1} · ${formatTime(f / fps)}`
      : 'no frames';
    if (plot) plot.update(f);
    needsRender = true;
  }

  function setFrame(i) {
    const f = Math.min(Math.max(0, Math.round(Number(i)) || 0), Math.max(0, frameCount - 1));
    if (playing) {
      clockFrame = f;
      clockStart = performance.now();
    }
    show(f);
    render(); // synchronously, so a caller reading pixels sees this frame
  }

  function setPlaying(on) {
    playing = on && frameCount > 1;
    playButton.textContent = playing ? '❚❚' : '▶';
    playButton.title = playing ? 'pause (space)' : 'play (space)';
    playButton.setAttribute('aria-label', playing ? 'pause' : 'play');
    if (playing) {
      clockFrame = frame >= frameCount - 1 ? 0 : frame;
      clockStart = performance.now();
    }
  }

  function tick(now) {
    if (playing) {
      const elapsed = ((now - clockStart) / 1000) * Number(speed.value);
      const f = (clockFrame + Math.floor(elapsed * fps)) % frameCount;
      if (f !== frame) show(f);
    }
    if (controls.update()) needsRender = true;
    if (needsRender) render();
    requestAnimationFrame(tick);
  }

  playButton.addEventListener('click', () => setPlaying(!playing));
  range.addEventListener('input', () => setFrame(range.value));
  speed.addEventListener('change', () => {
    if (playing) setPlaying(true);
  });
  controls.addEventListener('change', () => {
    needsRender = true;
  });
  window.addEventListener('keydown', (event) => {
    if (event.target instanceof HTMLSelectElement) return;
    if (event.key === ' ' && !(event.target instanceof HTMLButtonElement)) {
      event.preventDefault();
      setPlaying(!playing);
    } else if ((event.key === 'ArrowRight' || event.key === 'ArrowLeft') && event.target !== range) {
      event.preventDefault();
      setFrame(frame + (event.key === 'ArrowRight' ? 1 : -1));
    }
  });
  new ResizeObserver(resize).observe(stage);
  window.addEventListener('resize', resize);

  resize();
  frameCamera(camera, controls, bounds);
  // Fog from a little beyond the people melts the floor into the background at the horizon.
  const reach = camera.position.distanceTo(controls.target);
  scene.fog = new THREE.Fog(BACKGROUND, reach + 2, reach + 14);
  show(0);
  render();
  requestAnimationFrame(tick);

  const viewer = {
    ready: true,
    frameCount,
    fps,
    get frame() {
      return frame;
    },
    get playing() {
      return playing;
    },
    setFrame,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    // Where point `point` of person `person` is drawn now, in CSS pixels of the canvas (origin
    // top left); null when the point is missing in this frame or behind the camera.
    project(person, point) {
      const figure = figures[person];
      if (!figure || !figure.present[point]) return null;
      const v = figure.positions[point].clone().project(camera);
      if (v.z < -1 || v.z > 1) return null;
      return { x: ((v.x + 1) / 2) * canvas.clientWidth, y: ((1 - v.y) / 2) * canvas.clientHeight };
    },
    background: hexToRgb(BACKGROUND),
  };
  window.duetViewer = viewer;
}

// DUET_DATA is a global `const` of the page's first script (write_web_page), not a window
// property, so it is read by name.
/* global DUET_DATA */
start(typeof DUET_DATA !== 'undefined' ? DUET_DATA : { people: [] });
