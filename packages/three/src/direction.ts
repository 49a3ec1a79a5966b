// Hit directions that read on screen (issue 18, point 3): a push along the view ray moves a body in
// depth, which the viewer barely sees.
import { Vector3, type Camera, type Intersection, type Matrix4, type Ray } from 'three';
import { checkOptionsObject, describe, numberOption, optionError } from './validate.js';

/** Options of {@link hitDirection}. */
export interface HitDirectionOptions {
  /**
   * `'ray'`: along the view ray (a push in depth). `'surface'`: into the surface where it was hit
   * (its inward normal), with most of its part along the view ray removed, so that a hit on the
   * side of a body pushes it sideways on screen; a hit square on falls back to the ray.
   * `'swipe'`: along a drag on screen (`swipe`, in pixels, y down), seen from `camera`.
   * @default 'surface'
   */
  mode?: 'ray' | 'surface' | 'swipe';
  /**
   * How much of the view ray's direction the push keeps, in [0, 1]: 0 pushes only across the
   * screen, 1 along the ray. @default 0.3
   */
  depth?: number;
  /** The drag on screen for `'swipe'`, pixels, y down (a `PointerEvent`'s movement). */
  swipe?: { readonly x: number; readonly y: number };
  /** The camera the drag was made in, for `'swipe'`. */
  camera?: Camera;
}

const KEYS = ['mode', 'depth', 'swipe', 'camera'] as const;
const _n = /*@__PURE__*/ new Vector3();
const _right = /*@__PURE__*/ new Vector3();
const _up = /*@__PURE__*/ new Vector3();

/**
 * A unit direction for `rig.hit` (or `cloth.poke`, `tree.perturb`) that reads on screen, written
 * into `target`. With `'surface'` (the default) the push goes into the surface hit, tilted across
 * the view: `intersection` must come from a mesh raycast (three.js computes its face normal on the
 * skinned triangle). With `'swipe'` it follows a drag. Allocates nothing.
 *
 * ```ts
 * const [hit] = rig.raycast(raycaster);
 * if (hit) rig.hit(hit, hitDirection(hit, raycaster.ray, {}, dir), 0.05 * rig.size);
 * // a drag: hitDirection(hit, raycaster.ray, { mode: 'swipe', swipe: { x: dx, y: dy }, camera }, dir)
 * ```
 */
export function hitDirection(intersection: Intersection | null, ray: Ray, options: HitDirectionOptions = {}, target = new Vector3()): Vector3 {
  const P = 'hitDirection: ';
  if (options === null || typeof options !== 'object') checkOptionsObject(options, KEYS, P);  // (throws)
  for (const key in options) if (!(KEYS as readonly string[]).includes(key)) checkOptionsObject(options, KEYS, P);  // (no allocation when valid)
  if (ray === null || typeof ray !== 'object' || !(ray.direction as Vector3 | undefined)?.isVector3) throw optionError(P, 'ray', 'a Ray', ray);
  let depth = 0.3;
  if (options.depth !== undefined) {
    depth = options.depth;
    if (!(typeof depth === 'number' && depth >= 0 && depth <= 1)) numberOption(depth, 0.3, P, 'depth', { min: 0, max: 1 });  // (throws)
  }
  const mode = options.mode ?? 'surface';
  if (mode === 'ray') return unit(target.copy(ray.direction));
  if (mode === 'swipe') return swipeDirection(ray.direction, options, depth, target);
  if (mode !== 'surface') throw optionError(P, 'mode', "'ray', 'surface' or 'swipe'", mode);
  const face = intersection?.face;
  if (!intersection || !face) throw optionError(P, 'intersection', 'a mesh Intersection (with a face)', intersection === null ? null : describe(intersection));
  return surfaceDirection(face.normal, intersection.object.matrixWorld, ray.direction, depth, target);
}

/** v scaled to unit length (by hand: V8 boxes the double that a call to `length()` returns when not inlined). */
function unit(v: Vector3): Vector3 {
  const l = Math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  return l > 0 ? v.set(v.x / l, v.y / l, v.z / l) : v;
}

function swipeDirection(f: Vector3, options: HitDirectionOptions, depth: number, target: Vector3): Vector3 {
  const P = 'hitDirection: ';
  const swipe = options.swipe, camera = options.camera;
  if (swipe === null || typeof swipe !== 'object' || typeof swipe.x !== 'number' || typeof swipe.y !== 'number'
    || !Number.isFinite(swipe.x) || !Number.isFinite(swipe.y)) {
    throw optionError(P, 'swipe', 'an { x, y } drag in pixels', swipe);
  }
  if (camera === null || typeof camera !== 'object' || !(camera as Camera).isCamera) throw optionError(P, 'camera', 'a Camera', camera);
  const sx = swipe.x, sy = swipe.y;
  if (sx === 0 && sy === 0) return unit(target.copy(f));
  camera.updateMatrixWorld();
  unit(_right.setFromMatrixColumn(camera.matrixWorld, 0));
  unit(_up.setFromMatrixColumn(camera.matrixWorld, 1));
  unit(_n.copy(f));
  unit(target.copy(_right).multiplyScalar(sx).addScaledVector(_up, -sy));  // (screen y grows down)
  return unit(target.multiplyScalar(1 - depth).addScaledVector(_n, depth));
}

function surfaceDirection(normal: Vector3, matrixWorld: Matrix4, f: Vector3, depth: number, target: Vector3): Vector3 {
  // The face normal is in the object's frame (uniformly scaled: a direction transform does).
  _n.copy(normal).transformDirection(matrixWorld).negate();  // into the surface
  unit(target.copy(f));
  const along = _n.x * target.x + _n.y * target.y + _n.z * target.z;
  _n.addScaledVector(target, -(1 - depth) * along);  // keep `depth` of its part along the view
  // Square on, nothing is left across the view: push along the ray.
  if (_n.x * _n.x + _n.y * _n.y + _n.z * _n.z < 1e-4) return target;
  return unit(target.copy(_n));
}
