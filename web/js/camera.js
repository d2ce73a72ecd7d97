// Orbit camera around a target on the ground, and the little 4x4 matrix algebra it needs
// (column-major Float32Array, as WebGL expects). World: x east, y up, z south (right-handed).

export function perspective(fovyRad, aspect, near, far) {
  const f = 1 / Math.tan(fovyRad / 2);
  const nf = 1 / (near - far);
  return new Float32Array([
    f / aspect, 0, 0, 0,
    0, f, 0, 0,
    0, 0, (far + near) * nf, -1,
    0, 0, 2 * far * near * nf, 0,
  ]);
}

export function lookAt(eye, target, up) {
  const zx = eye[0] - target[0], zy = eye[1] - target[1], zz = eye[2] - target[2];
  let l = Math.hypot(zx, zy, zz) || 1;
  const z = [zx / l, zy / l, zz / l];
  let x = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]];
  l = Math.hypot(x[0], x[1], x[2]) || 1;
  x = [x[0] / l, x[1] / l, x[2] / l];
  const y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return new Float32Array([
    x[0], y[0], z[0], 0,
    x[1], y[1], z[1], 0,
    x[2], y[2], z[2], 0,
    -dot(x, eye), -dot(y, eye), -dot(z, eye), 1,
  ]);
}

export function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  }
  return out;
}

const MIN_ELEVATION_RAD = 0.03; // stay just above the ground
const MAX_ELEVATION_RAD = 1.5;
const KEY_ROTATE_RAD = 0.05;
const KEY_ZOOM = 1.08;

export class OrbitCamera {
  constructor({ distanceM = 9, azimuthRad = 0.6, elevationRad = 0.32, minDistanceM = 0.5,
    maxDistanceM = 60 } = {}) {
    this.distanceM = distanceM;
    this.azimuthRad = azimuthRad;
    this.elevationRad = elevationRad;
    this.minDistanceM = minDistanceM;
    this.maxDistanceM = maxDistanceM;
    this.target = [0, 0.2, 0];
  }

  eye() {
    const ce = Math.cos(this.elevationRad);
    return [
      this.target[0] + this.distanceM * ce * Math.sin(this.azimuthRad),
      this.target[1] + this.distanceM * Math.sin(this.elevationRad),
      this.target[2] + this.distanceM * ce * Math.cos(this.azimuthRad),
    ];
  }

  viewProjection(aspect) {
    const proj = perspective((50 * Math.PI) / 180, aspect, 0.05, 200);
    return multiply(proj, lookAt(this.eye(), this.target, [0, 1, 0]));
  }

  rotate(dAzimuthRad, dElevationRad) {
    this.azimuthRad += dAzimuthRad;
    this.elevationRad = Math.min(MAX_ELEVATION_RAD,
      Math.max(MIN_ELEVATION_RAD, this.elevationRad + dElevationRad));
  }

  zoom(factor) {
    this.distanceM = Math.min(this.maxDistanceM, Math.max(this.minDistanceM, this.distanceM * factor));
  }

  // Pan in the ground plane, in screen-aligned directions scaled by the distance.
  pan(dRight, dForward) {
    const s = this.distanceM;
    const ca = Math.cos(this.azimuthRad), sa = Math.sin(this.azimuthRad);
    this.target[0] += s * (dRight * ca - dForward * sa);
    this.target[2] += s * (-dRight * sa - dForward * ca);
  }

  // Mouse: drag rotates, shift-drag or right-drag pans, wheel zooms. Keyboard (on the canvas
  // or page): arrows rotate, +/- (or PageUp/PageDown) zoom, W/A/S/D pan.
  attach(element, keyTarget) {
    let drag = null;
    element.addEventListener('contextmenu', (e) => e.preventDefault());
    element.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
      element.setPointerCapture(e.pointerId);
    });
    element.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      const h = element.clientHeight || 1;
      if (drag.pan) this.pan(-dx / h, dy / h);
      else this.rotate(-dx * 0.008, dy * 0.008);
    });
    const end = () => { drag = null; };
    element.addEventListener('pointerup', end);
    element.addEventListener('pointercancel', end);
    element.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.zoom(Math.exp(e.deltaY * 0.001));
    }, { passive: false });
    keyTarget.addEventListener('keydown', (e) => {
      if (e.target && ['INPUT', 'SELECT', 'TEXTAREA'].includes(e.target.tagName)) return;
      const k = e.key;
      if (k === 'ArrowLeft') this.rotate(KEY_ROTATE_RAD, 0);
      else if (k === 'ArrowRight') this.rotate(-KEY_ROTATE_RAD, 0);
      else if (k === 'ArrowUp') this.rotate(0, KEY_ROTATE_RAD);
      else if (k === 'ArrowDown') this.rotate(0, -KEY_ROTATE_RAD);
      else if (k === '+' || k === '=' || k === 'PageUp') this.zoom(1 / KEY_ZOOM);
      else if (k === '-' || k === '_' || k === 'PageDown') this.zoom(KEY_ZOOM);
      else if (k === 'w' || k === 'W') this.pan(0, 0.03);
      else if (k === 's' || k === 'S') this.pan(0, -0.03);
      else if (k === 'a' || k === 'A') this.pan(-0.03, 0);
      else if (k === 'd' || k === 'D') this.pan(0.03, 0);
      else return;
      e.preventDefault();
    });
  }
}
