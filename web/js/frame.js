// Binary frame decoding for stream protocol v1 (docs/protocol.md, section 4).
// decodeFrame never copies the wind arrays: `data` is a view into the message buffer (u plane
// first, then v), ready for a zero-copy texture upload: a Float32Array for `encoding` 'f32', a
// Uint16Array of IEEE binary16 bit patterns for 'f16' (what WebGL2 takes as HALF_FLOAT).
// halfToFloat widens one of those values for code that needs the number.

export const FRAME_MAGIC = 0x31464c57; // "WLF1" read as a little-endian u32
export const FRAME_VERSION = 1;
export const MIN_HEADER_BYTES = 64;

export const FLAG_DEFAULT_MODEL = 1; // bit 0: model is the configured default (no fit yet)
export const FLAG_DEVICE_OFFLINE = 2; // bit 1: device offline, low band frozen

export const ENCODING_OFFSET = 38; // header byte: 0 = float32 values, 1 = binary16
const ENCODINGS = [{ name: 'f32', bytes: 4 }, { name: 'f16', bytes: 2 }];

// IEEE binary16 bit pattern -> number (exact).
export function halfToFloat(h) {
  const sign = h & 0x8000 ? -1 : 1;
  const e = (h >> 10) & 0x1f;
  const m = h & 0x3ff;
  if (e === 0x1f) return m ? NaN : sign * Infinity;
  return e === 0 ? sign * m * 2 ** -24 : sign * (1024 + m) * 2 ** (e - 25);
}

// Returns {ok: true, frame} or {ok: false, error} (never throws on malformed input).
export function decodeFrame(buffer) {
  if (!(buffer instanceof ArrayBuffer) || buffer.byteLength < MIN_HEADER_BYTES) {
    return { ok: false, error: 'frame shorter than the 64-byte header' };
  }
  const dv = new DataView(buffer);
  if (dv.getUint32(0, true) !== FRAME_MAGIC) return { ok: false, error: 'bad magic' };
  const version = dv.getUint16(4, true);
  if (version !== FRAME_VERSION) return { ok: false, error: `unsupported version ${version}` };
  const headerBytes = dv.getUint16(6, true);
  if (headerBytes < MIN_HEADER_BYTES || headerBytes % 4 !== 0) {
    return { ok: false, error: `bad header_bytes ${headerBytes}` };
  }
  const nx = dv.getUint16(32, true);
  const ny = dv.getUint16(34, true);
  const components = dv.getUint8(36);
  const planes = (components & 1) + ((components >> 1) & 1);
  const cells = nx * ny;
  const encoding = ENCODINGS[dv.getUint8(ENCODING_OFFSET)];
  if (!encoding) return { ok: false, error: `unknown encoding ${dv.getUint8(ENCODING_OFFSET)}` };
  if (buffer.byteLength !== headerBytes + encoding.bytes * cells * planes) {
    return { ok: false, error: `size ${buffer.byteLength} does not match ${nx}x${ny}x${planes}` };
  }
  const flags = dv.getUint8(37);
  return {
    ok: true,
    frame: {
      // Number, not BigInt: exact below 2^53 frames (4.7 million years at 60 Hz).
      seq: Number(dv.getBigUint64(8, true)),
      serverTimeUs: Number(dv.getBigInt64(16, true)),
      fieldTimeS: dv.getFloat64(24, true),
      nx,
      ny,
      hasU: (components & 1) !== 0,
      hasV: (components & 2) !== 0,
      defaultModel: (flags & FLAG_DEFAULT_MODEL) !== 0,
      deviceOffline: (flags & FLAG_DEVICE_OFFLINE) !== 0,
      dxM: dv.getFloat32(40, true),
      dyM: dv.getFloat32(44, true),
      heightM: dv.getFloat32(48, true),
      meanSpeedMs: dv.getFloat32(52, true),
      directionDeg: dv.getFloat32(56, true),
      rateHz: dv.getFloat32(60, true),
      planes,
      encoding: encoding.name,
      data: encoding.bytes === 2
        ? new Uint16Array(buffer, headerBytes, cells * planes)
        : new Float32Array(buffer, headerBytes, cells * planes),
    },
  };
}
