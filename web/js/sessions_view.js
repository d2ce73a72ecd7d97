// The session browser: lists recorded sessions (/api/sessions) and opens one: statistics from
// its samples (/api/sessions/ID/samples), its fits (/api/sessions/ID/fits), and its speed plot.

import { api } from './api.js';
import { Plot } from './plot.js';
import { fillTable, fmtNum, fmtTime, FIT_COLUMNS } from './tables.js';
import { sampleStats } from './stats.js';

const MAX_PLOT_POINTS = 2000;

export class SessionsView {
  constructor(listTable, detailEl, statusEl) {
    this.listTable = listTable;
    this.detailEl = detailEl;
    this.statusEl = statusEl;
    this.sessions = [];
    this.selectedId = null;
    this.opened = null; // {id, stats, fits} of the open session, for tests
  }

  async refresh() {
    const r = await api.sessions();
    if (!r.ok) {
      this.statusEl.textContent = `sessions: ${r.error}`;
      return;
    }
    this.sessions = r.data;
    this.statusEl.textContent = `${this.sessions.length} session(s)`;
    this.renderList();
  }

  renderList() {
    fillTable(this.listTable, [
      { label: 'id', format: (s) => String(s.id) },
      { label: 'started (UTC)', format: (s) => fmtTime(s.started_ms) },
      { label: 'ended', format: (s) => (s.ended_ms ? fmtTime(s.ended_ms) : 'recording') },
      { label: 'site', format: (s) => s.site || '–' },
      { label: 'z (m)', format: (s) => fmtNum(s.height_m, 1) },
      { label: 'samples', format: (s) => String(s.samples) },
    ], this.sessions, {
      onClick: (s) => this.open(s.id),
      rowKey: (s) => s.id,
      selectedKey: this.selectedId,
    });
  }

  async open(id) {
    this.selectedId = id;
    this.renderList();
    this.detailEl.replaceChildren(Object.assign(document.createElement('p'),
      { className: 'status', textContent: `loading session ${id}…` }));
    const [samples, fits] = await Promise.all([api.samples(id), api.fits(id)]);
    if (this.selectedId !== id) return; // another session was picked meanwhile
    const box = document.createElement('div');
    const h = document.createElement('h2');
    h.textContent = `Session ${id}`;
    box.append(h);
    if (!samples.ok) {
      box.append(Object.assign(document.createElement('p'), { className: 'status', textContent: `samples: ${samples.error}` }));
    }
    const t = samples.ok ? samples.data.t_ms : [];
    const v = samples.ok ? samples.data.speed_ms : [];
    const st = sampleStats(v);
    const stats = document.createElement('table');
    stats.className = 'data';
    stats.id = 'session-stats';
    fillTable(stats, [
      { label: 'samples', format: () => String(st.count) + (samples.data?.truncated ? ' (truncated)' : '') },
      { label: 'from', format: () => fmtTime(t[0]) },
      { label: 'to', format: () => fmtTime(t[t.length - 1]) },
      { label: 'U (m/s)', format: () => fmtNum(st.mean) },
      { label: 'σᵤ', format: () => fmtNum(st.sigma) },
      { label: 'min', format: () => fmtNum(st.min) },
      { label: 'max', format: () => fmtNum(st.max) },
      { label: 'Iᵤ', format: () => fmtNum(st.mean > 0 ? st.sigma / st.mean : null) },
    ], [st]);
    box.append(stats);

    const canvas = document.createElement('canvas');
    canvas.id = 'session-plot';
    canvas.style.height = '160px';
    box.append(canvas);

    const fitsTable = document.createElement('table');
    fitsTable.className = 'data';
    fitsTable.id = 'session-fits';
    const fitRows = fits.ok ? fits.data : [];
    fillTable(fitsTable, FIT_COLUMNS, fitRows);
    const scroll = document.createElement('div');
    scroll.className = 'scroll';
    scroll.append(fitsTable);
    const fh = document.createElement('h2');
    fh.textContent = fits.ok ? `${fitRows.length} fit(s)` : `fits: ${fits.error}`;
    box.append(fh, scroll);
    this.detailEl.replaceChildren(box);

    const stride = Math.max(1, Math.ceil(t.length / MAX_PLOT_POINTS));
    const pts = [];
    for (let i = 0; i < t.length; i += stride) pts.push([(t[i] - t[0]) / 60000, v[i]]);
    new Plot(canvas, { xLabel: 'minutes since the first sample', yLabel: 'm/s' })
      .setSeries([{ name: 'speed', label: 'speed', color: '#b9e27a', points: pts, width: 1 }]);
    this.opened = { id, stats: st, fits: fitRows.length };
  }
}
