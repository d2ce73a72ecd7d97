// HTML tables for the dashboard; values are formatted here and nowhere else.

// Fixed decimals; exponent notation from 1e6 up (a fit at its bounds can give A ~ 1e48).
export function fmtNum(v, digits = 2) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '–';
  return Math.abs(v) >= 1e6 ? Number(v).toExponential(2) : Number(v).toFixed(digits);
}

export const fmtTime = (ms) => (Number.isFinite(ms)
  ? new Date(ms).toISOString().replace('T', ' ').replace(/\.\d+Z$/, 'Z') : '–');

// columns: [{key, label, format(row) -> string}]; onClick(row) makes rows clickable.
export function fillTable(table, columns, rows, { onClick, selectedKey, rowKey } = {}) {
  const thead = document.createElement('thead');
  const hr = document.createElement('tr');
  for (const c of columns) {
    const th = document.createElement('th');
    th.textContent = c.label;
    hr.append(th);
  }
  thead.append(hr);
  const tbody = document.createElement('tbody');
  for (const row of rows) {
    const tr = document.createElement('tr');
    for (const c of columns) {
      const td = document.createElement('td');
      td.textContent = c.format ? c.format(row) : String(row[c.key] ?? '–');
      tr.append(td);
    }
    if (onClick) {
      tr.classList.add('clickable');
      tr.addEventListener('click', () => onClick(row));
    }
    if (rowKey && selectedKey !== undefined && rowKey(row) === selectedKey) tr.classList.add('selected');
    tbody.append(tr);
  }
  table.replaceChildren(thead, tbody);
}

// Table 1 of the paper, for one window: terrain, z, z0, U, U max, sigma_u, u*, I_u.
export function fillTable1(table, p) {
  const iu = Number.isFinite(p.sigmaMs) && p.meanMs > 0 ? p.sigmaMs / p.meanMs : null;
  fillTable(table, [
    { label: 'terrain', format: () => p.terrain || '–' },
    { label: 'z (m)', format: () => fmtNum(p.heightM, 1) },
    { label: 'z₀ (m)', format: () => fmtNum(p.roughnessM, 2) },
    { label: 'U (m/s)', format: () => fmtNum(p.meanMs) },
    { label: 'Û (m/s)', format: () => fmtNum(p.maxMs, 1) },
    { label: 'σᵤ (m/s)', format: () => fmtNum(p.sigmaMs) },
    { label: 'u* (m/s)', format: () => fmtNum(p.ustarMs) },
    { label: 'Iᵤ', format: () => fmtNum(iu) },
  ], [p]);
}

// Table 3 of the paper: A, B, alpha, beta, gamma.
export function fillTable3(table, m) {
  fillTable(table, [
    { label: 'A', format: () => fmtNum(m?.A, 0) },
    { label: 'B', format: () => fmtNum(m?.B, 0) },
    { label: 'α', format: () => fmtNum(m?.alpha) },
    { label: 'β', format: () => fmtNum(m?.beta) },
    { label: 'γ', format: () => fmtNum(m?.gamma) },
  ], [m ?? {}]);
}

export const FIT_COLUMNS = [
  { label: '#', format: (f) => String(f.id) },
  { label: 'window end (UTC)', format: (f) => fmtTime(f.t_ms) },
  { label: 'N', format: (f) => String(f.window_samples) },
  { label: 'U', format: (f) => fmtNum(f.mean_speed_ms) },
  { label: 'σᵤ', format: (f) => fmtNum(f.sigma_ms) },
  { label: 'u*', format: (f) => fmtNum(f.ustar_ms) },
  { label: 'A', format: (f) => fmtNum(f.A, 0) },
  { label: 'B', format: (f) => fmtNum(f.B, 0) },
  { label: 'α', format: (f) => fmtNum(f.alpha) },
  { label: 'β', format: (f) => fmtNum(f.beta) },
  { label: 'γ', format: (f) => fmtNum(f.gamma) },
  { label: 'cost', format: (f) => (Number.isFinite(f.cost) ? f.cost.toPrecision(3) : '–') },
  { label: 'ok', format: (f) => (f.converged ? 'yes' : 'no') },
];
