// Vega-Lite specifications of the duet report's charts (docs/cli.md §Pages); the data are
// computed in C++ (src/cli/report_page.cpp) and arrive in DUET_DATA.

const SCHEMA = 'https://vega.github.io/schema/vega-lite/v6.json';  // an identifier, never fetched

export const CONFIG = {
  font: 'system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif',
  view: { stroke: '#d9dde5' },
  axis: { labelColor: '#3a4150', titleColor: '#1d2330', titleFontWeight: 600, gridColor: '#eceff4', domainColor: '#9aa3b2', tickColor: '#9aa3b2', labelFontSize: 11, titleFontSize: 12 },
  legend: { labelFontSize: 11, titleFontSize: 12, titleColor: '#1d2330' },
  title: { fontSize: 14, fontWeight: 600, anchor: 'start', color: '#1d2330' },
};

// Per-frame curves of one chart: a line each, a legend naming them.
export function errorChartSpec(chart, width) {
  const rows = [];
  chart.series.forEach((s) => {
    s.values.forEach((v, i) => {
      rows.push({ x: chart.x.length ? chart.x[i] : i, series: s.name, value: v });
    });
  });
  // Short curves get a dot per frame so a lone value between gaps still shows.
  const longest = Math.max(0, ...chart.series.map((s) => s.values.length));
  const frameAxis = chart.x_label === 'frame' ? { tickMinStep: 1, format: 'd' } : {};
  return {
    $schema: SCHEMA,
    width,
    height: 260,
    data: { values: rows },
    mark: { type: 'line', strokeWidth: 1.6, interpolate: 'linear', point: longest <= 60 ? { filled: true, size: 24 } : false },
    encoding: {
      x: { field: 'x', type: 'quantitative', title: chart.x_label, scale: { nice: false, zero: false }, axis: frameAxis },
      y: { field: 'value', type: 'quantitative', title: chart.y_label, scale: { zero: true } },
      color: { field: 'series', type: 'nominal', title: null, sort: chart.series.map((s) => s.name), scale: { scheme: 'tableau10' }, legend: { orient: 'top', direction: 'horizontal' } },
      tooltip: [
        { field: 'series', type: 'nominal' },
        { field: 'x', type: 'quantitative', title: chart.x_label },
        { field: 'value', type: 'quantitative', title: chart.y_label, format: '.1f' },
      ],
    },
    config: CONFIG,
  };
}

const stateScale = (states) => ({
  domain: Array.from({ length: states }, (_, i) => i),
  scheme: states <= 10 ? 'tableau10' : 'tableau20',
});

// Thesis Figs. 4.8 / 4.11: the frames in the first two eigen-dimensions coloured by Viterbi
// state, each state's σ-ellipse, and the transitions above the threshold between state means.
export function pcaSpec(model) {
  const p = model.points;
  const points = p.x.map((x, i) => ({ x, y: p.y[i], state: p.state[i], sequence: p.sequence[i], frame: p.frame[i] }));
  const outline = [];
  for (const e of model.ellipses) {
    // Repeating the first point closes the outline.
    const n = e.x.length;
    for (let i = 0; i <= n; ++i) outline.push({ state: e.state, order: i, x: e.x[i % n], y: e.y[i % n] });
  }
  const means = model.ellipses.map((e) => ({ state: e.state, x: e.mean[0], y: e.mean[1] }));
  const links = model.transitions.map((t) => ({
    from: t.from, to: t.to, p: t.p,
    x: model.ellipses[t.from].mean[0], y: model.ellipses[t.from].mean[1],
    x2: model.ellipses[t.to].mean[0], y2: model.ellipses[t.to].mean[1],
  }));
  const color = (legend) => ({ field: 'state', type: 'nominal', scale: stateScale(model.states), legend });
  const axisX = { field: 'x', type: 'quantitative', title: 'eigen-dimension 1 (mm)', scale: { zero: false } };
  const axisY = { field: 'y', type: 'quantitative', title: 'eigen-dimension 2 (mm)', scale: { zero: false } };
  const layers = [];
  if (points.length)
    layers.push({
      data: { values: points },
      mark: { type: 'circle', size: 16, opacity: 0.55 },
      encoding: { x: axisX, y: axisY, color: color(model.states <= 20 ? { title: 'state', columns: model.states > 10 ? 2 : 1, symbolOpacity: 1 } : null), tooltip: [{ field: 'state' }, { field: 'sequence' }, { field: 'frame' }] },
    });
  layers.push({
    data: { values: outline },
    mark: { type: 'line', strokeWidth: 1.6 },
    encoding: { x: axisX, y: axisY, color: color(points.length ? null : { title: 'state' }), detail: { field: 'state' }, order: { field: 'order', type: 'quantitative' } },
  });
  if (links.length)
    layers.push({
      data: { values: links },
      mark: { type: 'rule', color: '#1d2330', strokeWidth: 1.1 },
      encoding: {
        x: axisX, y: axisY,
        x2: { field: 'x2' }, y2: { field: 'y2' },
        opacity: { field: 'p', type: 'quantitative', scale: { domain: [model.transition_threshold, Math.max(0.2, model.transition_threshold + 1e-6)], range: [0.3, 0.9], clamp: true }, legend: null },
        tooltip: [{ field: 'from' }, { field: 'to' }, { field: 'p', format: '.3f', title: 'probability' }],
      },
    });
  layers.push({
    data: { values: means },
    mark: { type: 'point', shape: 'cross', filled: true, size: 50, color: '#1d2330' },
    encoding: { x: axisX, y: axisY, tooltip: [{ field: 'state' }] },
  });
  if (model.states <= 30)
    layers.push({
      data: { values: means },
      mark: { type: 'text', dx: 7, dy: -7, fontSize: 10, fontWeight: 600, color: '#1d2330' },
      encoding: { x: axisX, y: axisY, text: { field: 'state' } },
    });
  return { $schema: SCHEMA, width: 560, height: 440, layer: layers, config: CONFIG };
}

// Thesis Fig. 5.6: share of the eigen-energy against the number of dimensions, k marked.
export function energySpec(model) {
  const total = model.energy_curve.length;
  const shown = Math.min(total, Math.max(20, 3 * model.dims));
  const rows = model.energy_curve.slice(0, shown).map((v, i) => ({ k: i + 1, share: 100 * v }));
  const kept = [{ k: model.dims, share: 100 * model.kept_energy, label: `k = ${model.dims}: ${(100 * model.kept_energy).toFixed(1)} %` }];
  const x = { field: 'k', type: 'quantitative', title: 'number of dimensions', scale: { domain: [1, shown], nice: false }, axis: { tickMinStep: 1, format: 'd' } };
  const y = { field: 'share', type: 'quantitative', title: 'eigen-energy kept (%)', scale: { domain: [Math.min(100 * model.energy_curve[0], 50), 100], nice: false } };
  return {
    $schema: SCHEMA,
    width: 360,
    height: 260,
    layer: [
      { data: { values: rows }, mark: { type: 'line', color: '#2f6db5', strokeWidth: 1.8, point: { filled: true, size: 22, color: '#2f6db5' } }, encoding: { x, y, tooltip: [{ field: 'k' }, { field: 'share', format: '.1f', title: 'energy (%)' }] } },
      { data: { values: kept }, mark: { type: 'rule', color: '#c0392b', strokeDash: [4, 3], strokeWidth: 1.4 }, encoding: { x } },
      { data: { values: kept }, mark: { type: 'point', shape: 'circle', size: 90, color: '#c0392b', strokeWidth: 2 }, encoding: { x, y } },
      { data: { values: kept }, mark: { type: 'text', align: 'left', dx: 8, dy: 14, fontSize: 12, fontWeight: 600, color: '#c0392b' }, encoding: { x, y, text: { field: 'label' } } },
    ],
    config: CONFIG,
  };
}

// Thesis Figs. 7.10–7.11: the transition matrix as an image, one cell per A(i, j).
export function transitionSpec(model) {
  const n = model.states;
  const rows = [];
  model.transition_matrix.forEach((row, i) => row.forEach((p, j) => rows.push({ from: i, to: j, p })));
  const side = Math.max(180, Math.min(340, 22 * n));
  const every = n <= 20 ? 1 : Math.ceil(n / 12);
  const ticks = Array.from({ length: n }, (_, i) => i).filter((i) => i % every === 0);
  const axis = (title) => ({ field: title === 'to state j' ? 'to' : 'from', type: 'ordinal', title, sort: 'ascending', axis: { values: ticks, labelAngle: 0 } });
  return {
    $schema: SCHEMA,
    width: side,
    height: side,
    data: { values: rows },
    mark: { type: 'rect' },
    encoding: {
      x: { ...axis('to state j'), axis: { ...axis('to state j').axis, orient: 'top' } },
      y: axis('from state i'),
      // A square-root scale: the small off-diagonal probabilities stay visible next to the
      // large self-transitions.
      color: { field: 'p', type: 'quantitative', title: 'A(i, j)', scale: { type: 'sqrt', domain: [0, 1], range: ['#f7fbff', '#08306b'], interpolate: 'hcl' }, legend: { gradientLength: Math.min(side, 200) } },
      tooltip: [{ field: 'from', title: 'i' }, { field: 'to', title: 'j' }, { field: 'p', format: '.4f', title: 'A(i, j)' }],
    },
    config: { ...CONFIG, view: { stroke: null } },
  };
}
