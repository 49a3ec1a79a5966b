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

// The arithmetic below is on plain numbers written straight into the fields: a double passed to
// a call that V8 did not inline (`v.set(x / l, ...)`, `addScaledVector(u, -s)`) is boxed, 16
// bytes per call, and whether it inlines varies from run to run.

/** v scaled to unit length. */
function unit(v: Vector3): Vector3 {
  const l = Math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  if (l > 0) { v.x /= l; v.y /= l; v.z /= l; }
  return v;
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
  const m = camera.matrixWorld.elements;
  const rl = Math.sqrt(m[0]! * m[0]! + m[1]! * m[1]! + m[2]! * m[2]!);  // the camera's right
  const ul = Math.sqrt(m[4]! * m[4]! + m[5]! * m[5]! + m[6]! * m[6]!);  // and up, in the world
  // Along the drag on screen (screen y grows down), a unit vector:
  let x = (m[0]! / rl) * sx - (m[4]! / ul) * sy, y = (m[1]! / rl) * sx - (m[5]! / ul) * sy, z = (m[2]! / rl) * sx - (m[6]! / ul) * sy;
  const l = Math.sqrt(x * x + y * y + z * z), fl = Math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z);
  // then `depth` of the view ray's direction:
  x = (x / l) * (1 - depth) + (f.x / fl) * depth;
  y = (y / l) * (1 - depth) + (f.y / fl) * depth;
  z = (z / l) * (1 - depth) + (f.z / fl) * depth;
  const n = Math.sqrt(x * x + y * y + z * z);
  target.x = x / n; target.y = y / n; target.z = z / n;
  return target;
}

function surfaceDirection(normal: Vector3, matrixWorld: Matrix4, f: Vector3, depth: number, target: Vector3): Vector3 {
  // The face normal is in the object's frame (uniformly scaled: a direction transform does).
  _n.copy(normal).transformDirection(matrixWorld);
  const nx = -_n.x, ny = -_n.y, nz = -_n.z;  // into the surface
  const fl = Math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z);
  const fx = f.x / fl, fy = f.y / fl, fz = f.z / fl;
  const keep = -(1 - depth) * (nx * fx + ny * fy + nz * fz);  // keep `depth` of its part along the view
  const x = nx + keep * fx, y = ny + keep * fy, z = nz + keep * fz;
  const l2 = x * x + y * y + z * z;
  // Square on, nothing is left across the view: push along the ray.
  if (l2 < 1e-4) { target.x = fx; target.y = fy; target.z = fz; return target; }
  const l = Math.sqrt(l2);
  target.x = x / l; target.y = y / l; target.z = z / l;
  return target;
}
