import type { VRMJointSettings } from './schema.js';

/** Options of {@link vrmToPendula}. */
export interface MappingOptions {
  /**
   * The frame rate at which Pendula reproduces VRM's motion, Hz. VRM's update rule depends on the
   * frame rate (its drag is per frame); Pendula's does not, so it matches three-vrm at this rate
   * and keeps that motion at every other. @default 60
   */
  referenceRate?: number;
  /** The world's `settling` mode (`world.options.settling`). @default 'exact' */
  settling?: 'exact' | 'paper';
  /** The world's `tolerance` (`world.options.tolerance`). @default 0.05 */
  tolerance?: number;
}

/** The Pendula parameters of one VRM joint. */
export interface MappedJoint {
  /** s, in [1e-3, 1e3]. */
  settlingTime: number;
  /** In [1e-3, 1e3]. */
  dampingRatio: number;
  /** m/s², world space. */
  gravity: [number, number, number];
  /** Natural frequency, rad/s (what the world will derive from the two above). */
  w0: number;
}

/**
 * T1(ζ): the settling time of the unit-frequency step response (x(0) = 1, x'(0) = 0, band ±tol),
 * as `pendula.gains(1, ζ).unitSettlingTime` computes it; paper mode: −ln(tol)/ζ.
 */
export function unitSettlingTime(zeta: number, settling: 'exact' | 'paper' = 'exact', tolerance = 0.05): number {
  if (settling === 'paper') return -Math.log(tolerance) / zeta;
  const x = response(zeta);
  // An upper bound: the envelope of |x| is below tol after tEnd.
  let tEnd: number;
  if (zeta < 1) tEnd = Math.log(1 / (tolerance * Math.sqrt(1 - zeta * zeta))) / zeta + 1;
  else {
    const slow = zeta - Math.sqrt(Math.max(0, zeta * zeta - 1));  // the slow pole
    tEnd = Math.log(2 * (1 + zeta) / tolerance) / Math.max(slow, 1e-12) + 1;
  }
  // Scan back from tEnd for the last time |x| leaves the band, then bisect the crossing.
  const step = zeta < 1 ? Math.min(0.01, Math.PI / Math.sqrt(1 - zeta * zeta) / 64) : tEnd / 4096;
  let hi = tEnd;
  let lo = hi - step;
  while (lo > 0 && Math.abs(x(lo)) <= tolerance) { hi = lo; lo -= step; }
  if (lo <= 0) lo = 0;
  for (let k = 0; k < 80; k++) {
    const mid = 0.5 * (lo + hi);
    if (Math.abs(x(mid)) > tolerance) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

function response(zeta: number): (t: number) => number {
  if (zeta < 1) {
    const wd = Math.sqrt(1 - zeta * zeta);
    return (t) => Math.exp(-zeta * t) * (Math.cos(wd * t) + (zeta / wd) * Math.sin(wd * t));
  }
  if (zeta === 1) return (t) => Math.exp(-t) * (1 + t);
  const r = Math.sqrt(zeta * zeta - 1), p1 = -zeta + r, p2 = -zeta - r;
  // x = A e^{p1 t} + B e^{p2 t}, A + B = 1, A p1 + B p2 = 0
  const A = -p2 / (p1 - p2), B = p1 / (p1 - p2);
  return (t) => A * Math.exp(p1 * t) + B * Math.exp(p2 * t);
}

const clamp = (v: number, lo: number, hi: number): number => Math.min(hi, Math.max(lo, v));

/**
 * The natural frequency w0 (rad/s) and damping ratio ζ of VRM's spring-bone rule for a bar of
 * `length` (world units), linearised about its rest direction and taken at `rate` Hz.
 *
 * VRM's rule, per frame of h = 1/rate: the tail moves by (1 − dragForce) times its last move,
 * plus stiffness·h toward the bone's rest axis, plus gravityPower·h along gravityDir, then is put
 * back at the bar's length from the bone. For a small angle θ from the rest axis that is
 * θ[n+1] = θ[n] + (1 − d)(θ[n] − θ[n−1]) − (s·h / L)·θ[n], whose characteristic roots z1, z2 are
 * the frame-to-frame factors of a damped oscillator sampled at h: Pendula's poles are ln(z)/h.
 */
export function vrmOscillator(stiffness: number, dragForce: number, length: number, rate = 60): { w0: number; zeta: number } {
  const h = 1 / rate;
  const d = clamp(dragForce, 0, 0.999);
  const a = (stiffness * h) / length;
  const B = 2 - d - a, C = 1 - d;
  const disc = B * B - 4 * C;
  if (disc < 0) {
    const r = Math.sqrt(C);
    const phi = Math.acos(clamp(B / (2 * r), -1, 1));
    const sigma = -Math.log(C) / (2 * h), wd = phi / h;
    const w0 = Math.hypot(sigma, wd);
    return { w0, zeta: sigma / w0 };
  }
  // Real roots: an overdamped frame-to-frame decay. A root at or below 0 (a rule so stiff that it
  // overshoots every frame) is taken as the fastest decay Pendula is given (1e-3 per frame).
  const q = Math.sqrt(disc);
  const z1 = clamp((B + q) / 2, 1e-3, 1 - 1e-9), z2 = clamp((B - q) / 2, 1e-3, 1 - 1e-9);
  const p1 = Math.log(z1) / h, p2 = Math.log(z2) / h;
  const w0 = Math.sqrt(p1 * p2);
  return { w0, zeta: -(p1 + p2) / (2 * w0) };
}

/**
 * Pendula's parameters for a VRM joint (see the README's VRM section for the derivation):
 *
 * - settling time and damping ratio: the poles of VRM's rule at `referenceRate`
 *   ({@link vrmOscillator}), ζ and w0 clamped to Pendula's ranges, Ts = T1(ζ)/w0;
 * - gravity: VRM's bar rests along s·axis + g·gravityDir (s stiffness, g gravityPower, axis the
 *   rest direction), at θ = atan2(g sin φ, s + g cos φ) from the axis (φ between the axis and
 *   gravityDir); Pendula's pull A along gravityDir rests at A sin φ / (w0² L). A is chosen so the
 *   two agree at the rest pose: A = θ w0² L / sin φ (its limit g/(s + g)·w0² L along the axis).
 *
 * @param settings The joint's VRM settings.
 * @param length The bar's length, world units (metres).
 * @param axis The bar's rest direction, world space (any length > 0).
 */
export function vrmToPendula(settings: VRMJointSettings, length: number, axis: ArrayLike<number>, options: MappingOptions = {}): MappedJoint {
  const rate = options.referenceRate ?? 60;
  const { w0: w, zeta: z } = vrmOscillator(settings.stiffness, settings.dragForce, length, rate);
  const zeta = clamp(Number.isFinite(z) ? z : 1e3, 1e-3, 1e3);
  const t1 = unitSettlingTime(zeta, options.settling ?? 'exact', options.tolerance ?? 0.05);
  const settlingTime = clamp(w > 0 ? t1 / w : 1e3, 1e-3, 1e3);
  const w0 = t1 / settlingTime;
  const gravity: [number, number, number] = [0, 0, 0];
  const g = settings.gravityPower, s = settings.stiffness;
  if (g > 0) {
    const al = Math.hypot(axis[0]!, axis[1]!, axis[2]!) || 1;
    const [gx, gy, gz] = settings.gravityDir;
    const cos = clamp((axis[0]! * gx + axis[1]! * gy + axis[2]! * gz) / al, -1, 1);
    const sin = Math.sqrt(1 - cos * cos);
    const theta = Math.atan2(g * sin, s + g * cos);
    let ratio = sin > 1e-6 ? theta / sin : s + g * cos > 0 ? g / (s + g * cos) : 10;
    ratio = Math.min(ratio, 10);
    const A = ratio * w0 * w0 * length;
    for (let c = 0; c < 3; c++) gravity[c] = clamp(A * settings.gravityDir[c]!, -1e3, 1e3);
  }
  return { settlingTime, dampingRatio: zeta, gravity, w0 };
}
