#!/usr/bin/env node
// Browser test of the web client (web/) against a real windlogd fed by am4204-sim, in headless
// Chromium (software WebGL: SwiftShader) driven by playwright-core.
//
//   node tests/browser/run.mjs --windlogd BUILD/daemon/windlogd --sim BUILD/sim/am4204-sim \
//        --web-root web --out BUILD/browser-screenshots [--bench]
//
// Checks: the page loads, connects and receives frames; the canvas shows grass (not blank) and
// two screenshots a second apart differ where the grass is; the HUD's fps and frame counters
// advance; the controls change the blade count and the subscription's height; the dashboard's
// spectrum shows all four curves and the session browser opens a session; killing windlogd
// shows "offline" and restarting it makes both pages reconnect by themselves. Also measures
// fps and per-frame JS time at a few blade counts (--bench: more counts and two viewports).
// Screenshots and daemon logs go to --out. Every wait is bounded; prints "N passed, M failed".

import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { decodePng, regionStats, changedFraction } from './png.mjs';

const CHROMIUM = process.env.WINDLOG_CHROMIUM || '/usr/bin/chromium';
const CHROMIUM_ARGS = ['--headless=new', '--no-sandbox', '--enable-unsafe-swiftshader',
  '--use-angle=swiftshader', '--ignore-gpu-blocklist', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'];
const VIEWPORT = { width: 1280, height: 720 };
// Where the grass is in the default camera view at VIEWPORT, clear of the HUD and controls.
const GRASS_REGION = { x: 360, y: 380, w: 560, h: 320 };
const MIN_GREEN_FRACTION = 0.3; // pixels with green the largest channel
const MIN_LUMA_STDDEV = 6; // blades and gaps, not a flat fill
const PIXEL_CHANGE_THRESHOLD = 24; // of 255, per channel
const MIN_CHANGED_FRACTION = 0.01; // of the grass region, between shots 1 s apart

const WAIT = { start: 15000, frames: 20000, fit: 45000, offline: 8000, reconnect: 20000 };
const TOTAL_BUDGET_MS = 150000; // hard stop, about twice what a run takes (--bench: 360 s)

// ---- arguments ----------------------------------------------------------------------------------

function parseArgs(argv) {
  const a = { bench: false };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    if (k === '--bench') a.bench = true;
    else if (['--windlogd', '--sim', '--web-root', '--out'].includes(k)) a[k.slice(2)] = argv[++i];
    else throw new Error(`unknown argument ${k}`);
  }
  for (const k of ['windlogd', 'sim', 'web-root', 'out']) if (!a[k]) throw new Error(`--${k} is required`);
  return a;
}

const args = parseArgs(process.argv.slice(2));
const webRoot = path.resolve(args['web-root']);
const outDir = path.resolve(args.out);
fs.mkdirSync(outDir, { recursive: true });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'windlog-browser-'));

// ---- results ------------------------------------------------------------------------------------

const results = [];
function check(name, ok, detail = '') {
  results.push({ name, ok: Boolean(ok) });
  console.log(`${ok ? 'PASS' : 'FAIL'} ${name}${detail ? ` — ${detail}` : ''}`);
  return Boolean(ok);
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function waitUntil(fn, timeoutMs, intervalMs = 100) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    try {
      const v = await fn();
      if (v) return v;
    } catch { /* not yet */ }
    if (Date.now() > end) return null;
    await sleep(intervalMs);
  }
}

// ---- processes ----------------------------------------------------------------------------------

const children = new Set();
function start(name, cmd, argv) {
  const log = fs.openSync(path.join(outDir, `${name}.log`), 'w');
  const child = spawn(cmd, argv, { stdio: ['ignore', log, log] });
  child.exitInfo = null;
  child.on('exit', (code, signal) => { child.exitInfo = { code, signal }; children.delete(child); });
  children.add(child);
  return child;
}

async function stop(child, signal = 'SIGTERM') {
  if (!child || child.exitInfo) return;
  child.kill(signal);
  if (await waitUntil(() => child.exitInfo, 5000, 50)) return;
  child.kill('SIGKILL');
  await waitUntil(() => child.exitInfo, 2000, 50);
}

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

const tty = path.join(tmp, 'tty');
const db = path.join(tmp, 'windlog.db');
let port = 0;
let daemonRuns = 0;

function startDaemon() {
  daemonRuns += 1;
  // A 512-sample window refitted every 128 samples, with the sim at 20x: the first fit lands
  // about 26 s after start (the dashboard is checked later than that), not after the default
  // 1024 samples (~51 s). 256 would be quicker, but fits that short often end at the bounds.
  return start(`windlogd-${daemonRuns}`, args.windlogd, [
    '--port', tty, '--db', db, '--listen', `127.0.0.1:${port}`, '--sample-clock', 'frames',
    '--server.web_root', webRoot, '--model.window', '512', '--model.refit_every', '128',
    '--log.level', 'info',
  ]);
}

async function httpOk(url) {
  const res = await fetch(url, { signal: AbortSignal.timeout(2000) });
  return res.ok;
}

// ---- page helpers -------------------------------------------------------------------------------

async function shot(page, name) {
  const file = path.join(outDir, `${name}.png`);
  const buf = await page.screenshot({ path: file });
  return decodePng(buf);
}

const hook = (page) => page.evaluate(() => window.windlog.snapshot());

async function setBlades(page, n) {
  await page.evaluate((count) => {
    const el = document.getElementById('blades');
    el.value = String((1000 * Math.log(count / 1000)) / Math.log(200));
    el.dispatchEvent(new Event('input'));
  }, n);
}

// Rendered fps and mean JS time per animation frame over durationMs (after a settling pause).
async function measure(page, settleMs, durationMs) {
  await sleep(settleMs);
  const a = await hook(page);
  const t0 = Date.now();
  await sleep(durationMs);
  const b = await hook(page);
  const dt = (Date.now() - t0) / 1000;
  const frames = b.renderedFrames - a.renderedFrames;
  return {
    blades: b.bladeCount,
    fps: frames / dt,
    jsMs: frames > 0 ? (b.jsTotalMs - a.jsTotalMs) / frames : NaN,
    streamHz: (b.framesReceived - a.framesReceived) / dt,
    frameHandleMs: b.frameHandleMs,
  };
}

// ---- the test -----------------------------------------------------------------------------------

async function run() {
  for (const [k, p] of [['windlogd', args.windlogd], ['sim', args.sim], ['chromium', CHROMIUM]]) {
    if (!check(`${k} exists`, fs.existsSync(p), p)) return;
  }
  port = await freePort();
  const sim = start('am4204-sim', args.sim, ['--link', tty, '--preset', 'case1', '--speedup', '20']);
  if (!check('am4204-sim made its pty', await waitUntil(() => fs.existsSync(tty), WAIT.start))) return;

  let daemon = startDaemon();
  const base = `http://127.0.0.1:${port}`;
  if (!check('windlogd serves the page', await waitUntil(() => httpOk(`${base}/`), WAIT.start, 200),
    base)) return;

  const context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
    executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true, viewport: VIEWPORT,
  });
  const pageErrors = [];
  try {
    const page = context.pages()[0] ?? await context.newPage();
    page.on('pageerror', (e) => pageErrors.push(`renderer: ${e.message}`));
    await page.goto(`${base}/?aa=0`, { timeout: WAIT.start });

    const live = await page.waitForFunction(() => window.windlog && window.windlog.connected &&
      window.windlog.framesReceived >= 10 && window.windlog.renderedFrames >= 2, null,
      { timeout: WAIT.frames }).then(() => true, () => false);
    const s0 = await hook(page);
    check('renderer connects and receives frames', live,
      `frames ${s0.framesReceived}, glRenderer ${s0.glRenderer}, error ${s0.lastError ?? s0.glError}`);
    check('WebGL2 renderer initialised', s0.glError === null, s0.glError ?? '');
    const encoding = await page.evaluate(() => window.windlog.subscribed?.subscription?.encoding);
    check('renderer subscribes to f16 frames (RG16F upload)', encoding === 'f16', `encoding ${encoding}`);

    const hudA = await page.evaluate(() => ({ frames: document.getElementById('hud-frames').textContent,
      fps: document.getElementById('hud-fps').textContent }));
    const imgA = await shot(page, 'renderer-1');
    await sleep(1000);
    const imgB = await shot(page, 'renderer-2');
    const stats = regionStats(imgA, GRASS_REGION);
    check('canvas shows grass (not blank)', stats.greenFraction > MIN_GREEN_FRACTION &&
      stats.lumaStdDev > MIN_LUMA_STDDEV,
      `green ${(100 * stats.greenFraction).toFixed(1)} %, luma sd ${stats.lumaStdDev.toFixed(1)}`);
    const moved = changedFraction(imgA, imgB, GRASS_REGION, PIXEL_CHANGE_THRESHOLD);
    check('grass moves between screenshots 1 s apart', moved > MIN_CHANGED_FRACTION,
      `${(100 * moved).toFixed(2)} % of grass pixels changed`);

    await sleep(1000);
    const hudB = await page.evaluate(() => ({ frames: document.getElementById('hud-frames').textContent,
      fps: document.getElementById('hud-fps').textContent }));
    const framesA = parseInt(hudA.frames, 10), framesB = parseInt(hudB.frames, 10);
    check('HUD frame counter advances', framesB > framesA, `${hudA.frames} -> ${hudB.frames}`);
    check('HUD fps is live', Number(hudB.fps) > 0, `fps ${hudB.fps}`);
    const s1 = await hook(page);
    // Gaps in seq are frames the page never got: the server skips ticks when its loop runs late
    // and drops queued frames for slow clients. The HUD must show exactly what the page counted.
    // The HUD refreshes every 250 ms: its count must lie between the page's count before the
    // last refresh and its count now.
    const droppedBefore = (await hook(page)).droppedFrames;
    await sleep(400);
    const [hudDropped, droppedNow] = await page.evaluate(() =>
      [document.getElementById('hud-dropped').textContent, window.windlog.droppedFrames]);
    const shown = parseInt(hudDropped, 10);
    check('HUD shows the dropped-frame count, no malformed frames',
      shown >= droppedBefore && shown <= droppedNow && s1.badFrames === 0,
      `HUD "${hudDropped}", seq gaps ${droppedBefore}..${droppedNow}, server-reported ${s1.serverDropped}, bad ${s1.badFrames}`);
    check('HUD shows speed and gust from the samples channel',
      Number.isFinite(s1.speedMs) && Number.isFinite(s1.gustMs) && s1.gustMs >= s1.speedMs,
      `speed ${s1.speedMs}, gust ${s1.gustMs}`);

    // Controls: the blade count is the draw's instance count; the grass height re-subscribes.
    await setBlades(page, 5000);
    // The slider is logarithmic with 1000 steps: the count lands within 0.6 % of the target.
    const bladesOk = await waitUntil(async () => Math.abs((await hook(page)).bladeCount - 5000) < 30, 3000);
    check('blade count control', bladesOk, `bladeCount ${(await hook(page)).bladeCount}`);
    await page.evaluate(() => {
      const el = document.getElementById('height');
      el.value = '1';
      el.dispatchEvent(new Event('input'));
    });
    const heightOk = await waitUntil(async () => {
      const s = await hook(page);
      return s.subscribed?.subscription?.height_m === 1 && Math.abs(s.frameHeightM - 1) < 1e-6;
    }, 5000);
    const s2 = await hook(page);
    check('grass height re-subscribes at the new height', heightOk,
      `subscribed ${s2.subscribed?.subscription?.height_m}, frame ${s2.frameHeightM}, mean ${s2.meanSpeedMs}`);
    await page.evaluate(() => {
      const el = document.getElementById('height');
      el.value = '0.5';
      el.dispatchEvent(new Event('input'));
    });

    // Orbit camera: keyboard, mouse drag and wheel.
    const cam0 = (await hook(page)).camera;
    await page.focus('#field');
    await page.keyboard.press('ArrowLeft');
    await page.keyboard.press('+');
    const cam1 = (await hook(page)).camera;
    await page.mouse.move(640, 500);
    await page.mouse.down();
    await page.mouse.move(700, 530, { steps: 3 }); // right and down: orbit, and look from higher
    await page.mouse.up();
    const cam2 = (await hook(page)).camera;
    await page.mouse.wheel(0, 300);
    const cam3 = await waitUntil(async () => {
      const c = (await hook(page)).camera;
      return c.distanceM > cam2.distanceM ? c : null;
    }, 2000);
    check('orbit camera: keys rotate and zoom, drag orbits, wheel zooms',
      cam1.azimuthRad > cam0.azimuthRad && cam1.distanceM < cam0.distanceM &&
      cam2.azimuthRad < cam1.azimuthRad && cam2.elevationRad > cam1.elevationRad && cam3,
      `${JSON.stringify(cam0)} -> ${JSON.stringify(cam3 ?? cam2)}`);

    // Performance in software WebGL.
    const counts = args.bench ? [1000, 5000, 20000, 50000, 100000, 200000] : [1000, 20000, 200000];
    const perf = [];
    for (const n of counts) {
      await setBlades(page, n);
      perf.push(await measure(page, 500, args.bench ? 4000 : 2000));
    }
    console.log(`perf at ${VIEWPORT.width}x${VIEWPORT.height} (${s0.glRenderer}):`);
    for (const p of perf) {
      console.log(`  ${String(p.blades).padStart(6)} blades: ${p.fps.toFixed(1)} fps, JS ${p.jsMs.toFixed(2)} ms/frame, ` +
        `stream ${p.streamHz.toFixed(1)} Hz, decode+upload ${p.frameHandleMs.toFixed(3)} ms/frame`);
    }
    check('renders at every blade count', perf.every((p) => p.fps > 0));
    await setBlades(page, 20000);
    if (args.bench) {
      await page.setViewportSize({ width: 640, height: 360 });
      for (const n of [1000, 20000, 200000]) {
        await setBlades(page, n);
        const p = await measure(page, 500, 4000);
        console.log(`  640x360 ${String(p.blades).padStart(6)} blades: ${p.fps.toFixed(1)} fps, JS ${p.jsMs.toFixed(2)} ms/frame`);
      }
      await page.setViewportSize(VIEWPORT);
      await setBlades(page, 20000);
    }

    // Dashboard: needs a fitted window (the short test window arrives ~13 s after start).
    const dash = await context.newPage();
    dash.on('pageerror', (e) => pageErrors.push(`dashboard: ${e.message}`));
    await dash.setViewportSize({ width: 1280, height: 1100 });
    await dash.goto(`${base}/dashboard.html`, { timeout: WAIT.start });
    const curves = await dash.waitForFunction(() => {
      const c = window.windlogDashboard?.spectrumCurves ?? [];
      const want = ['measured', 'olesen', 'kaimal', 'kolmogorov'];
      return want.every((n) => c.some((x) => x.name === n && x.points > 0)) ? c : null;
    }, null, { timeout: WAIT.fit, polling: 500 }).then((h) => h.jsonValue(), () => null);
    const d0 = await dash.evaluate(() => ({ ...window.windlogDashboard }));
    check('dashboard spectrum shows measured, Olesen, Kaimal-Simiu and Kolmogorov', curves,
      JSON.stringify(curves ?? d0.spectrumCurves) + (d0.spectrumError ? ` (${d0.spectrumError})` : ''));
    const dataCurves = await dash.evaluate(() => document.getElementById('spectrum-plot').dataset.curves);
    check('spectrum canvas lists its curves', dataCurves === 'measured,olesen,kaimal,kolmogorov', dataCurves);
    const speedOk = await waitUntil(async () => (await dash.evaluate(() => window.windlogDashboard.samples)) > 10, 5000);
    check('dashboard plots the 1 Hz speed', speedOk);
    const fitsOk = await waitUntil(async () => (await dash.evaluate(() => window.windlogDashboard.fits)) > 0, 5000);
    check('dashboard lists the fits', fitsOk);
    await shot(dash, 'dashboard');
    await dash.click('#sessions tbody tr');
    const opened = await waitUntil(() => dash.evaluate(() => window.windlogDashboard.openedSession), 5000);
    check('session browser opens a session', opened && opened.stats.count > 0 && opened.fits > 0,
      JSON.stringify(opened));
    await shot(dash, 'dashboard-session');

    // Kill the daemon: both pages go offline; restart it: both come back by themselves.
    const before = await hook(page);
    await stop(daemon, 'SIGKILL');
    const off = await waitUntil(async () => !(await hook(page)).connected, WAIT.offline);
    await sleep(300);
    const bannerShown = await page.evaluate(() => !document.getElementById('offline').hidden);
    await shot(page, 'renderer-offline');
    check('renderer shows offline when windlogd dies', off && bannerShown);
    daemon = startDaemon();
    const back = await waitUntil(async () => {
      const s = await hook(page);
      return s.connected && s.connects > before.connects && s.framesReceived > before.framesReceived + 10;
    }, WAIT.reconnect, 200);
    const after = await hook(page);
    check('renderer reconnects by itself after a restart', back,
      `connects ${before.connects} -> ${after.connects}, frames ${before.framesReceived} -> ${after.framesReceived}`);
    const dashBack = await waitUntil(() => dash.evaluate(() => window.windlogDashboard.connected &&
      window.windlogDashboard.loads >= 2), WAIT.reconnect, 200);
    check('dashboard reconnects by itself after a restart', dashBack);
    await shot(page, 'renderer-reconnected');
    check('no uncaught page errors', pageErrors.length === 0, pageErrors.join(' | '));
  } finally {
    await context.close();
    await stop(daemon);
    await stop(sim);
  }
}

const budget = setTimeout(() => {
  console.log('FAIL whole test within its time budget');
  for (const c of children) c.kill('SIGKILL');
  process.exit(1);
}, args.bench ? 360000 : TOTAL_BUDGET_MS);

const t0 = Date.now();
try {
  await run();
} catch (e) {
  check('test ran without an exception', false, e.stack ?? String(e));
} finally {
  for (const c of [...children]) await stop(c);
  clearTimeout(budget);
  fs.rmSync(tmp, { recursive: true, force: true });
}
const failed = results.filter((r) => !r.ok).length;
console.log(`screenshots and logs: ${outDir} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
console.log(`${results.length - failed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
