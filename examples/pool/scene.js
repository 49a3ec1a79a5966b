// The pool's scene, in a module of its own so that a test can run it in Node too and compare:
// eight ropes (examples/worker's), their roots swaying side to side, the first hit at frame 0.
import { ropeJoints } from '../worker/rope.js';

export const ROPES = 8;
export const FRAMES = 90;

/** Rope k's definition. */
export function ropeDef(k) {
  return { joints: ropeJoints(8).map((j) => ({ ...j, inertia: 0.5 })), rootPosition: [k - 3.5, 2, 0] };
}

/** Frame f's root transforms of the ropes (7 numbers each), into `out`. */
export function roots(f, out) {
  for (let k = 0; k < ROPES; k++) out.set([k - 3.5 + 0.2 * Math.sin(f / 12 + k), 2, 0, 0, 0, 0, 1], 7 * k);
  return out;
}

/** The first frame's push on rope k (a tenth of a second, on its sixth segment). */
export function firstHit(k) {
  return { joint: 5, push: [0.1 + 0.05 * k, 0, 0], duration: 0.1 };
}
