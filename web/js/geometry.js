// Geometry of the field, made once on the CPU: the blade tuft template, the tuft instances and
// the ground mesh. Seeded, so every page shows the same field.
//
// Why tufts: an instance is a tuft of BLADES_PER_TUFT blades rather than one blade. Software
// rasterisers (SwiftShader, llvmpipe) pay a fixed cost per instance, so this makes them several
// times faster, and it costs a GPU nothing. Every blade still has its own random position,
// length, width, yaw, shade and stiffness, and samples the wind at its own position.

export const BLADE_SEGMENTS = 5; // 6 nodes per blade, like the paper's grass blades (Table 4)
export const BLADES_PER_TUFT = 8;
export const VERTS_PER_BLADE = 2 * BLADE_SEGMENTS + 1; // pairs up the blade, one tip vertex
// One triangle strip for the whole tuft: blades joined by two repeated (degenerate) vertices.
export const VERTS_PER_TUFT = BLADES_PER_TUFT * VERTS_PER_BLADE + 2 * (BLADES_PER_TUFT - 1);
export const TEMPLATE_FLOATS = 10; // t, side, offset x, offset z, length, width, yaw, green, yellow, stiffness
export const TUFT_FLOATS = 8; // x, z, yaw, size, green shift, yellow shift, stiffness scale, 0

// mulberry32: small, fast, seedable PRNG returning [0, 1).
export function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

// The per-vertex buffer: BLADES_PER_TUFT blades with random traits, offsets in the unit disk
// (scaled by the tuft radius in the shader).
export function makeTuftTemplate(seed) {
  const rnd = mulberry32(seed);
  const out = new Float32Array(VERTS_PER_TUFT * TEMPLATE_FLOATS);
  let v = 0;
  const put = (t, side, traits) => {
    out.set([t, side, ...traits], v * TEMPLATE_FLOATS);
    v += 1;
  };
  let lastTraits = null;
  for (let b = 0; b < BLADES_PER_TUFT; b++) {
    const r = Math.sqrt(rnd()), phi = 2 * Math.PI * rnd(); // uniform in the disk
    const traits = [r * Math.cos(phi), r * Math.sin(phi),
      0.55 + 0.6 * rnd(), // relative length
      0.7 + 0.6 * rnd(), // relative width
      2 * Math.PI * rnd(), // yaw
      rnd(), // green shade
      rnd() ** 4, // yellowness: most blades green, a few dry and yellow
      0.75 + 0.5 * rnd()]; // stiffness
    if (lastTraits) {
      put(1, 0, lastTraits); // repeat the previous tip ...
      put(0, -1, traits); // ... and this base: two degenerate triangles between blades
    }
    for (let i = 0; i < BLADE_SEGMENTS; i++) {
      put(i / BLADE_SEGMENTS, -1, traits);
      put(i / BLADE_SEGMENTS, 1, traits);
    }
    put(1, 0, traits);
    lastTraits = traits;
  }
  return out;
}

// The per-instance buffer: tufts i.i.d. uniform over [-patchHalfM, patchHalfM]^2. Any prefix is
// itself a uniform field, so the blade count is just the instance count of the draw call.
export function makeTufts(count, patchHalfM, seed) {
  const rnd = mulberry32(seed);
  const out = new Float32Array(count * TUFT_FLOATS);
  for (let i = 0; i < count; i++) {
    out.set([(2 * rnd() - 1) * patchHalfM, (2 * rnd() - 1) * patchHalfM,
      2 * Math.PI * rnd(), // yaw of the whole tuft, so the template is never seen twice alike
      0.85 + 0.3 * rnd(), // size
      rnd(), // green shift
      0.6 * rnd() ** 6, // yellow shift: a few dry tufts
      0.9 + 0.2 * rnd(), // stiffness scale
      0], i * TUFT_FLOATS);
  }
  return out;
}

export const GROUND_HALF_M = 120;

// Ground: a grid whose cells grow geometrically away from the origin (fine under the grass,
// coarse at the horizon), coloured per vertex: soil under the patch, short meadow beyond.
export function makeGroundMesh(patchHalfM) {
  const coords = [0];
  for (let x = 0.25; x < GROUND_HALF_M; x *= 1.12) coords.push(x);
  coords.push(GROUND_HALF_M);
  const axis = [...coords.slice(1).reverse().map((v) => -v), ...coords];
  const n = axis.length;
  const vertices = new Float32Array(n * n * 5);
  // Smooth low-frequency tints: per-vertex random colours would streak along the long cells.
  const tint = (x, z) => 0.5 + 0.25 * Math.sin(0.37 * x + 1.3) * Math.sin(0.29 * z + 0.4) +
    0.25 * Math.sin(0.11 * x - 0.07 * z);
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      const x = axis[i], z = axis[j];
      const inside = Math.max(Math.abs(x), Math.abs(z)) <= patchHalfM;
      const k = tint(x, z);
      const c = inside ? [0.16 + 0.08 * k, 0.13 + 0.07 * k, 0.07 + 0.04 * k]
        : [0.2 + 0.1 * k, 0.3 + 0.08 * k, 0.1 + 0.05 * k];
      vertices.set([x, z, ...c], (j * n + i) * 5);
    }
  }
  const indices = new Uint16Array((n - 1) * (n - 1) * 6);
  let o = 0;
  for (let j = 0; j < n - 1; j++) {
    for (let i = 0; i < n - 1; i++) {
      const a = j * n + i;
      indices.set([a, a + 1, a + n, a + 1, a + n + 1, a + n], o);
      o += 6;
    }
  }
  return { vertices, indices };
}
