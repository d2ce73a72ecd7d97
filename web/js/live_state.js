// What the HUD shows, derived from stream messages; no DOM here, so it is easy to reason about.
//
// speed: the latest 1 Hz sample (channel "samples", measured at the sensor height).
// gust:  the maximum of the 1 Hz samples whose t_ms lies within GUST_WINDOW_MS of the latest
//        one (the 3-second gust; on the samples' own clock, so it is right under --speedup too).
// model age: from the model's fitted_at_ms to the latest sample's t_ms (the data clock), or to
//        the page's clock before any sample arrived.

export const GUST_WINDOW_MS = 3000;
const KEEP_SAMPLES = 64;

export class LiveState {
  constructor() {
    this.samples = []; // [{t_ms, speed_ms}], oldest first
    this.model = null;
    this.device = null;
    this.sensorHeightM = null;
    this.alpha = null;
    this.lastFrame = null;
  }

  onMessage(msg) {
    if (msg.type === 'hello') {
      // A new connection may be a restarted daemon with a new session and its own clock.
      this.samples = [];
      this.model = msg.model ?? null;
      this.device = msg.device ?? null;
      this.sensorHeightM = msg.sensor_height_m ?? null;
      this.alpha = msg.alpha ?? null;
    } else if (msg.type === 'sample') {
      this.addSample(msg.t_ms, msg.speed_ms);
    } else if (msg.type === 'event') {
      if (msg.event === 'model' && msg.model) this.model = msg.model;
      else if (msg.event === 'device') this.device = msg;
    }
  }

  addSample(tMs, speedMs) {
    if (!Number.isFinite(tMs) || !Number.isFinite(speedMs)) return;
    this.samples.push({ t_ms: tMs, speed_ms: speedMs });
    if (this.samples.length > KEEP_SAMPLES) this.samples.splice(0, this.samples.length - KEEP_SAMPLES);
  }

  onFrame(frame) {
    this.lastFrame = frame;
  }

  speedMs() {
    return this.samples.length ? this.samples[this.samples.length - 1].speed_ms : null;
  }

  gustMs() {
    if (!this.samples.length) return null;
    const newest = this.samples[this.samples.length - 1].t_ms;
    let g = -Infinity;
    for (let i = this.samples.length - 1; i >= 0; i--) {
      const s = this.samples[i];
      if (s.t_ms <= newest - GUST_WINDOW_MS) break;
      g = Math.max(g, s.speed_ms);
    }
    return g;
  }

  modelAgeS(nowMs) {
    const m = this.model;
    if (!m || m.source !== 'fit' || !Number.isFinite(m.fitted_at_ms)) return null;
    const ref = this.samples.length ? this.samples[this.samples.length - 1].t_ms : nowMs;
    return Math.max(0, (ref - m.fitted_at_ms) / 1000);
  }
}
