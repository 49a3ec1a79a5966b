/**
 * Clicks and swipes on rigged bodies (characters, mocap): a click pushes the bones skinning the
 * point under the cursor, into the surface and across the view by default (`hitDirection` of
 * `@pendula/three`, the panel's "hit direction"), so the reaction shows on screen; a drag that
 * starts on a body swipes it along the drag. A drag off every body orbits the camera.
 */
import { hitDirection, type PendulumRig } from '@pendula/three';
import { Ray, Vector3, type Intersection, type Raycaster } from 'three';
import type { SceneContext } from './app.js';

interface Grab { rig: PendulumRig; at: Intersection; ray: Ray }

const _direction = new Vector3();

/** The nearest point of the rigs' skinned surfaces under the ray (`rig.raycast`: on their animated pose). */
function nearest(rigs: readonly PendulumRig[], raycaster: Raycaster): Grab | null {
  let best: Grab | null = null;
  for (const rig of rigs) {
    const [at] = rig.raycast(raycaster);
    if (at && (!best || at.distance < best.at.distance)) best = { rig, at, ray: raycaster.ray };
  }
  return best && { ...best, ray: best.ray.clone() };
}

/** Wires the stage's clicks and swipes to `rig.hit` on the scene's current `rigs()` (none: nothing happens). */
export function hitBodies(ctx: SceneContext, rigs: () => readonly PendulumRig[]): void {
  const stage = ctx.stage!;
  const push = (grab: Grab, direction: Vector3): void => {
    grab.rig.hit(grab.at, direction, ctx.tuning.hitStrength, { duration: ctx.tuning.hitDuration });
    ctx.hit();
  };
  stage.onClick((ray) => {
    const grab = nearest(rigs(), ray);
    if (grab) push(grab, hitDirection(grab.at, grab.ray, { mode: ctx.tuning.hitDirection }, _direction));
  });
  stage.onSwipe((ray) => nearest(rigs(), ray), (grab, swipe) => {
    push(grab, hitDirection(grab.at, grab.ray, { mode: 'swipe', swipe, camera: stage.camera }, _direction));
  });
}
