// Binary frame decoding for stream protocol v1 (docs/protocol.md, section 4).
// decodeFrame never copies the wind arrays: `data` is a Float32Array view into the message
// buffer (u plane first, then v), ready for a zero-copy texture upload.

export const FRAME_MAGIC = 0x31464c57; // "WLF1" read as a little-endian u32
export const FRAME_VERSION = 1;
export const MIN_HEADER_BYTES = 64;

export const FLAG_DEFAULT_MODEL = 1; // bit 0: model is the configured default (no fit yet)
export const FLAG_DEVICE_OFFLINE = 2; // bit 1: device offline, low band frozen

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
  if (buffer.byteLength !== headerBytes + 4 * cells * planes) {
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
      data: new Float32Array(buffer, headerBytes, cells * planes),
    },
  };
}
