/**
 * `@pendula/three`: make any three.js `SkinnedMesh` or `Skeleton` react to hits with Pendula's
 * controllable pendulums, play its animation exactly otherwise, and draw what happens.
 *
 * ```ts
 * import { loadPendula } from '@pendula/core';
 * import { PendulumRig } from '@pendula/three';
 * const world = (await loadPendula()).createWorld();
 * const rig = new PendulumRig(world, skinnedMesh);
 * // each frame: mixer.update(dt); rig.update(dt);
 * ```
 * @packageDocumentation
 */
export { PendulumRig, type PendulumRigOptions, type BoneParamsOption, type BoneColliderOptions, type RigCollider, type RigHit } from './rig.js';
export { ObjectCollider } from './collider.js';
export { createBodyColliders, type BodyCollidersOptions } from './body.js';
export { PendulumRigHelper, type PendulumRigHelperOptions } from './helper.js';
export { hitDirection, type HitDirectionOptions } from './direction.js';
export { createCapsuleBody, type CapsuleBodyOptions } from './capsule.js';
export { PendulumCloth, type PendulumClothOptions } from './cloth.js';

/** Version of this package. */
export const VERSION = '0.1.0';
export { createOctopus, Octopus, type OctopusOptions } from './octopus.js';
export { createRope, Rope, RopeLine, type RopeOptions } from './rope.js';
