// The duet report page (docs/cli.md §Pages): draws DUET_DATA (written by src/cli/report_page.cpp)
// — metrics tables, per-frame error charts, the thesis's model pictures (PCA plane with state
// ellipses and transitions, Figs. 4.8/4.11; eigen-energy, Fig. 5.6; transition matrix,
// Figs. 7.10–7.11), stills and the viewer — with Vega-Lite through vega-embed.
// When every chart has rendered it sets window.duetReport = {ready: true, charts: N}.
import embed from 'vega-embed';

import { formatNumber, renderMetrics } from './report/tables.js';
import { energySpec, errorChartSpec, pcaSpec, transitionSpec } from './report/specs.js';

/* global DUET_DATA */
const data = typeof DUET_DATA === 'undefined' ? {} : DUET_DATA;
window.duetReport = { ready: false, charts: 0 };

function element(tag, className, text) {
  const el = document.createElement(tag);
  if (className) el.className = className;
  if (text !== undefined) el.textContent = text;
  return el;
}

const main = document.getElementById('report');
const toc = document.getElementById('toc');
let sectionCount = 0;

function section(title, note) {
  const s = element('section', 'block');
  s.id = `section-${++sectionCount}`;
  s.appendChild(element('h2', null, title));
  if (note) s.appendChild(element('p', 'note', note));
  main.appendChild(s);
  if (toc) {
    const a = element('a', null, title);
    a.href = `#${s.id}`;
    toc.appendChild(a);
  }
  return s;
}

const pending = [];
function chart(parent, spec, caption, { wide = false, kind = '' } = {}) {
  const figure = element('figure', wide ? 'chart wide' : 'chart');
  const holder = element('div', 'duet-chart');
  holder.dataset.kind = kind;
  figure.appendChild(holder);
  if (caption) figure.appendChild(element('figcaption', null, caption));
  parent.appendChild(figure);
  pending.push(embed(holder, spec, { renderer: 'svg', actions: false }));
}

function mean(values) {
  const finite = values.filter((v) => typeof v === 'number' && Number.isFinite(v));
  return finite.length ? finite.reduce((s, v) => s + v, 0) / finite.length : NaN;
}

function metricsSection() {
  if (!data.metrics || Object.keys(data.metrics).length === 0) return;
  renderMetrics(section('Headline metrics'), data.metrics);
}

function errorSection() {
  const charts = data.error_charts || [];
  if (!charts.length) return;
  const s = section('Errors per frame', 'Each line is one series of the file named above its chart; gaps are frames without a value.');
  const box = element('div', 'charts');
  s.appendChild(box);
  for (const c of charts) {
    box.appendChild(element('h3', null, c.title));
    const unit = c.y_label.includes('(mm)') ? ' mm' : '';
    const means = c.series.map((x) => `${x.name} ${formatNumber(mean(x.values))}${unit}`).join(' · ');
    chart(box, errorChartSpec(c, 860), `Mean: ${means}.`, { wide: true, kind: 'errors' });
  }
}

function modelSections() {
  for (const m of data.models || []) {
    const energy = (100 * m.kept_energy).toFixed(1);
    const s = section(
      `Motion model: ${m.label}`,
      `${m.states} states in ${m.dims} eigen-dimensions (${energy} % of the energy); ` +
        `${m.frames_total} frames${m.points.x.length < m.frames_total ? ` (${m.points.x.length} drawn)` : ''}.`,
    );
    const box = element('div', 'charts');
    s.appendChild(box);
    const sigma = m.sigma === 1 ? '1σ' : `${m.sigma}σ`;
    chart(
      box,
      pcaSpec(m),
      `Frames in the first two eigen-dimensions, coloured by their Viterbi state; each state's ${sigma} ellipse ` +
        `(its covariance in this plane); lines join state means where A(i, j) > ${m.transition_threshold} ` +
        `(${m.transitions.length} transitions; darker = more probable). Thesis Figs. 4.8, 4.11.`,
      { kind: 'pca' },
    );
    // The two smaller pictures share a row under the scatter.
    const row = element('div', 'charts');
    row.style.flexBasis = '100%';
    box.appendChild(row);
    chart(row, energySpec(m), `Cumulative share of the eigen-energy against the number of dimensions kept; the model keeps k = ${m.dims}. Thesis Fig. 5.6.`, { kind: 'energy' });
    chart(row, transitionSpec(m), `Transition matrix A (row i: from, column j: to), square-root colour scale. Thesis Figs. 7.10–7.11.`, { kind: 'transition' });
  }
}

function stillsSection() {
  const stills = data.stills || [];
  if (!stills.length) return;
  const s = section('Stills');
  const gallery = element('div', 'gallery');
  for (const still of stills) {
    const figure = element('figure');
    const img = element('img');
    img.src = still.src;
    img.alt = still.caption;
    figure.appendChild(img);
    figure.appendChild(element('figcaption', null, still.caption));
    gallery.appendChild(figure);
  }
  s.appendChild(gallery);
}

function viewerSection() {
  if (!data.viewer_href) return;
  const s = section('Viewer');
  const p = element('p', 'note', 'Both people in 3D, with the error curve: ');
  const link = element('a', null, 'open the viewer on its own page');
  link.href = data.viewer_href;
  p.appendChild(link);
  s.appendChild(p);
  const frame = element('iframe', 'viewer');
  frame.src = data.viewer_href;
  frame.title = 'duet viewer';
  s.appendChild(frame);
}

async function draw() {
  metricsSection();
  errorSection();
  modelSections();
  stillsSection();
  viewerSection();
  if (!sectionCount) main.appendChild(element('p', 'note', 'This report is empty.'));
  await Promise.all(pending);
  window.duetReport = { ready: true, charts: pending.length };
}

draw().catch((error) => {
  console.error(`duet report: a chart failed to draw: ${error && error.message ? error.message : error}`);
  const p = element('p', 'error', `A chart failed to draw: ${error && error.message ? error.message : error}`);
  main.prepend(p);
  window.duetReport = { ready: false, charts: pending.length, error: String(error) };
});
