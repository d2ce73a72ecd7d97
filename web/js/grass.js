// The grass field renderer: WebGL2, one instanced draw call for every blade. An instance is a
// tuft of blades (geometry.js): the per-vertex buffer holds the tuft template's blades, the
// per-instance attributes each tuft's position, yaw, size, shade and stiffness; the wind arrives
// as textures (see shaders.js). Nothing per blade is touched on the CPU after start-up: a new
// frame costs one nx*ny interleave and one texSubImage2D, whatever the blade count.

import { GRASS_VS, GRASS_FS, GROUND_VS, GROUND_FS } from './shaders.js';
import { BLADES_PER_TUFT, VERTS_PER_TUFT, TEMPLATE_FLOATS, TUFT_FLOATS, makeTuftTemplate,
  makeTufts, makeGroundMesh } from './geometry.js';

export const MIN_BLADES = 1000;
export const MAX_BLADES = 200000;
const MAX_TUFTS = MAX_BLADES / BLADES_PER_TUFT;
const SKY = [0.62, 0.76, 0.9];
const FOG_DENSITY = 0.025;

function compile(gl, type, source) {
  const s = gl.createShader(type);
  gl.shaderSource(s, source);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) {
    throw new Error(`shader: ${gl.getShaderInfoLog(s)}`);
  }
  return s;
}

function link(gl, vs, fs) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`link: ${gl.getProgramInfoLog(p)}`);
  const uniforms = {};
  const n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < n; i++) {
    const name = gl.getActiveUniform(p, i).name;
    uniforms[name] = gl.getUniformLocation(p, name);
  }
  return { program: p, uniforms };
}

export class GrassRenderer {
  // patchHalfM: the grass covers [-patchHalfM, patchHalfM]^2 around the world origin.
  constructor(gl, { patchHalfM = 5, seed = 20090706 } = {}) {
    this.gl = gl;
    this.patchHalfM = patchHalfM;
    this.bladeCount = 20000;
    this.grassHeightM = 0.5;
    this.windRefMs = 3.0;
    this.grid = null; // {nx, ny, dxM, dyM}
    this.windToWorldRad = 0;
    this.lastFrameMs = -Infinity;
    this.frameIntervalMs = 1000 / 30;
    this.hasWind = false;

    this.grass = link(gl, GRASS_VS, GRASS_FS);
    this.ground = link(gl, GROUND_VS, GROUND_FS);
    this.makeGeometry();
    this.textures = [gl.createTexture(), gl.createTexture()];
    this.cur = 0; // index of the latest frame's texture
    this.staging = null;
    this.setGrid(1, 1, 1, 1);
  }

  makeGeometry() {
    const gl = this.gl;
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);

    const vbo = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
    gl.bufferData(gl.ARRAY_BUFFER, makeTuftTemplate(7), gl.STATIC_DRAW);
    const vstride = TEMPLATE_FLOATS * 4;
    for (const [loc, size, offset] of [[0, 2, 0], [1, 4, 8], [2, 4, 24]]) {
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, size, gl.FLOAT, false, vstride, offset);
    }

    const inst = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, inst);
    gl.bufferData(gl.ARRAY_BUFFER, makeTufts(MAX_TUFTS, this.patchHalfM, 20090706), gl.STATIC_DRAW);
    const istride = TUFT_FLOATS * 4;
    for (const [loc, offset] of [[3, 0], [4, 16]]) {
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, 4, gl.FLOAT, false, istride, offset);
      gl.vertexAttribDivisor(loc, 1);
    }
    gl.bindVertexArray(null);

    this.groundVao = gl.createVertexArray();
    gl.bindVertexArray(this.groundVao);
    const ground = makeGroundMesh(this.patchHalfM);
    const gbo = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, gbo);
    gl.bufferData(gl.ARRAY_BUFFER, ground.vertices, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 20, 0);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 20, 8);
    const ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, ground.indices, gl.STATIC_DRAW);
    this.groundIndexCount = ground.indices.length;
    gl.bindVertexArray(null);
  }

  // Rounded to whole tufts (BLADES_PER_TUFT blades each).
  setBladeCount(n) {
    const clamped = Math.min(MAX_BLADES, Math.max(MIN_BLADES, n));
    this.bladeCount = Math.round(clamped / BLADES_PER_TUFT) * BLADES_PER_TUFT;
  }

  // The grid the subscription asked for; textures are reallocated only when its size or the
  // frames' encoding changes. f16 frames go to RG16F textures as HALF_FLOAT, their bits as
  // received (half the bytes of RG32F to upload); f32 frames to RG32F.
  setGrid(nx, ny, dxM, dyM, encoding = 'f32') {
    const gl = this.gl;
    const same = this.grid && this.grid.nx === nx && this.grid.ny === ny &&
      this.grid.encoding === encoding;
    this.grid = { nx, ny, dxM, dyM, encoding };
    if (same) return;
    const half = encoding === 'f16';
    this.staging = half ? new Uint16Array(nx * ny * 2) : new Float32Array(nx * ny * 2);
    this.texFormat = half ? [gl.RG16F, gl.HALF_FLOAT] : [gl.RG32F, gl.FLOAT];
    for (const tex of this.textures) {
      gl.bindTexture(gl.TEXTURE_2D, tex);
      gl.texImage2D(gl.TEXTURE_2D, 0, this.texFormat[0], nx, ny, 0, gl.RG, this.texFormat[1],
        this.staging);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    }
    this.hasWind = false;
  }

  // Uploads a decoded frame (frame.js) into the older texture, which becomes the latest.
  pushFrame(frame, nowMs) {
    const { nx, ny } = frame;
    const encoding = frame.encoding ?? 'f32';
    if (!this.grid || this.grid.nx !== nx || this.grid.ny !== ny || this.grid.dxM !== frame.dxM ||
      this.grid.encoding !== encoding) {
      this.setGrid(nx, ny, frame.dxM, frame.dyM, encoding);
    }
    const cells = nx * ny;
    const st = this.staging;
    const d = frame.data;
    const uOff = frame.hasU ? 0 : -1;
    const vOff = frame.hasV ? (frame.hasU ? cells : 0) : -1;
    for (let k = 0; k < cells; k++) {
      st[2 * k] = uOff >= 0 ? d[uOff + k] : 0;
      st[2 * k + 1] = vOff >= 0 ? d[vOff + k] : 0;
    }
    const gl = this.gl;
    const next = 1 - this.cur;
    gl.bindTexture(gl.TEXTURE_2D, this.textures[next]);
    const type = this.texFormat[1];
    gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, nx, ny, gl.RG, type, st);
    if (!this.hasWind) {
      // First frame: both textures hold it, so there is nothing to interpolate from yet.
      gl.bindTexture(gl.TEXTURE_2D, this.textures[this.cur]);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, nx, ny, gl.RG, type, st);
      this.hasWind = true;
    }
    this.cur = next;
    this.lastFrameMs = nowMs;
    if (frame.rateHz > 0) this.frameIntervalMs = 1000 / frame.rateHz;
    // The grid's x axis points downwind. direction_deg is read as where the wind comes FROM,
    // clockwise from north (meteorological); world north is -z, east +x.
    this.windToWorldRad = ((frame.directionDeg + 180) * Math.PI) / 180;
  }

  // 0..1: how far the display is from the previous towards the latest frame. The display runs
  // one frame interval behind the stream, which is what makes the motion continuous.
  mixFactor(nowMs) {
    return Math.min(1, Math.max(0, (nowMs - this.lastFrameMs) / this.frameIntervalMs));
  }

  render(viewProj, nowMs, widthPx, heightPx) {
    const gl = this.gl;
    gl.viewport(0, 0, widthPx, heightPx);
    gl.clearColor(SKY[0], SKY[1], SKY[2], 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);

    const gu = this.ground.uniforms;
    gl.useProgram(this.ground.program);
    gl.uniformMatrix4fv(gu.u_viewProj, false, viewProj);
    gl.uniform3fv(gu.u_skyColor, SKY);
    gl.uniform1f(gu.u_fogDensity, FOG_DENSITY);
    gl.bindVertexArray(this.groundVao);
    gl.drawElements(gl.TRIANGLES, this.groundIndexCount, gl.UNSIGNED_SHORT, 0);

    const u = this.grass.uniforms;
    const { nx, ny, dxM, dyM } = this.grid;
    gl.useProgram(this.grass.program);
    gl.uniformMatrix4fv(u.u_viewProj, false, viewProj);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, this.textures[1 - this.cur]);
    gl.uniform1i(u.u_windPrev, 0);
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_2D, this.textures[this.cur]);
    gl.uniform1i(u.u_windCur, 1);
    gl.uniform1f(u.u_mix, this.mixFactor(nowMs));
    gl.uniform2i(u.u_gridSize, nx, ny);
    gl.uniform2f(u.u_cellM, dxM, dyM);
    gl.uniform2f(u.u_gridHalfM, ((nx - 1) * dxM) / 2, ((ny - 1) * dyM) / 2);
    // Grid x (downwind) points at bearing b: world (sin b, -cos b). (x, y, up) is right-handed,
    // so grid y is 90 deg anticlockwise of x seen from above: world (-cos b, -sin b). The matrix
    // has those two as rows (column-major array); it is orthogonal, so its inverse is its
    // transpose.
    const b = this.windToWorldRad;
    const sb = Math.sin(b), cb = Math.cos(b);
    gl.uniformMatrix2fv(u.u_worldToWind, false, new Float32Array([sb, -cb, -cb, -sb]));
    gl.uniform1f(u.u_lengthM, this.grassHeightM);
    gl.uniform1f(u.u_widthM, this.bladeWidthM());
    gl.uniform1f(u.u_tuftRadiusM, this.tuftRadiusM());
    gl.uniform1f(u.u_windRefMs, this.windRefMs);
    gl.uniform1f(u.u_windGain, this.hasWind ? 1 : 0);
    gl.uniform3fv(u.u_sunDir, [0.42, 0.8, 0.43]);
    gl.uniform3fv(u.u_skyColor, SKY);
    gl.uniform1f(u.u_fogDensity, FOG_DENSITY);
    gl.bindVertexArray(this.vao);
    gl.drawArraysInstanced(gl.TRIANGLE_STRIP, 0, VERTS_PER_TUFT, this.bladeCount / BLADES_PER_TUFT);
    gl.bindVertexArray(null);
  }

  // A tuft spreads over more than its share of the patch, so tufts overlap and the field does
  // not look clumped.
  tuftRadiusM() {
    const area = (2 * this.patchHalfM) ** 2;
    return 1.1 * Math.sqrt((area * BLADES_PER_TUFT) / this.bladeCount);
  }

  // Wider blades when there are fewer, so the field reads as grass at every count.
  bladeWidthM() {
    const area = (2 * this.patchHalfM) ** 2;
    return Math.min(0.06, Math.max(0.008, 0.6 * Math.sqrt(area / this.bladeCount)));
  }
}
