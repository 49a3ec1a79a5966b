/**
 * @pendula/core: controllable pendulums that add physics-like reactions to skeleton animation
 * (Abdul Karim et al., "Adding physical like reaction effects to skeleton-based animations using
 * controllable pendulums"), with a WebAssembly core.
 *
 * ```ts
 * import { loadPendula } from '@pendula/core';
 * const pendula = await loadPendula();
 * const world = pendula.createWorld();
 * const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], dampingRatio: 0.3 }] });
 * tree.perturb(0, [0.1, 0, 0]);
 * world.step(1 / 60);
 * ```
 * @packageDocumentation
 */
export { loadPendula, type LoadOptions, type WasmSource } from './loader.js';
export { Pendula } from './pendula.js';
export { World, Tree } from './world.js';
export { Cloth, type ClothOptions } from './cloth.js';
export { Collider } from './collider.js';
export { PendulaError, type PendulaErrorCode } from './errors.js';
export {
  DEFAULT_JOINT_PARAMS,
  DEFAULT_WORLD_OPTIONS,
  type Aggregate,
  type ColliderOptions,
  type ColliderScope,
  type ColliderShape,
  type PerturbOptions,
  type StepStats,
  type Gains,
  type GainsOptions,
  type Coupling,
  type Integrator,
  type JointDef,
  type JointParams,
  type ResolvedJointParams,
  type Quat,
  type SettlingMode,
  type TargetSpace,
  type TreeDef,
  type Vec3,
  type XYZ,
  type XYZW,
  type WindOptions,
  type WorldOptions,
} from './types.js';
