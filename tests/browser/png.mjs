// Minimal PNG decoder for the screenshots Chromium writes (8-bit RGB or RGBA, not interlaced),
// with node's zlib only, so the test needs no image library. Returns {width, height, rgba}.

import { inflateSync } from 'node:zlib';

const SIGNATURE = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);

export function decodePng(buf) {
  if (!buf.subarray(0, 8).equals(SIGNATURE)) throw new Error('not a PNG');
  let off = 8, width = 0, height = 0, colorType = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('latin1', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      const depth = data[8];
      colorType = data[9];
      if (depth !== 8 || (colorType !== 2 && colorType !== 6) || data[12] !== 0) {
        throw new Error(`unsupported PNG (depth ${depth}, colour type ${colorType}, interlace ${data[12]})`);
      }
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      break;
    }
    off += 12 + len;
  }
  const bpp = colorType === 6 ? 4 : 3;
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const px = Buffer.alloc(stride * height);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const out = px.subarray(y * stride, (y + 1) * stride);
    const prev = y ? px.subarray((y - 1) * stride, y * stride) : Buffer.alloc(stride);
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? out[i - bpp] : 0;
      const b = prev[i];
      const c = i >= bpp ? prev[i - bpp] : 0;
      let v = line[i];
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c;
        const pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      } else if (filter !== 0) throw new Error(`bad PNG filter ${filter}`);
      out[i] = v & 0xff;
    }
  }
  const rgba = Buffer.alloc(width * height * 4);
  for (let k = 0; k < width * height; k++) {
    rgba[4 * k] = px[bpp * k];
    rgba[4 * k + 1] = px[bpp * k + 1];
    rgba[4 * k + 2] = px[bpp * k + 2];
    rgba[4 * k + 3] = bpp === 4 ? px[bpp * k + 3] : 255;
  }
  return { width, height, rgba };
}

// Statistics over a rectangle {x, y, w, h} of a decoded image.
export function regionStats(img, r) {
  let green = 0, n = 0, sum = 0, sumSq = 0;
  for (let y = r.y; y < r.y + r.h; y++) {
    for (let x = r.x; x < r.x + r.w; x++) {
      const o = 4 * (y * img.width + x);
      const R = img.rgba[o], G = img.rgba[o + 1], B = img.rgba[o + 2];
      if (G > R && G > B) green += 1;
      const l = 0.299 * R + 0.587 * G + 0.114 * B;
      sum += l;
      sumSq += l * l;
      n += 1;
    }
  }
  const mean = sum / n;
  return { greenFraction: green / n, lumaStdDev: Math.sqrt(Math.max(0, sumSq / n - mean * mean)) };
}

// Fraction of pixels in r whose largest channel difference exceeds threshold.
export function changedFraction(a, b, r, threshold) {
  let changed = 0, n = 0;
  for (let y = r.y; y < r.y + r.h; y++) {
    for (let x = r.x; x < r.x + r.w; x++) {
      const o = 4 * (y * a.width + x);
      const d = Math.max(Math.abs(a.rgba[o] - b.rgba[o]), Math.abs(a.rgba[o + 1] - b.rgba[o + 1]),
        Math.abs(a.rgba[o + 2] - b.rgba[o + 2]));
      if (d > threshold) changed += 1;
      n += 1;
    }
  }
  return changed / n;
}
