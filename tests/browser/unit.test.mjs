// Unit tests of the web client's DOM-free modules (node:test; no browser needed):
//   node --test tests/browser/unit.test.mjs
// Frames are built here by an encoder written from docs/protocol.md section 4, independently
// of web/js/frame.js.

import test from 'node:test';
import assert from 'node:assert/strict';
import { decodeFrame } from '../../web/js/frame.js';
import { StreamClient, streamUrlFromLocation } from '../../web/js/stream.js';
import { LiveState, GUST_WINDOW_MS } from '../../web/js/live_state.js';
import { sampleStats } from '../../web/js/stats.js';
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
