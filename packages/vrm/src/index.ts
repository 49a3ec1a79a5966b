/**
 * @pendula/vrm: VRM avatars' spring bones (VRMC_springBone 1.0 with its extended colliders, and
 * VRM 0.x secondaryAnimation) and colliders as Pendula trees, from three-vrm's VRM or from the
 * raw glTF JSON.
 * @packageDocumentation
 */
export { PendulaVRM } from './vrm.js';
export type {
  PendulaVRMOptions, PendulaVRMJoint, PendulaVRMCollider, VRMLike, GLTFLike, ThreeVRMManager, ThreeVRMJoint, ThreeVRMCollider,
} from './vrm.js';
export { readVRMSpringBones } from './schema.js';
export type {
  ReadVRMOptions, VRMSpringBoneData, VRMSpringData, VRMJointData, VRMJointSettings, VRMColliderData, VRMColliderGroupData, VRMColliderShape,
} from './schema.js';
export { vrmToPendula, vrmOscillator, unitSettlingTime } from './mapping.js';
export type { MappingOptions, MappedJoint } from './mapping.js';
