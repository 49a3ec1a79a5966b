/**
 * The C ABI of `wasm/include/pendula/pendula.h`, as the loader binds it: export signatures,
 * enum values and the byte layout of the def structs. Internal to the package.
 * @internal
 */

/** Must equal `PDL_ABI_VERSION` of the module. */
export const ABI_VERSION = 16;

/** Status codes (`pdl_Status`). */
export enum Status {
  Ok = 0,
  InvalidArgument = 1,
  OutOfRange = 2,
  InvalidStructure = 3,
  InvalidHandle = 4,
  OutOfMemory = 5,
  UnknownJoint = 6,
  LimitReached = 7,
}

/** Fields (`pdl_Field`), in the order of the header. */
export const FIELD_NAMES = [
  '', 'world', 'tree', 'joint', 'joints', 'parent', 'offset', 'tail', 'settlingTime',
  'dampingRatio', 'inertia', 'mass', 'weight', 'maxAngle', 'targetSpace', 'kinematic',
  'integrator', 'settling', 'tolerance', 'maxStep', 'dt', 'displacement', 'rootPosition',
  'rootRotation', 'view', 'iterations', 'aggregate', 'sleep', 'duration', 'wind', 'wind.direction',
  'wind.strength', 'wind.gustiness', 'wind.gustFrequency', 'cloth', 'columns', 'rows', 'perSide', 'width',
  'height', 'blend', 'sag', 'pin', 'position', 'rotation', 'horizontals',
  'snapshot', 'snapshot.magic', 'snapshot.version', 'snapshot.checksum', 'snapshot.trees', 'snapshot.treeId',
  'snapshot.jointCount', 'snapshot.structure', 'snapshot.world', 'snapshot.state', 'coupling',
  'maxSubsteps', 'collisionRadius', 'collisionMask', 'collider', 'shape', 'radius', 'halfLength', 'group',
  'snapshot.colliders', 'limitSwing', 'limitRest', 'twistSettlingTime', 'twistDampingRatio', 'limitTwist', 'twist',
  'gravity', 'fineSteps', 'trees', 'scope',
] as const;

/** Views (`pdl_View`). */
export enum View {
  LocalRotations = 0,
  OutputRotations = 1,
  TailPositions = 2,
  JointPositions = 3,
  Errors = 4,
  Rates = 5,
  TargetPositions = 6,
  Twists = 7,
  Contacts = 8,
  LocalOffsets = 9,
}

/** Byte layouts, checked against `pdl_SizeOf` at load. */
export const WORLD_DEF = {
  size: 48, tolerance: 0, maxStep: 8, integrator: 16, settling: 20, iterations: 24, aggregate: 28, sleep: 32, coupling: 36,
  maxSubsteps: 40, wholeSubsteps: 44,
} as const;
export const JOINT_PARAMS = {
  size: 184, settlingTime: 0, dampingRatio: 8, inertia: 16, mass: 24, weight: 32, maxAngle: 40, wind: 48,
  targetSpace: 56, kinematic: 60, collisionRadius: 64, collisionMask: 72, limitSwing: 80, limitRest: 96,
  twistSettlingTime: 128, twistDampingRatio: 136, limitTwist: 144, gravity: 160,
} as const;
export const JOINT_DEF = { size: 240, offset: 0, tail: 24, params: 48, parent: 232 } as const;
export const COLLIDER_DEF = {
  size: 96, position: 0, rotation: 24, radius: 56, halfLength: 64, shape: 72, group: 76, tree: 80, joint: 84, scope: 88,
} as const;
export const CLOTH_DEF = {
  size: 152, position: 0, rotation: 24, width: 56, height: 64, settlingTime: 72, dampingRatio: 88, blend: 104,
  sag: 112, inertia: 120, columns: 128, rows: 132, perSide: 136, pin: 140, rigidHorizontals: 144,
} as const;
export const WIND_DEF = { size: 48, direction: 0, strength: 24, gustiness: 32, gustFrequency: 40 } as const;
export const ERROR_INFO = {
  size: 40, status: 0, field: 4, joint: 8, component: 12, value: 16, min: 24, max: 32,
} as const;

type Ptr = number;

/** The module's exports. */
export interface Exports {
  memory: WebAssembly.Memory;
  _initialize?: () => void;
  pdl_AbiVersion(): number;
  pdl_SizeOf(which: number): number;
  pdl_LastError(): Ptr;
  pdl_Alloc(bytes: number): Ptr;
  pdl_Free(ptr: Ptr): void;
  pdl_HeapInUse(): number;
  pdl_SetDebug(on: number): void;
  pdl_StaleWrites(): number;
  pdl_DefaultWorldDef(def: Ptr): void;
  pdl_DefaultJointParams(params: Ptr): void;
  pdl_DefaultJointDef(def: Ptr): void;
  pdl_Gains(ts: number, zeta: number, settling: number, tolerance: number, out: Ptr): Status;
  pdl_World_Create(def: Ptr): number;
  pdl_World_Destroy(world: number): Status;
  pdl_World_Step(world: number, dt: number): Status;
  pdl_World_GetDef(world: number, out: Ptr): Status;
  pdl_World_TreeCount(world: number): number;
  pdl_World_GetStats(world: number, out: Ptr): Status;
  pdl_World_SetWind(world: number, wind: Ptr, seed: number): Status;
  pdl_DefaultClothDef(def: Ptr): void;
  pdl_World_AddCloth(world: number, def: Ptr, treeIds: Ptr): number;
  pdl_Cloth_Destroy(cloth: number): Status;
  pdl_Cloth_SetTransform(cloth: number, position: Ptr, rotation: Ptr): Status;
  pdl_Cloth_Update(cloth: number): Status;
  pdl_Cloth_GetInfo(cloth: number, out: Ptr): Status;
  pdl_Cloth_Stretch(cloth: number): number;
  pdl_Cloth_GetView(cloth: number, view: number): Ptr;
  pdl_World_GetWindAcceleration(world: number, out: Ptr): Status;
  pdl_World_AddTree(world: number, joints: Ptr, count: number, rootPosition: Ptr, rootRotation: Ptr): number;
  pdl_Tree_Destroy(tree: number): Status;
  pdl_Tree_JointCount(tree: number): number;
  pdl_Tree_SetRootTransform(tree: number, position: Ptr, rotation: Ptr): Status;
  pdl_World_SetRootTransforms(world: number, trees: Ptr, count: number, transforms: Ptr): Status;
  pdl_World_SetInputs(world: number, trees: Ptr, count: number, at: Ptr, inputs: Ptr, roots: Ptr): Status;
  pdl_World_GetOutputs(world: number, trees: Ptr, count: number, at: Ptr, outputs: Ptr): Status;
  pdl_Tree_SetInertialFrame(tree: number, position: Ptr, rotation: Ptr, teleport: number): Status;
  pdl_Tree_Perturb(tree: number, joint: number, displacement: Ptr, duration: number): Status;
  pdl_Tree_PerturbTwist(tree: number, joint: number, angle: number, duration: number): Status;
  pdl_Tree_Teleport(tree: number, position: Ptr, rotation: Ptr): Status;
  pdl_Tree_Reset(tree: number): Status;
  pdl_Tree_SetOptions(tree: number, iterations: number, aggregate: number): Status;
  pdl_Tree_SettleTime(tree: number, joint: number): number;
  pdl_Tree_IsSleeping(tree: number): number;
  pdl_Tree_GetJointParams(tree: number, joint: number, out: Ptr): Status;
  pdl_Tree_SetJointParams(tree: number, joint: number, params: Ptr): Status;
  pdl_Tree_GetView(tree: number, view: number): Ptr;
  pdl_Tree_UpdateTargets(tree: number): number;
  pdl_DefaultColliderDef(def: Ptr): void;
  pdl_World_AddCollider(world: number, def: Ptr): number;
  pdl_Collider_Destroy(collider: number): Status;
  pdl_Collider_SetTransform(collider: number, position: Ptr, rotation: Ptr): Status;
  pdl_Collider_Teleport(collider: number, position: Ptr, rotation: Ptr): Status;
  pdl_World_SnapshotSize(world: number): number;
  pdl_World_Snapshot(world: number, out: Ptr, bytes: number): Status;
  pdl_World_Restore(world: number, input: Ptr, bytes: number): Status;
}
