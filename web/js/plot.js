// Minimal canvas 2D plotting: linear or log10 axes, lines and markers, a legend.
// Each draw() records what it drew on the canvas, for tests and people alike:
//   canvas.dataset.curves = "measured,olesen,..."  (curves with at least one visible point)
//   canvas.plotCurves     = [{name, label, points}] (points = how many were drawn)

const PAD = { left: 64, right: 14, top: 12, bottom: 40 };
const AXIS = '#9fb2a2';
const GRIDLINE = 'rgba(159, 178, 162, 0.15)';

function niceStep(span, target) {
  const raw = span / Math.max(1, target);
  const mag = 10 ** Math.floor(Math.log10(raw));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

function fmtTick(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e4 || a < 1e-2) return v.toExponential(0).replace('e+', 'e');
  return String(Number(v.toPrecision(3)));
}

export class Plot {
  // opts: {xLog, yLog, xLabel, yLabel, xRange: [lo, hi] (optional), yRange, xTickFormat}
  constructor(canvas, opts) {
    this.canvas = canvas;
    this.opts = opts;
    this.series = [];
    canvas.plotCurves = [];
    canvas.dataset.curves = '';
  }

  setSeries(series) {
    this.series = series;
    this.draw();
  }

  range(axis) {
    const log = axis === 'x' ? this.opts.xLog : this.opts.yLog;
    const fixed = axis === 'x' ? this.opts.xRange : this.opts.yRange;
    if (fixed) return fixed;
    let lo = Infinity, hi = -Infinity;
    for (const s of this.series) {
      for (const p of s.points) {
        const v = axis === 'x' ? p[0] : p[1];
        if (!Number.isFinite(v) || (log && v <= 0)) continue;
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
    }
    if (!Number.isFinite(lo)) return log ? [1, 10] : [0, 1];
    if (log) return [10 ** Math.floor(Math.log10(lo)), 10 ** Math.ceil(Math.log10(hi))];
    if (lo === hi) return [lo - 1, hi + 1];
    const pad = 0.05 * (hi - lo);
    return [axis === 'y' && lo >= 0 && lo - pad < 0 ? 0 : lo - pad, hi + pad];
  }

  draw() {
    const c = this.canvas;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, c.clientWidth), h = Math.max(1, c.clientHeight);
    c.width = Math.round(w * dpr);
    c.height = Math.round(h * dpr);
    const g = c.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    const { xLog, yLog } = this.opts;
    const [x0, x1] = this.range('x');
    const [y0, y1] = this.range('y');
    const tx = (v) => (xLog ? Math.log10(v) : v);
    const ty = (v) => (yLog ? Math.log10(v) : v);
    const pw = w - PAD.left - PAD.right, ph = h - PAD.top - PAD.bottom;
    const X = (v) => PAD.left + ((tx(v) - tx(x0)) / (tx(x1) - tx(x0))) * pw;
    const Y = (v) => PAD.top + ph - ((ty(v) - ty(y0)) / (ty(y1) - ty(y0))) * ph;

    g.font = '11px "DejaVu Sans", sans-serif';
    g.lineWidth = 1;
    this.ticks(x0, x1, xLog).forEach((v) => {
      g.strokeStyle = GRIDLINE;
      g.beginPath(); g.moveTo(X(v), PAD.top); g.lineTo(X(v), PAD.top + ph); g.stroke();
      g.fillStyle = AXIS;
      g.textAlign = 'center';
      g.fillText(this.opts.xTickFormat ? this.opts.xTickFormat(v) : fmtTick(v), X(v), PAD.top + ph + 14);
    });
    this.ticks(y0, y1, yLog).forEach((v) => {
      g.strokeStyle = GRIDLINE;
      g.beginPath(); g.moveTo(PAD.left, Y(v)); g.lineTo(PAD.left + pw, Y(v)); g.stroke();
      g.fillStyle = AXIS;
      g.textAlign = 'right';
      g.fillText(fmtTick(v), PAD.left - 6, Y(v) + 4);
    });
    g.strokeStyle = AXIS;
    g.strokeRect(PAD.left, PAD.top, pw, ph);
    g.fillStyle = AXIS;
    g.textAlign = 'center';
    g.fillText(this.opts.xLabel, PAD.left + pw / 2, h - 6);
    g.save();
    g.translate(14, PAD.top + ph / 2);
    g.rotate(-Math.PI / 2);
    g.fillText(this.opts.yLabel, 0, 0);
    g.restore();

    g.save();
    g.beginPath();
    g.rect(PAD.left, PAD.top, pw, ph);
    g.clip();
    const drawn = [];
    for (const s of this.series) {
      const pts = s.points.filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y) &&
        (!xLog || x > 0) && (!yLog || y > 0));
      g.strokeStyle = s.color;
      g.fillStyle = s.color;
      g.lineWidth = s.width ?? 1.8;
      g.setLineDash(s.dash ?? []);
      if (s.style === 'points') {
        for (const [x, y] of pts) {
          g.beginPath(); g.arc(X(x), Y(y), 2.4, 0, 2 * Math.PI); g.fill();
        }
      } else {
        g.beginPath();
        pts.forEach(([x, y], i) => (i ? g.lineTo(X(x), Y(y)) : g.moveTo(X(x), Y(y))));
        g.stroke();
      }
      drawn.push({ name: s.name, label: s.label, points: pts.length });
    }
    g.restore();
    c.plotCurves = drawn;
    c.dataset.curves = drawn.filter((d) => d.points > 0).map((d) => d.name).join(',');
  }

  ticks(lo, hi, log) {
    if (log) {
      const out = [];
      for (let e = Math.ceil(Math.log10(lo) - 1e-9); e <= Math.floor(Math.log10(hi) + 1e-9); e++) out.push(10 ** e);
      return out;
    }
    const step = niceStep(hi - lo, 6);
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) out.push(v);
    return out;
  }
}

// A legend as HTML next to a plot: [{label, color, dash}].
export function renderLegend(el, series) {
  el.replaceChildren(...series.map((s) => {
    const span = document.createElement('span');
    const i = document.createElement('i');
    i.style.background = s.dash ? `repeating-linear-gradient(90deg, ${s.color} 0 5px, transparent 5px 8px)` : s.color;
    if (s.style === 'points') Object.assign(i.style, { width: '6px', height: '6px', borderRadius: '3px' });
    span.append(i, s.label);
    return span;
  }));
}
