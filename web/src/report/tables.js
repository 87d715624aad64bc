// Headline-metric tables of the duet report (docs/cli.md §Pages): any JSON the eval commands
// print becomes plain HTML tables — an object of scalars a two-column table, an object of
// objects (or an array of objects) a table with one row each, deeper nesting flattened to
// dotted column names. Long arrays (per-frame curves) are summarised; the charts show them.

const isScalar = (v) => v === null || ['number', 'string', 'boolean'].includes(typeof v);
const isPlainObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);

export function formatNumber(v) {
  if (!Number.isFinite(v)) return String(v);
  if (Number.isInteger(v)) return String(v);
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(3);
  if (a >= 100) return v.toFixed(1);
  if (a >= 1) return v.toFixed(3);
  return v.toPrecision(3);
}

function formatValue(v) {
  if (v === null) return '—';
  if (typeof v === 'number') return formatNumber(v);
  if (typeof v === 'boolean') return v ? 'yes' : 'no';
  if (Array.isArray(v)) {
    if (v.length === 0) return 'none';
    const numbers = v.filter((x) => typeof x === 'number' && Number.isFinite(x));
    if (numbers.length === v.length && v.length > 6) {
      const mean = numbers.reduce((s, x) => s + x, 0) / numbers.length;
      return `${v.length} values, mean ${formatNumber(mean)}`;
    }
    if (v.every(isScalar)) return v.map(formatValue).join(', ');
    return `${v.length} items`;
  }
  return String(v);
}

// {path: value} of the scalar leaves (and arrays, kept whole) of `value`, at most `depth` deep.
function flatten(value, prefix, depth, out) {
  for (const [key, v] of Object.entries(value)) {
    const name = prefix ? `${prefix}.${key}` : key;
    if (isPlainObject(v) && depth > 0) flatten(v, name, depth - 1, out);
    else out[name] = v;
  }
  return out;
}

function cell(tag, text, className) {
  const el = document.createElement(tag);
  el.textContent = text;
  if (className) el.className = className;
  return el;
}

function tableElement(header, rows) {
  const table = document.createElement('table');
  // Two-column quantity/value tables read best left-aligned; tables of rows align numbers.
  table.className = header[0] === 'quantity' ? 'metrics kv' : 'metrics';
  const head = table.createTHead().insertRow();
  for (const h of header) head.appendChild(cell('th', h));
  const body = table.createTBody();
  for (const row of rows) {
    const tr = body.insertRow();
    row.forEach((v, i) => {
      const text = i === 0 ? String(v) : formatValue(v);
      tr.appendChild(cell('td', text, typeof v === 'string' && i > 0 ? 'text' : undefined));
    });
  }
  return table;
}

// One table of rows keyed by `labels` from objects `items`; long arrays are left out (charts).
function rowTable(labelHeader, labels, items) {
  const flat = items.map((item) => flatten(item, '', 3, {}));
  const columns = [];
  for (const f of flat)
    for (const [k, v] of Object.entries(f))
      if (!columns.includes(k) && !(Array.isArray(v) && v.length > 6)) columns.push(k);
  const rows = flat.map((f, i) => [labels[i], ...columns.map((c) => (c in f ? f[c] : null))]);
  return tableElement([labelHeader, ...columns], rows);
}

// Tables for one metrics entry, each {title, element}.
function tablesOf(title, value, depth) {
  if (isScalar(value) || (Array.isArray(value) && value.every(isScalar)))
    return [{ title, element: tableElement(['quantity', 'value'], [[title, value]]) }];
  if (Array.isArray(value)) {
    if (value.every(isPlainObject)) {
      // Rows are labelled by the entry's own name where it has one.
      const label = (v, i) => ['name', 'file', 'motion'].map((k) => v[k]).find((x) => typeof x === 'string') ?? String(i + 1);
      const labels = value.map(label);
      return [{ title, element: rowTable('', labels, value) }];
    }
    return [{ title, element: tableElement(['quantity', 'value'], [[title, value]]) }];
  }
  const scalars = [];
  const objects = [];
  const out = [];
  for (const [key, v] of Object.entries(value)) {
    if (isScalar(v) || (Array.isArray(v) && (v.length === 0 || !v.every(isPlainObject)))) scalars.push([key, v]);
    else if (isPlainObject(v)) objects.push([key, v]);
    else out.push(...tablesOf(`${title} · ${key}`, v, depth - 1));
  }
  if (scalars.length) out.unshift({ title, element: tableElement(['quantity', 'value'], scalars) });
  // Sibling objects with the same kind of content read best as one table, a row each.
  const flatish = objects.every(([, v]) => Object.values(flatten(v, '', 2, {})).every((x) => !isPlainObject(x)));
  if (objects.length >= 2 && flatish) {
    out.push({ title, element: rowTable('', objects.map(([k]) => k), objects.map(([, v]) => v)) });
  } else {
    for (const [key, v] of objects)
      out.push(...(depth > 0 ? tablesOf(`${title} · ${key}`, v, depth - 1) : [{ title: `${title} · ${key}`, element: tableElement(['quantity', 'value'], Object.entries(flatten(v, '', 3, {}))) }]));
  }
  return out;
}

// Fills `container` with the tables of `metrics` (DUET_DATA.metrics); returns how many.
export function renderMetrics(container, metrics) {
  const tables = [];
  const summary = [];
  for (const [key, v] of Object.entries(metrics || {})) {
    if (isScalar(v)) summary.push([key, v]);
    else tables.push(...tablesOf(key, v, 3));
  }
  if (summary.length) tables.unshift({ title: 'summary', element: tableElement(['quantity', 'value'], summary) });
  const wrap = document.createElement('div');
  wrap.className = 'tables';
  for (const t of tables) {
    const box = document.createElement('div');
    box.appendChild(cell('h3', t.title));
    box.appendChild(t.element);
    wrap.appendChild(box);
  }
  container.appendChild(wrap);
  return tables.length;
}
