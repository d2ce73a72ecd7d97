// GLSL ES 3.00 sources for the grass field (paper Section 4, on the GPU).
//
// Wind: each frame is an RG16F texture (RG32F for f32 frames) of nx x ny texels (R = u along the downwind grid x axis,
// G = v crosswind). The vertex shader bilinearly interpolates it by hand with texelFetch (float
// textures need OES_texture_float_linear for hardware filtering; texelFetch works everywhere and
// clamps exactly at the grid edge), at the blade's base, in both the previous and the latest
// frame, and mixes the two by u_mix (time interpolation).
//
// Blade: base fixed; the tip is tilted by an angle that grows with the local speed and points
// along the local wind; the mid point is a quadratic Bezier control point straight above the
// base, so the blade leaves the ground upright and bends smoothly. The control points are
// rescaled so the curve keeps the blade's length (the estimate of Jahrmann and Wimmer, 2017).

export const GRASS_VS = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;

// Per vertex (the tuft template, geometry.js):
layout(location = 0) in vec2 a_vert;   // t along the blade (0 base .. 1 tip), side (-1 / +1)
layout(location = 1) in vec4 a_blade0; // offset in the tuft (unit disk), relative length, width
layout(location = 2) in vec4 a_blade1; // yaw (rad), green shade, yellowness, stiffness
// Per instance (one tuft):
layout(location = 3) in vec4 a_tuft0;  // centre x, z (m), yaw (rad), size
layout(location = 4) in vec4 a_tuft1;  // green shift, yellow shift, stiffness scale, unused

uniform mat4 u_viewProj;
uniform sampler2D u_windPrev;
uniform sampler2D u_windCur;
uniform float u_mix;           // 0: previous frame .. 1: latest frame
uniform ivec2 u_gridSize;      // nx, ny
uniform vec2 u_cellM;          // dx_m, dy_m
uniform vec2 u_gridHalfM;      // half the grid extent: world origin sits at the grid centre
uniform mat2 u_worldToWind;    // world (x, z) -> grid (x downwind, y crosswind)
uniform float u_lengthM;       // grass height: a blade is u_lengthM * relative length
uniform float u_widthM;        // blade width at the base for relative width 1
uniform float u_tuftRadiusM;   // a tuft's blades stand within this distance of its centre
uniform float u_windRefMs;     // speed that bends an average blade by ~0.76 of the maximum
uniform float u_windGain;      // 0 freezes the field (no stream), 1 live

out vec3 v_color;
out vec3 v_normal;
out float v_t;
out float v_fogDepth;

const float MAX_BEND_RAD = 1.35; // about 77 degrees: a gale lays blades over, never through

vec2 windAt(sampler2D tex, vec2 cell) {
  vec2 c = clamp(cell, vec2(0.0), vec2(u_gridSize - 1));
  ivec2 i0 = ivec2(floor(c));
  ivec2 i1 = min(i0 + 1, u_gridSize - 1);
  vec2 f = c - vec2(i0);
  vec2 w00 = texelFetch(tex, i0, 0).rg;
  vec2 w10 = texelFetch(tex, ivec2(i1.x, i0.y), 0).rg;
  vec2 w01 = texelFetch(tex, ivec2(i0.x, i1.y), 0).rg;
  vec2 w11 = texelFetch(tex, i1, 0).rg;
  return mix(mix(w00, w10, f.x), mix(w01, w11, f.x), f.y);
}

void main() {
  float t = a_vert.x;
  float ct = cos(a_tuft0.z), st = sin(a_tuft0.z);
  vec2 base = a_tuft0.xy + mat2(ct, st, -st, ct) * a_blade0.xy * u_tuftRadiusM;
  float len = u_lengthM * a_blade0.z * a_tuft0.w;
  float yaw = a_blade1.x + a_tuft0.z;
  float green = fract(a_blade1.y + a_tuft1.x);
  float yellow = clamp(a_blade1.z + a_tuft1.y, 0.0, 1.0);
  float stiffness = a_blade1.w * a_tuft1.z;

  vec2 cell = (u_worldToWind * base + u_gridHalfM) / u_cellM;
  vec2 wGrid = mix(windAt(u_windPrev, cell), windAt(u_windCur, cell), u_mix) * u_windGain;
  vec2 wWorld = transpose(u_worldToWind) * wGrid; // rotation: the inverse is the transpose
  float speed = length(wWorld);
  vec2 windDir = speed > 1e-4 ? wWorld / speed : vec2(0.0);

  // Drag grows with speed squared; tanh saturates it below MAX_BEND_RAD.
  float q = speed / (u_windRefMs * stiffness);
  float bend = MAX_BEND_RAD * tanh(q * q);
  // A small rest lean across the ribbon (its weak axis), so calm grass is not a bed of nails.
  vec2 leanDir = vec2(-sin(yaw), cos(yaw));
  float lean = 0.08 + 0.22 * fract(yaw * 43.758);
  vec2 b = windDir * bend + leanDir * lean;
  float angle = min(length(b), MAX_BEND_RAD);
  vec2 dir = angle > 1e-5 ? normalize(b) : vec2(1.0, 0.0);

  vec3 p0 = vec3(base.x, 0.0, base.y);
  vec3 p2 = p0 + len * vec3(dir.x * sin(angle), cos(angle), dir.y * sin(angle));
  vec3 p1 = p0 + vec3(0.0, p2.y - p0.y, 0.0);
  // Keep the arc length near len (curve length estimate for a degree-2 Bezier).
  float l0 = distance(p0, p2);
  float l1 = distance(p0, p1) + distance(p1, p2);
  float r = len / max((2.0 * l0 + l1) / 3.0, 1e-5);
  p1 = p0 + r * (p1 - p0);
  p2 = p1 + r * (p2 - p1);

  float s = 1.0 - t;
  vec3 pos = s * s * p0 + 2.0 * s * t * p1 + t * t * p2;
  vec3 tangent = normalize(2.0 * s * (p1 - p0) + 2.0 * t * (p2 - p1) + vec3(0.0, 1e-5, 0.0));
  vec3 sideDir = vec3(cos(yaw), 0.0, sin(yaw));
  float width = u_widthM * a_blade0.w * (1.0 - 0.9 * t);
  pos += sideDir * (a_vert.y * 0.5 * width);

  v_normal = normalize(cross(sideDir, tangent));
  v_t = t;

  vec3 greenColor = mix(vec3(0.13, 0.36, 0.07), vec3(0.30, 0.52, 0.11), green);
  vec3 yellowColor = mix(vec3(0.58, 0.56, 0.20), vec3(0.76, 0.67, 0.31), green);
  v_color = mix(greenColor, yellowColor, yellow);

  vec4 clip = u_viewProj * vec4(pos, 1.0);
  v_fogDepth = clip.w;
  gl_Position = clip;
}
`;

export const GRASS_FS = `#version 300 es
precision highp float;

in vec3 v_color;
in vec3 v_normal;
in float v_t;
in float v_fogDepth;

uniform vec3 u_sunDir;
uniform vec3 u_skyColor;
uniform float u_fogDensity;

out vec4 outColor;

void main() {
  // Thin blades: light both faces, and let some light through (translucency).
  float diffuse = abs(dot(normalize(v_normal), u_sunDir));
  float occlusion = mix(0.35, 1.0, v_t); // the base sits in its neighbours' shade
  vec3 color = v_color * (0.42 + 0.7 * diffuse) * occlusion;
  float fog = 1.0 - exp(-u_fogDensity * v_fogDepth);
  outColor = vec4(mix(color, u_skyColor, clamp(fog, 0.0, 1.0)), 1.0);
}
`;

// The ground is a vertex-coloured mesh (see grass.js): per-fragment noise would cost more than
// all the grass on a software renderer.
export const GROUND_VS = `#version 300 es
precision highp float;
layout(location = 0) in vec2 a_pos;   // x, z in m
layout(location = 1) in vec3 a_color;
uniform mat4 u_viewProj;
uniform vec3 u_skyColor;
uniform float u_fogDensity;
out vec3 v_color;
void main() {
  vec4 clip = u_viewProj * vec4(a_pos.x, 0.0, a_pos.y, 1.0);
  float fog = clamp(1.0 - exp(-u_fogDensity * clip.w), 0.0, 1.0);
  v_color = mix(a_color, u_skyColor, fog);
  gl_Position = clip;
}
`;

export const GROUND_FS = `#version 300 es
precision mediump float;
in vec3 v_color;
out vec4 outColor;
void main() { outColor = vec4(v_color, 1.0); }
`;
