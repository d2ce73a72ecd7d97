// WebSocket client for stream protocol v1 (docs/protocol.md): hello, subscribe, binary frames,
// events; reconnects by itself with exponential backoff and counts what was lost.
//
// Dropped frames are counted once, from gaps in `seq` (every frame the server drops from this
// client's queue leaves a gap). The server's own `dropped` events are kept separately in
// serverDropped as a cross-check; the two are not added.

import { decodeFrame } from './frame.js';

export const BACKOFF_INITIAL_MS = 250;
export const BACKOFF_MAX_MS = 5000;
const BACKOFF_JITTER = 0.2; // +-20 %, so many pages do not reconnect in lock-step

// Page URL -> stream URL on the same host ("?stream=ws://..." overrides, "?token=" is passed on).
export function streamUrlFromLocation(loc) {
  const params = new URLSearchParams(loc.search);
  if (params.get('stream')) return params.get('stream');
  const scheme = loc.protocol === 'https:' ? 'wss:' : 'ws:';
  const token = params.get('token');
  return `${scheme}//${loc.host}/v1/stream${token ? `?token=${encodeURIComponent(token)}` : ''}`;
}

export class StreamClient {
  // handlers: onFrame(frame), onMessage(json), onState(state). subscription: the protocol's
  // subscribe object without "type", or a function hello -> that object (to fit the limits).
  constructor(url, subscription, handlers) {
    this.url = url;
    this.subscription = subscription;
    this.handlers = handlers;
    this.state = 'offline'; // offline | connecting | live
    this.hello = null;
    this.subscribed = null;
    this.lastError = null;
    this.framesReceived = 0;
    this.badFrames = 0;
    this.gapDropped = 0;
    this.serverDropped = 0;
    this.connects = 0;
    this.reconnectAttempt = 0;
    this.nextRetryMs = 0;
    this.lastSeq = -1;
    this.ws = null;
    this.retryTimer = null;
    this.stopped = false;
  }

  start() {
    this.stopped = false;
    this.connect();
  }

  stop() {
    this.stopped = true;
    clearTimeout(this.retryTimer);
    if (this.ws) this.ws.close(1000, 'client stopped');
  }

  // Replaces the subscription; sent at once when connected, else on the next connect.
  setSubscription(subscription) {
    this.subscription = subscription;
    if (this.state === 'live') this.sendSubscribe();
  }

  send(message) {
    if (this.ws && this.ws.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify(message));
  }

  connect() {
    clearTimeout(this.retryTimer);
    this.setState('connecting');
    let ws;
    try {
      ws = new WebSocket(this.url);
    } catch (e) {
      this.lastError = String(e);
      this.scheduleReconnect();
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onmessage = (ev) => this.onMessage(ev.data);
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.lastError = `closed (${ev.code}${ev.reason ? `: ${ev.reason}` : ''})`;
      this.setState('offline');
      if (!this.stopped) this.scheduleReconnect();
    };
    // onerror is always followed by onclose, which does the work.
    ws.onerror = () => {};
  }

  scheduleReconnect() {
    const base = Math.min(BACKOFF_MAX_MS, BACKOFF_INITIAL_MS * 2 ** this.reconnectAttempt);
    const delay = base * (1 + BACKOFF_JITTER * (2 * Math.random() - 1));
    this.reconnectAttempt += 1;
    this.nextRetryMs = performance.now() + delay;
    this.retryTimer = setTimeout(() => this.connect(), delay);
  }

  sendSubscribe() {
    this.lastSeq = -1;
    const sub = typeof this.subscription === 'function' ? this.subscription(this.hello) : this.subscription;
    this.send({ type: 'subscribe', ...sub });
  }

  onMessage(data) {
    if (data instanceof ArrayBuffer) {
      this.onBinary(data);
      return;
    }
    let msg;
    try {
      msg = JSON.parse(data);
    } catch {
      return; // the server only sends JSON text; ignore anything else
    }
    if (msg.type === 'hello') {
      this.hello = msg;
      this.subscribed = null;
      this.lastError = null;
      this.connects += 1;
      this.reconnectAttempt = 0;
      this.setState('live');
      this.sendSubscribe();
    } else if (msg.type === 'subscribed') {
      this.subscribed = msg;
      this.lastSeq = -1;
    } else if (msg.type === 'event' && msg.event === 'dropped') {
      this.serverDropped = msg.total_dropped ?? this.serverDropped + (msg.dropped ?? 0);
    } else if (msg.type === 'error') {
      this.lastError = `${msg.code}${msg.field ? ` (${msg.field})` : ''}: ${msg.message}`;
    }
    this.handlers.onMessage?.(msg);
  }

  onBinary(buffer) {
    const r = decodeFrame(buffer);
    if (!r.ok) {
      this.badFrames += 1;
      this.lastError = `bad frame: ${r.error}`;
      return;
    }
    const f = r.frame;
    // seq counts per subscription group, and the first frame after a subscribe may have any
    // value; frames of the previous subscription still in flight must not look like a gap.
    if (this.matchesSubscription(f)) {
      if (this.lastSeq >= 0 && f.seq > this.lastSeq + 1) this.gapDropped += f.seq - this.lastSeq - 1;
      this.lastSeq = f.seq;
    }
    this.framesReceived += 1;
    this.handlers.onFrame?.(f);
  }

  // Whether a frame belongs to the subscription the server last confirmed (frames carry their
  // grid, height and rate; height and rate are float32 in the frame).
  matchesSubscription(f) {
    const sub = this.subscribed?.subscription;
    if (!sub) return false;
    const near = (a, b) => Math.abs(a - b) <= 1e-5 * Math.max(1, Math.abs(b));
    return f.nx === sub.grid.nx && f.ny === sub.grid.ny && near(f.rateHz, sub.rate_hz) &&
      (sub.height_m === undefined || near(f.heightM, sub.height_m));
  }

  setState(state) {
    if (this.state === state) return;
    this.state = state;
    this.handlers.onState?.(state);
  }
}
