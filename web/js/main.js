// The grass field page: wires the stream, the renderer, the camera, the controls and the HUD,
// and publishes a read-only window.windlog for tests and curious people.
//
// Page parameters (all optional): ?blades=N&height=M&rate=HZ&grid=N&token=T&stream=ws://...

import { StreamClient, streamUrlFromLocation } from './stream.js';
import { GrassRenderer, MIN_BLADES, MAX_BLADES } from './grass.js';
import { OrbitCamera } from './camera.js';
import { LiveState } from './live_state.js';

const params = new URLSearchParams(location.search);
const num = (name, dflt, lo, hi) => {
  const v = Number(params.get(name));
  return params.has(name) && Number.isFinite(v) ? Math.min(hi, Math.max(lo, v)) : dflt;
};

const PATCH_HALF_M = 5;
const GRID_N = Math.round(num('grid', 64, 2, 64));
// The grid covers the patch's diagonal, so any wind direction fills the patch.
const GRID_SPACING_M = (2 * Math.SQRT2 * PATCH_HALF_M) / (GRID_N - 1);
const RATE_HZ = num('rate', 30, 1, 60);
const FPS_WINDOW_MS = 2000;
const HUD_INTERVAL_MS = 250;
const RESUBSCRIBE_DEBOUNCE_MS = 250;

const $ = (id) => document.getElementById(id);
const canvas = $('field');
// ?aa=0 turns multisampling off (it costs much more than the grass on a software renderer).
const gl = canvas.getContext('webgl2', { antialias: params.get('aa') !== '0', powerPreference: 'high-performance' });

const live = new LiveState();
const perf = {
  fps: 0,
  renderedFrames: 0,
  jsFrameMs: 0, // mean JS time of one animation frame (CPU side, incl. issuing WebGL calls)
  jsFrameMsMax: 0,
  jsTotalMs: 0, // sum over every animation frame, so a test can average over any interval
  frameHandleMs: 0, // mean JS time to decode + upload one stream frame
  stamps: [], // {t, js} of recent animation frames
};

let renderer = null;
let glError = null;
if (!gl) {
  $('nogl').hidden = false;
  glError = 'no WebGL2 context';
} else {
  try {
    renderer = new GrassRenderer(gl, { patchHalfM: PATCH_HALF_M });
  } catch (e) {
    glError = String(e);
    $('nogl').hidden = false;
    $('nogl').textContent = `WebGL2 setup failed: ${glError}`;
  }
}

// A lost context (GPU reset, driver update) is restored by the browser if we ask; rebuilding
// every GL object is what a reload does, and the stream reconnects by itself.
canvas.addEventListener('webglcontextlost', (e) => e.preventDefault());
canvas.addEventListener('webglcontextrestored', () => location.reload());

const bladeSlider = $('blades');
const heightSlider = $('height');
const bladesFromSlider = (v) => Math.round(MIN_BLADES * (MAX_BLADES / MIN_BLADES) ** (v / 1000));
const sliderFromBlades = (n) => (1000 * Math.log(n / MIN_BLADES)) / Math.log(MAX_BLADES / MIN_BLADES);

let bladeCount = Math.round(num('blades', 20000, MIN_BLADES, MAX_BLADES));
let grassHeightM = num('height', 0.5, 0.05, 2);
bladeSlider.value = String(sliderFromBlades(bladeCount));
heightSlider.value = String(grassHeightM);

function subscription() {
  return {
    grid: { nx: GRID_N, ny: GRID_N, dx_m: GRID_SPACING_M, dy_m: GRID_SPACING_M },
    rate_hz: RATE_HZ,
    height_m: grassHeightM,
    components: ['u', 'v'],
    channels: ['samples'],
    // Half-size frames: binary16 is the RG16F texture's own format (docs/renderer.md).
    encoding: 'f16',
  };
}

function applyControls() {
  if (renderer) {
    renderer.setBladeCount(bladeCount);
    bladeCount = renderer.bladeCount; // whole tufts
    renderer.grassHeightM = grassHeightM;
  }
  $('blades-out').textContent = bladeCount.toLocaleString('en-US');
  $('height-out').textContent = `${grassHeightM.toFixed(2)} m`;
}
applyControls();

const stream = new StreamClient(streamUrlFromLocation(location), subscription(), {
  onFrame(frame) {
    const t0 = performance.now();
    live.onFrame(frame);
    if (renderer) renderer.pushFrame(frame, t0);
    const dt = performance.now() - t0;
    perf.frameHandleMs = perf.frameHandleMs ? 0.95 * perf.frameHandleMs + 0.05 * dt : dt;
  },
  onMessage(msg) {
    live.onMessage(msg);
  },
  onState() {
    updateHud();
  },
});

bladeSlider.addEventListener('input', () => {
  bladeCount = bladesFromSlider(Number(bladeSlider.value));
  applyControls();
});
let resubscribeTimer = null;
heightSlider.addEventListener('input', () => {
  grassHeightM = Number(heightSlider.value);
  applyControls();
  // The server scales the wind to the new height (power law): re-subscribe, but not on every
  // pixel of a drag.
  clearTimeout(resubscribeTimer);
  resubscribeTimer = setTimeout(() => stream.setSubscription(subscription()), RESUBSCRIBE_DEBOUNCE_MS);
});

const camera = new OrbitCamera();
camera.attach(canvas, window);

function resize() {
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
}

function frameLoop(now) {
  const t0 = performance.now();
  resize();
  if (renderer) renderer.render(camera.viewProjection(canvas.width / canvas.height), t0,
    canvas.width, canvas.height);
  const dt = performance.now() - t0;

  perf.renderedFrames += 1;
  perf.jsTotalMs += dt;
  // fps and JS time over the frames of the last FPS_WINDOW_MS, but always at least the last
  // two frames, so a page slower than 1 / FPS_WINDOW_MS still shows a rate.
  perf.stamps.push({ t: now, js: dt });
  while (perf.stamps.length > 2 && perf.stamps[0].t <= now - FPS_WINDOW_MS) perf.stamps.shift();
  const span = now - perf.stamps[0].t;
  perf.fps = span > 0 ? ((perf.stamps.length - 1) * 1000) / span : 0;
  perf.jsFrameMs = perf.stamps.reduce((a, s) => a + s.js, 0) / perf.stamps.length;
  perf.jsFrameMsMax = Math.max(...perf.stamps.map((s) => s.js));
  requestAnimationFrame(frameLoop);
}
requestAnimationFrame(frameLoop);

const fmt = (v, unit, digits = 2) => (v === null || !Number.isFinite(v) ? '–' : `${v.toFixed(digits)} ${unit}`);

function modelText() {
  const m = live.model;
  if (!m) return '–';
  if (m.source === 'fit') {
    const age = live.modelAgeS(Date.now());
    return `fit #${m.fit_id ?? '?'} · ${age === null ? '?' : `${age.toFixed(0)} s old`}`;
  }
  return `default (${m.preset ?? m.kind ?? '?'}) · no fit yet`;
}

function updateHud() {
  const state = stream.state;
  const el = $('hud-state');
  // A subscription the server refused (an error and no `subscribed`) would otherwise be silent.
  const refused = state === 'live' && !stream.subscribed && stream.lastError;
  el.textContent = refused ? `refused · ${stream.lastError}`
    : state === 'live' ? `live · ${stream.url.replace(/\?.*$/, '')}` : state;
  el.className = `state-${refused ? 'offline' : state}`;
  const off = state !== 'live';
  $('offline').hidden = !off;
  if (off) {
    const wait = Math.max(0, stream.nextRetryMs - performance.now());
    $('offline-detail').textContent = state === 'connecting'
      ? '· connecting…' : `· retrying in ${(wait / 1000).toFixed(1)} s`;
  }
  $('hud-speed').textContent = fmt(live.speedMs(), 'm/s');
  $('hud-speed-where').textContent = live.sensorHeightM ? `1 Hz at ${live.sensorHeightM} m` : '';
  $('hud-gust').textContent = fmt(live.gustMs(), 'm/s');
  const f = live.lastFrame;
  $('hud-mean').textContent = f ? `${fmt(f.meanSpeedMs, 'm/s')} at ${f.heightM.toFixed(2)} m` : '–';
  $('hud-model').textContent = modelText();
  const dev = live.device;
  $('hud-device').textContent = f && f.deviceOffline ? 'offline (low band frozen)' : dev ? dev.status : '–';
  $('hud-fps').textContent = perf.fps.toFixed(1);
  $('hud-js').textContent = `JS ${perf.jsFrameMs.toFixed(2)} ms/frame · ${bladeCount.toLocaleString('en-US')} blades`;
  $('hud-frames').textContent = `${stream.framesReceived} (${RATE_HZ} Hz, seq ${stream.lastSeq})`;
  $('hud-dropped').textContent = `${stream.gapDropped}` +
    (stream.serverDropped ? ` (server reports ${stream.serverDropped})` : '');
}
setInterval(updateHud, HUD_INTERVAL_MS);

// Read-only view for tests (tests/browser/run.mjs) and the console.
const hook = {};
const getters = {
  connected: () => stream.state === 'live',
  state: () => stream.state,
  framesReceived: () => stream.framesReceived,
  droppedFrames: () => stream.gapDropped,
  serverDropped: () => stream.serverDropped,
  badFrames: () => stream.badFrames,
  connects: () => stream.connects,
  lastSeq: () => stream.lastSeq,
  lastError: () => stream.lastError,
  subscribed: () => stream.subscribed,
  fps: () => perf.fps,
  renderedFrames: () => perf.renderedFrames,
  jsFrameMs: () => perf.jsFrameMs,
  jsFrameMsMax: () => perf.jsFrameMsMax,
  jsTotalMs: () => perf.jsTotalMs,
  frameHandleMs: () => perf.frameHandleMs,
  bladeCount: () => (renderer ? renderer.bladeCount : 0),
  grassHeightM: () => grassHeightM,
  speedMs: () => live.speedMs(),
  gustMs: () => live.gustMs(),
  meanSpeedMs: () => (live.lastFrame ? live.lastFrame.meanSpeedMs : null),
  frameHeightM: () => (live.lastFrame ? live.lastFrame.heightM : null),
  modelSource: () => (live.model ? live.model.source : null),
  camera: () => ({ azimuthRad: camera.azimuthRad, elevationRad: camera.elevationRad,
    distanceM: camera.distanceM, target: [...camera.target] }),
  glError: () => glError,
  glRenderer: () => {
    if (!gl) return null;
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  },
};
for (const [name, get] of Object.entries(getters)) Object.defineProperty(hook, name, { get, enumerable: true });
Object.defineProperty(hook, 'snapshot', { value: () => Object.fromEntries(Object.keys(getters).map((k) => [k, hook[k]])) });
Object.freeze(hook);
Object.defineProperty(window, 'windlog', { value: hook, writable: false });

stream.start();
