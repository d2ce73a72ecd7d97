// Unit tests of the web client's DOM-free modules (node:test; no browser needed):
//   node --test tests/browser/unit.test.mjs
// Frames are built here by an encoder written from docs/protocol.md section 4, independently
// of web/js/frame.js.

import test from 'node:test';
import assert from 'node:assert/strict';
import { decodeFrame, halfToFloat } from '../../web/js/frame.js';
import { StreamClient, streamUrlFromLocation } from '../../web/js/stream.js';
import { LiveState, GUST_WINDOW_MS } from '../../web/js/live_state.js';
import { sampleStats } from '../../web/js/stats.js';
import { fmtSig, paramCell, scaleProblem, table3Rows, table3Caption, FIT_COLUMNS, OLESEN_PARAMS,
  UNIDENTIFIED_TITLE } from '../../web/js/tables.js';
import { BLADES_PER_TUFT, VERTS_PER_BLADE, VERTS_PER_TUFT, TEMPLATE_FLOATS, TUFT_FLOATS,
  makeTuftTemplate, makeTufts, makeGroundMesh, mulberry32 } from '../../web/js/geometry.js';

const FLOAT_TOL = 1e-6; // float32 round trip of values of order 1

function encodeFrame({ seq = 0, nx = 3, ny = 2, u = true, v = true, flags = 0, heightM = 0.5,
  rateHz = 30, dxM = 0.25, dyM = 0.5, meanMs = 2.5, directionDeg = 90, fieldTimeS = 1.5,
  serverTimeUs = 1765600000000000, fill = (plane, k) => plane * 100 + k } = {}) {
  const planes = (u ? 1 : 0) + (v ? 1 : 0);
  const buf = new ArrayBuffer(64 + 4 * nx * ny * planes);
  const dv = new DataView(buf);
  [0x57, 0x4c, 0x46, 0x31].forEach((b, i) => dv.setUint8(i, b));
  dv.setUint16(4, 1, true);
  dv.setUint16(6, 64, true);
  dv.setBigUint64(8, BigInt(seq), true);
  dv.setBigInt64(16, BigInt(serverTimeUs), true);
  dv.setFloat64(24, fieldTimeS, true);
  dv.setUint16(32, nx, true);
  dv.setUint16(34, ny, true);
  dv.setUint8(36, (u ? 1 : 0) | (v ? 2 : 0));
  dv.setUint8(37, flags);
  dv.setFloat32(40, dxM, true);
  dv.setFloat32(44, dyM, true);
  dv.setFloat32(48, heightM, true);
  dv.setFloat32(52, meanMs, true);
  dv.setFloat32(56, directionDeg, true);
  dv.setFloat32(60, rateHz, true);
  for (let p = 0; p < planes; p++) {
    for (let k = 0; k < nx * ny; k++) dv.setFloat32(64 + 4 * (p * nx * ny + k), fill(p, k), true);
  }
  return buf;
}

test('decodeFrame reads every header field and both planes', () => {
  const r = decodeFrame(encodeFrame({ seq: 2 ** 40 + 3, flags: 3 }));
  assert.equal(r.ok, true);
  const f = r.frame;
  assert.equal(f.seq, 2 ** 40 + 3);
  assert.equal(f.serverTimeUs, 1765600000000000);
  assert.equal(f.fieldTimeS, 1.5);
  assert.deepEqual([f.nx, f.ny, f.hasU, f.hasV, f.planes], [3, 2, true, true, 2]);
  assert.equal(f.defaultModel, true);
  assert.equal(f.deviceOffline, true);
  for (const [got, want] of [[f.dxM, 0.25], [f.dyM, 0.5], [f.heightM, 0.5], [f.meanSpeedMs, 2.5],
    [f.directionDeg, 90], [f.rateHz, 30]]) assert.ok(Math.abs(got - want) < FLOAT_TOL);
  // Row-major, u plane then v plane.
  assert.equal(f.data.length, 12);
  assert.equal(f.data[4], 4); // u at i = 1, j = 1
  assert.equal(f.data[6 + 5], 105); // v at i = 2, j = 1
});

test('decodeFrame handles a u-only frame and rejects malformed ones', () => {
  const uOnly = decodeFrame(encodeFrame({ v: false }));
  assert.equal(uOnly.ok, true);
  assert.deepEqual([uOnly.frame.hasU, uOnly.frame.hasV, uOnly.frame.data.length], [true, false, 6]);
  assert.equal(decodeFrame(new ArrayBuffer(63)).ok, false);
  const badMagic = encodeFrame();
  new DataView(badMagic).setUint8(0, 0x58);
  assert.equal(decodeFrame(badMagic).ok, false);
  const badVersion = encodeFrame();
  new DataView(badVersion).setUint16(4, 2, true);
  assert.equal(decodeFrame(badVersion).ok, false);
  assert.equal(decodeFrame(encodeFrame().slice(0, 64 + 4 * 11)).ok, false); // one float short
});

// An f16 frame laid out from docs/protocol.md: byte 38 = 1, then nx*ny binary16 values per plane.
function encodeHalfFrame(nx, ny, halves) {
  const f32 = encodeFrame({ nx, ny });
  const buf = new ArrayBuffer(64 + 2 * halves.length);
  new Uint8Array(buf).set(new Uint8Array(f32, 0, 64));
  const dv = new DataView(buf);
  dv.setUint8(38, 1);
  halves.forEach((h, k) => dv.setUint16(64 + 2 * k, h, true));
  return buf;
}

test('decodeFrame gives f16 frames as a Uint16Array of the halves; f32 frames say f32', () => {
  const halves = [0x3c00, 0x2e66, 0xc000, 0x7bff, 0x0001, 0x8000, 0x4a2c, 0x3555, 0x7c00, 0x3800,
    0x0400, 0x03ff];
  const r = decodeFrame(encodeHalfFrame(3, 2, halves));
  assert.equal(r.ok, true, r.error);
  assert.equal(r.frame.encoding, 'f16');
  assert.ok(r.frame.data instanceof Uint16Array);
  assert.deepEqual([...r.frame.data], halves);
  assert.equal(decodeFrame(encodeFrame()).frame.encoding, 'f32');
  // Sized by the encoding: f16 bytes labelled f32 (or an unknown encoding) are refused.
  const mislabelled = encodeHalfFrame(3, 2, halves);
  new DataView(mislabelled).setUint8(38, 0);
  assert.equal(decodeFrame(mislabelled).ok, false);
  const unknown = encodeHalfFrame(3, 2, halves);
  new DataView(unknown).setUint8(38, 2);
  assert.equal(decodeFrame(unknown).ok, false);
});

test('halfToFloat widens binary16 exactly', () => {
  for (const [h, want] of [[0x3c00, 1], [0xc000, -2], [0x7bff, 65504], [0x0001, 2 ** -24],
    [0x03ff, 1023 * 2 ** -24], [0x0400, 2 ** -14], [0x3555, 0.333251953125], [0x7c00, Infinity],
    [0xfc00, -Infinity]]) assert.equal(halfToFloat(h), want, `0x${h.toString(16)}`);
  assert.ok(Number.isNaN(halfToFloat(0x7e00)));
  assert.ok(Object.is(halfToFloat(0x8000), -0));
});

function clientWithSubscription(sub) {
  const frames = [];
  const c = new StreamClient('ws://unused', sub, { onFrame: (f) => frames.push(f) });
  c.onMessage(JSON.stringify({ type: 'subscribed', subscription: sub, frame_bytes: 0 }));
  return { c, frames };
}

const SUB = { grid: { nx: 3, ny: 2, dx_m: 0.25, dy_m: 0.5 }, rate_hz: 30, height_m: 0.5 };

test('StreamClient counts seq gaps as dropped frames', () => {
  const { c, frames } = clientWithSubscription(SUB);
  for (const seq of [41, 42, 45, 46, 50]) c.onMessage(encodeFrame({ seq }));
  assert.equal(frames.length, 5);
  assert.equal(c.framesReceived, 5);
  assert.equal(c.gapDropped, 2 + 3);
  assert.equal(c.lastSeq, 50);
});

test('StreamClient: a new subscription restarts the count; stale frames are not gaps', () => {
  const { c } = clientWithSubscription(SUB);
  c.onMessage(encodeFrame({ seq: 10 }));
  const sub2 = { ...SUB, height_m: 1 };
  c.onMessage(JSON.stringify({ type: 'subscribed', subscription: sub2, frame_bytes: 0 }));
  c.onMessage(encodeFrame({ seq: 11, heightM: 0.5 })); // old subscription, still in flight
  c.onMessage(encodeFrame({ seq: 900, heightM: 1 })); // new group: any first seq
  c.onMessage(encodeFrame({ seq: 901, heightM: 1 }));
  assert.equal(c.gapDropped, 0);
  assert.equal(c.framesReceived, 4);
  assert.equal(c.lastSeq, 901);
});

test('StreamClient keeps the server-reported drops apart and rejects bad frames', () => {
  const { c } = clientWithSubscription(SUB);
  c.onMessage(JSON.stringify({ type: 'event', event: 'dropped', dropped: 3, total_dropped: 7 }));
  assert.equal(c.serverDropped, 7);
  assert.equal(c.gapDropped, 0);
  c.onMessage(new ArrayBuffer(10));
  assert.equal(c.badFrames, 1);
  assert.equal(c.framesReceived, 0);
});

test('StreamClient subscribes on hello, with a subscription computed from the hello', () => {
  const sent = [];
  const c = new StreamClient('ws://unused', (hello) => ({ rate_hz: hello.limits.min_rate_hz }), {});
  c.ws = { readyState: 1, send: (m) => sent.push(JSON.parse(m)) };
  globalThis.WebSocket ??= { OPEN: 1 };
  c.onMessage(JSON.stringify({ type: 'hello', protocol: 1, limits: { min_rate_hz: 2 } }));
  assert.equal(c.state, 'live');
  assert.deepEqual(sent, [{ type: 'subscribe', rate_hz: 2 }]);
});

test('streamUrlFromLocation: same host, wss under https, token passed on', () => {
  assert.equal(streamUrlFromLocation({ protocol: 'http:', host: 'h:8765', search: '' }),
    'ws://h:8765/v1/stream');
  assert.equal(streamUrlFromLocation({ protocol: 'https:', host: 'h', search: '?token=a b' }),
    'wss://h/v1/stream?token=a%20b');
  assert.equal(streamUrlFromLocation({ protocol: 'http:', host: 'h', search: '?stream=ws://x/y' }),
    'ws://x/y');
});

test('LiveState: gust is the max of the samples within 3 s of the latest one', () => {
  const s = new LiveState();
  assert.equal(s.gustMs(), null);
  const speeds = [9, 2, 3, 7, 4, 5]; // t = 0, 1000, ... 5000 ms
  speeds.forEach((v, i) => s.onMessage({ type: 'sample', t_ms: 1000 * i, speed_ms: v }));
  assert.equal(GUST_WINDOW_MS, 3000);
  assert.equal(s.gustMs(), 7); // t = 3000, 4000, 5000: not the 9 at t = 0 nor t = 2000
  assert.equal(s.speedMs(), 5);
});

test('LiveState: a new hello (restarted daemon) forgets the old samples', () => {
  const s = new LiveState();
  s.onMessage({ type: 'sample', t_ms: 900000, speed_ms: 9 });
  s.onMessage({ type: 'hello', model: { source: 'default' } });
  s.onMessage({ type: 'sample', t_ms: 1000, speed_ms: 2 });
  assert.equal(s.gustMs(), 2);
});

test('LiveState: model age on the data clock', () => {
  const s = new LiveState();
  s.onMessage({ type: 'hello', model: { source: 'default' } });
  assert.equal(s.modelAgeS(1e12), null);
  s.onMessage({ type: 'event', event: 'model', model: { source: 'fit', fitted_at_ms: 10000 } });
  assert.equal(s.modelAgeS(25000), 15); // no sample yet: the page's clock
  s.onMessage({ type: 'sample', t_ms: 14000, speed_ms: 1 });
  assert.equal(s.modelAgeS(1e12), 4);
});

test('sampleStats: population statistics', () => {
  const st = sampleStats([2, 4, 4, 4, 5, 5, 7, 9]);
  assert.deepEqual([st.count, st.mean, st.sigma, st.min, st.max], [8, 5, 2, 2, 9]);
  assert.equal(sampleStats([]).count, 0);
});

test('tufts are reproducible, uniform and inside the patch', () => {
  const HALF_M = 5, N = 5000;
  const a = makeTufts(N, HALF_M, 42);
  assert.deepEqual(a, makeTufts(N, HALF_M, 42));
  assert.notDeepEqual(a, makeTufts(N, HALF_M, 43));
  let sumX = 0, sumZ = 0;
  for (let i = 0; i < N; i++) {
    const [x, z, yaw, size, green, yellow, stiff] = a.subarray(TUFT_FLOATS * i, TUFT_FLOATS * (i + 1));
    assert.ok(Math.abs(x) <= HALF_M && Math.abs(z) <= HALF_M);
    assert.ok(yaw >= 0 && yaw < 2 * Math.PI && size >= 0.85 && size <= 1.15);
    assert.ok(green >= 0 && green < 1 && yellow >= 0 && yellow <= 0.6 && stiff >= 0.9 && stiff <= 1.1);
    sumX += x;
    sumZ += z;
  }
  // Uniform on [-5, 5]: mean 0, standard error 5 / sqrt(3) / sqrt(N) = 0.04; 5 sigma.
  const MEAN_TOL_M = 0.2;
  assert.ok(Math.abs(sumX / N) < MEAN_TOL_M && Math.abs(sumZ / N) < MEAN_TOL_M);
});

test('tuft template: one strip of blades joined by degenerate vertices', () => {
  const t = makeTuftTemplate(7);
  assert.equal(t.length, VERTS_PER_TUFT * TEMPLATE_FLOATS);
  const vert = (k) => t.subarray(TEMPLATE_FLOATS * k, TEMPLATE_FLOATS * (k + 1));
  const STRIDE = VERTS_PER_BLADE + 2; // a blade plus the two joining vertices
  for (let b = 0; b < BLADES_PER_TUFT; b++) {
    const first = b * STRIDE;
    const [t0, side0, ox, oz, len, width, yaw, green, yellow, stiff] = vert(first);
    assert.deepEqual([t0, side0], [0, -1]);
    assert.ok(Math.hypot(ox, oz) <= 1, 'offset inside the unit disk');
    assert.ok(len >= 0.55 && len <= 1.15 && width >= 0.7 && width <= 1.3 && yaw < 2 * Math.PI);
    assert.ok(green < 1 && yellow < 1 && stiff >= 0.75 && stiff <= 1.25);
    const tip = vert(first + VERTS_PER_BLADE - 1);
    assert.deepEqual([tip[0], tip[1]], [1, 0]);
    for (let k = first; k < first + VERTS_PER_BLADE; k++) {
      assert.deepEqual([...vert(k).subarray(2)], [...vert(first).subarray(2)], 'one blade, one set of traits');
    }
    if (b + 1 < BLADES_PER_TUFT) {
      assert.deepEqual([...vert(first + VERTS_PER_BLADE)], [...tip]); // repeated tip
      assert.deepEqual([...vert(first + VERTS_PER_BLADE + 1)], [...vert(first + STRIDE)]); // next base
    }
  }
  const r = mulberry32(1);
  const v = r();
  assert.ok(v >= 0 && v < 1 && v !== r());
});

test('ground mesh indices stay inside the vertex array', () => {
  const g = makeGroundMesh(5);
  const vertices = g.vertices.length / 5;
  assert.ok(vertices < 65536); // Uint16 indices
  assert.equal(g.indices.length % 3, 0);
  assert.ok(g.indices.every((i) => i < vertices));
});

// ---- Table 3 and the fits history (web/js/tables.js) -------------------------------------------

test('fmtSig: significant digits, exponent notation only outside [1e-4, 1e6)', () => {
  for (const [v, sig, want] of [
    [0.0333333, 3, '0.0333'], [1.2549, 3, '1.25'], [0.9114, 3, '0.911'], [83762, 3, '83800'],
    [0.123456, 2, '0.12'], [0.0021, 2, '0.0021'], [1234, 2, '1200'], [9.96, 2, '10'],
    [0.996, 2, '1.0'], [-0.0456, 2, '-0.046'], [0, 2, '0'], [2.5e19, 2, '2.5e+19'],
    [3e-5, 2, '3.0e-5'], [NaN, 2, '–'], [null, 2, '–'], [undefined, 3, '–'], [Infinity, 2, '–'],
  ]) assert.equal(fmtSig(v, sig), want, `fmtSig(${v}, ${sig})`);
});

test('paramCell: value ± sd with the sd to 2 significant digits', () => {
  for (const [key, value, sd, want] of [
    ['alpha', 1.78, 0.1234, '1.78 ± 0.12'],
    ['gamma', 2.1, 0.0456, '2.10 ± 0.046'],
    ['beta', 1.57, 0, '1.57 ± 0'],
    ['A', 83762, 1523, '83762 ± 1500'],
    ['B', 20941, 20000, '20941 ± 20000'],
    ['fm', 0.033333, 0.00214, '0.0333 ± 0.0021'],
    ['gm', 1.2549, 0.119, '1.25 ± 0.12'],
    ['alpha', 1.78, null, '1.78'], // sd not computable: the value alone
    ['alpha', 1.78, undefined, '1.78'], // the default model has no std_error
    ['fm', 0.0333, NaN, '0.0333'],
    ['alpha', null, 0.1, '– ± 0.10'],
    ['alpha', undefined, 0.1, '–'], // no model yet
  ]) {
    const c = paramCell(key, value, sd, undefined);
    assert.equal(c.text, want, `${key} ${value} ± ${sd}`);
    assert.equal(c.className, '');
  }
  // The fits history keeps the cell short: the sd goes to the tooltip.
  const h = paramCell('alpha', 1.78, 0.1234, undefined, { withSd: false });
  assert.deepEqual([h.text, h.title], ['1.78', 'α = 1.78 ± 0.12']);
});

test('paramCell: unidentified parameters are greyed; A and B whenever one of theirs is', () => {
  const all = { alpha: true, gamma: true, fm: true, gm: true };
  // [identified, the keys that must be greyed]
  for (const [identified, greyed] of [
    [all, []],
    [{ ...all, alpha: false }, ['A', 'B', 'alpha', 'beta']],
    [{ ...all, gamma: false }, ['A', 'B', 'beta', 'gamma']],
    [{ ...all, alpha: false, gamma: false }, ['A', 'B', 'alpha', 'beta', 'gamma']],
    [{ ...all, fm: false }, ['A', 'B', 'fm']],
    [{ ...all, gm: false }, ['A', 'B', 'gm']],
    [{ alpha: null, gamma: null, fm: null, gm: null }, []], // null: unknown (old rows), not greyed
    [undefined, []], // the default model
  ]) {
    for (const p of OLESEN_PARAMS) {
      const c = paramCell(p.key, 1.5, 0.1, identified);
      const want = greyed.includes(p.key);
      assert.equal(c.className.split(' ').includes('unidentified'), want,
        `${p.key} with ${JSON.stringify(identified)}`);
      assert.equal(c.title.includes(UNIDENTIFIED_TITLE), want);
    }
  }
  assert.equal(UNIDENTIFIED_TITLE, 'not determined by this window: prior-dominated');
});

test('paramCell: A and B that mean nothing show "—", greyed, with the value in the tooltip', () => {
  for (const [value, sd, shown, reason] of [
    [1.2e19, undefined, '—', 'above 1e9'], // the free fit on real wind, alpha at its bound
    [4.6e11, 1e11, '—', 'above 1e9'],
    [1.0000001e9, 1, '—', 'above 1e9'],
    [1e9, 1, '1.00e+9 ± 1.0', ''], // the limit itself is shown
    [5000, 5001, '—', 'uncertain by more than 100 %'],
    [5000, 5000, '5000 ± 5000', ''], // relative sd exactly 1 is still shown
    [-5000, 6000, '—', 'uncertain by more than 100 %'],
    [null, 3, '—', 'not finite'], // NaN arrives as JSON null
    [Infinity, undefined, '—', 'not finite'],
    [83762, null, '83762', ''],
  ]) {
    for (const key of ['A', 'B']) {
      const c = paramCell(key, value, sd, undefined);
      assert.equal(c.text, shown, `${key} = ${value} ± ${sd}`);
      assert.equal(scaleProblem(value, sd), reason);
      if (reason) {
        assert.ok(c.className.split(' ').includes('meaningless'));
        assert.ok(c.title.startsWith(`${key} = `) && c.title.includes(reason), c.title);
      } else {
        assert.equal(c.className, '');
      }
    }
  }
  assert.equal(paramCell('A', 1.2e19, 2.5e19, undefined).title,
    'A = 1.20e+19 ± 2.5e+19: not meaningful (above 1e9)');
  assert.equal(paramCell('A', null, undefined, undefined).title, 'A = NaN: not meaningful (not finite)');
  // Only A and B: a huge or uncertain shape parameter is shown as it is.
  assert.equal(paramCell('alpha', 2, 5, undefined).text, '2.00 ± 5.0');
  assert.equal(paramCell('gm', 2e10, undefined, undefined).text, '2.00e+10');
});

// The free fit of a window of real wind (alpha at its bound), as the model object carries it.
const HUGE_FIT = {
  source: 'fit', kind: 'olesen', A: 1.2e19, B: 4.6e11, alpha: 6, beta: 0.5, gamma: 2.33,
  fm: 0.0412, gm: 0.93, fit_id: 12,
  std_error: { A: null, B: null, alpha: 3.1, beta: 0.27, gamma: 0.41, fm: 0.0033, gm: 0.052 },
  identified: { alpha: false, gamma: true, fm: true, gm: true },
  prior: { source: 'case1', sequential: true },
};

test('table3Rows: A, B, f_m, G_m, alpha, beta, gamma with their ± and greying', () => {
  const rows = table3Rows(HUGE_FIT);
  assert.deepEqual(rows.map((r) => r.label), ['A', 'B', 'fₘ', 'Gₘ', 'α', 'β', 'γ']);
  const by = Object.fromEntries(rows.map((r) => [r.key, r.cell]));
  // [key, text, greyed]
  for (const [key, text, greyed] of [
    ['A', '—', true], ['B', '—', true], ['fm', '0.0412 ± 0.0033', false], ['gm', '0.930 ± 0.052', false],
    ['alpha', '6.00 ± 3.1', true], ['beta', '0.50 ± 0.27', true], ['gamma', '2.33 ± 0.41', false],
  ]) {
    assert.equal(by[key].text, text, key);
    assert.equal(by[key].className.includes('unidentified'), greyed, key);
  }
  for (const r of rows) assert.ok(!/e\+1\d/.test(r.cell.text), `no 1e19 in a cell: ${r.cell.text}`);

  // The default model: values only, nothing greyed, f_m and G_m of its preset.
  const def = table3Rows({ source: 'default', preset: 'case1', A: 83762, B: 20941, alpha: 1.78,
    beta: 1.57, gamma: 2.1, fm: 0.0069568, gm: 0.27727 });
  assert.deepEqual(def.map((r) => r.cell.text), ['83762', '20941', '0.00696', '0.277', '1.78', '1.57', '2.10']);
  assert.ok(def.every((r) => r.cell.className === '' && r.cell.title === ''));
  // No model yet, and a model from a daemon without fm/gm.
  assert.ok(table3Rows(null).every((r) => r.cell.text === '–'));
  const old = table3Rows({ source: 'default', A: 200, B: 50, alpha: 1, beta: 5 / 3, gamma: 1 });
  assert.deepEqual(old.map((r) => r.cell.text), ['200', '50', '–', '–', '1.00', '1.67', '1.00']);
});

test('table3Caption: the prior of a fit, "default model" otherwise', () => {
  for (const [m, want] of [
    [HUGE_FIT, 'prior: case1, sequential'],
    [{ ...HUGE_FIT, prior: { source: 'kaimal', sequential: false } }, 'prior: kaimal'],
    [{ ...HUGE_FIT, prior: { source: 'none', sequential: false } }, 'prior: none'],
    [{ ...HUGE_FIT, prior: undefined }, 'prior: unknown'],
    [{ source: 'default', preset: 'case2' }, 'default model'],
    [null, ''],
  ]) assert.equal(table3Caption(m), want);
});

test('FIT_COLUMNS: f_m and G_m columns, unidentified alpha/gamma greyed, no 1e19', () => {
  const labels = FIT_COLUMNS.map((c) => c.label);
  for (const l of ['A', 'B', 'fₘ', 'Gₘ', 'α', 'β', 'γ']) assert.ok(labels.includes(l), l);
  const cell = (row, label) => {
    const v = FIT_COLUMNS.find((c) => c.label === label).format(row);
    return typeof v === 'string' ? { text: v, className: '', title: '' } : v;
  };
  const row = { id: 3, t_ms: 1765600000000, window_samples: 1024, mean_speed_ms: 3.8, sigma_ms: 1.1,
    ustar_ms: 0.4, A: 1.2e19, B: 4.6e11, alpha: 6, beta: 0.5, gamma: 2.33, fm: 0.0412, gm: 0.93,
    A_se: null, B_se: null, alpha_se: 3.1, beta_se: 0.27, gamma_se: null, fm_se: 0.0033, gm_se: 0.052,
    identified: { alpha: false, gamma: true, fm: true, gm: true },
    prior: { source: 'case1', sequential: true }, cost: 12.5, converged: true };
  // [label, text, greyed, title contains]
  for (const [label, text, greyed, title] of [
    ['A', '—', true, 'A = 1.20e+19'], ['B', '—', true, 'B = 4.60e+11'],
    ['fₘ', '0.0412', false, '± 0.0033'], ['Gₘ', '0.930', false, '± 0.052'],
    ['α', '6.00', true, UNIDENTIFIED_TITLE], ['β', '0.50', true, '± 0.27'], ['γ', '2.33', false, ''],
  ]) {
    const c = cell(row, label);
    assert.equal(c.text, text, label);
    assert.equal(c.className.includes('unidentified'), greyed, label);
    assert.ok(c.title.includes(title), `${label}: ${c.title}`);
  }
  // A row stored before the prior existed: identified null, no *_se, not greyed.
  const old = { ...row, A: 83762, B: 20941, alpha: 1.78, gamma: 2.1, A_se: undefined, B_se: undefined,
    alpha_se: undefined, identified: { alpha: null, gamma: null, fm: null, gm: null } };
  for (const label of ['A', 'B', 'α', 'γ']) assert.equal(cell(old, label).className, '', label);
  assert.equal(cell(old, 'A').text, '83762');
  const noIdentified = { ...old, identified: undefined };
  assert.equal(cell(noIdentified, 'α').className, '');
});
