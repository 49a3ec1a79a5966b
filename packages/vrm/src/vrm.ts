import { Quaternion, Skeleton, Vector3 } from 'three';
import type { SkinnedMesh } from 'three';
import type { Intersection, Object3D, Raycaster } from 'three';
import { PendulaError } from '@pendula/core';
import type { ColliderScope, JointParams, PerturbOptions, Tree, World } from '@pendula/core';
import { PendulumRig } from '@pendula/three';
import type { RigCollider } from '@pendula/three';
import { readVRMSpringBones } from './schema.js';
import type { VRMColliderShape, VRMJointSettings, VRMSpringBoneData } from './schema.js';
import { vrmToPendula } from './mapping.js';
import type { MappedJoint, MappingOptions } from './mapping.js';

/** What three-vrm's `VRMSpringBoneManager` gives, as far as this module reads it. */
/** A three-vrm spring bone joint, as far as this module reads it. */
export interface ThreeVRMJoint {
  bone: Object3D;
  child: Object3D | null;
  settings: { stiffness: number; dragForce: number; gravityPower: number; gravityDir: { x: number; y: number; z: number }; hitRadius: number };
  colliderGroups: { colliders: ThreeVRMCollider[] }[];
  center: Object3D | null;
  initialLocalChildPosition: Vector3;
}
/** A three-vrm collider, as far as this module reads it. */
export interface ThreeVRMCollider {
  parent: Object3D | null;
  shape: { type: string; offset?: Vector3; radius?: number; tail?: Vector3; normal?: Vector3; inside?: boolean };
}
/** three-vrm's `VRMSpringBoneManager`, as far as this module reads it (and `replaced` keeps it). */
export interface ThreeVRMManager {
  joints: Set<ThreeVRMJoint>;
  colliderGroups: { colliders: ThreeVRMCollider[] }[];
  reset(): void;
  update(delta: number): void;
}
/** A three-vrm `VRM` (`gltf.userData.vrm`), as far as this module reads it. */
export interface VRMLike {
  scene: Object3D;
  springBoneManager?: ThreeVRMManager | null;
}
/** A GLTFLoader result (`gltf`), as far as this module reads it. */
export interface GLTFLike {
  scene: Object3D;
  parser: { json: unknown; associations: Map<Object3D, { nodes?: number }> };
  userData?: Record<string, unknown>;
}

/** Options of {@link PendulaVRM}. */
export interface PendulaVRMOptions extends MappingOptions {
  /**
   * The avatar's other bones (the humanoid): `'react'` makes them pendulums that play the
   * animation exactly until a hit (`bodyParams`); `'pinned'` keeps them on the animation (hits
   * then move only the spring bones); `'none'` leaves them out of Pendula, as three-vrm does:
   * the trees hold only the spring bones and the bones they hang from or that carry colliders
   * (those pinned), so a frame costs what the springs do (about half of `'react'`'s on Godette),
   * and hits move only the spring bones. The springs move the same under `'pinned'` and
   * `'none'`. @default 'react'
   */
  body?: 'react' | 'pinned' | 'none';
  /** Parameters of the body's pendulums with `body: 'react'`. @default { settlingTime: 0.5, dampingRatio: 0.5 } */
  bodyParams?: JointParams;
  /** Per-joint overrides over the mapped parameters (`settings`: the VRM joint's). */
  springParams?: (bone: Object3D, settings: VRMJointSettings, mapped: MappedJoint) => JointParams | undefined;
  /** From the glTF JSON: see `readVRMSpringBones`. @default false */
  strict?: boolean;
  /** From the glTF JSON: read VRMC_springBone_extended_collider. @default true */
  extendedColliders?: boolean;
  /**
   * With a three-vrm VRM: take its `springBoneManager` off (`vrm.springBoneManager` becomes
   * null, kept as `replaced`), put its bones back at rest and give them back to three.js's matrix
   * updates, so that `vrm.update(dt)` no longer runs it. @default true
   */
  replace?: boolean;
}

/** A collider made from a VRM collider: riding on its node, in one Pendula group. */
export interface PendulaVRMCollider extends RigCollider {
  /** The Pendula collider group (the VRM collider group's index, mod 32). */
  readonly group: number;
}

/** One imported spring joint. */
export interface PendulaVRMJoint {
  readonly bone: Object3D;
  readonly settings: VRMJointSettings;
  readonly params: MappedJoint;
  /** World units. */
  readonly length: number;
  /** Its spring's name. */
  readonly spring: string;
}

interface ColliderSpec {
  node: Object3D;
  shape: VRMColliderShape;
  offset: Vector3;
  radius: number;
  tail: Vector3;
  normal: Vector3;
}
interface JointSpec {
  bone: Object3D;
  tail: Vector3;  // in the bone's frame and units
  settings: VRMJointSettings;
  groups: number[];
  center: Object3D | null;
  spring: string;
}

const _v = /*@__PURE__*/ new Vector3();
const _w = /*@__PURE__*/ new Vector3();
const _q = /*@__PURE__*/ new Quaternion();
const _s = /*@__PURE__*/ new Vector3();
const UP = /*@__PURE__*/ new Vector3(0, 1, 0);

function vrmError(message: string, field: string, value?: unknown): PendulaError {
  return new PendulaError('INVALID_ARGUMENT', `PendulaVRM: ${message}`, field, value);
}

/**
 * A VRM avatar's spring bones and colliders as Pendula trees: a drop-in for three-vrm's
 * `springBoneManager` that keeps the same motion at every frame rate and can be hit.
 *
 * ```ts
 * const springs = new PendulaVRM(world, gltf.userData.vrm);   // or new PendulaVRM(world, gltf)
 * // each frame:
 * mixer.update(dt);
 * vrm.update(dt);        // humanoid, look-at, expressions (its spring bones are off now)
 * springs.update(dt);    // capture, world.step(dt), apply
 * ```
 * Build it with the avatar in its rest pose, at its final scale (`rebuild` otherwise).
 */
export class PendulaVRM {
  /** The rig over the avatar's skeleton and spring bones: hits, raycasts, teleport, reset. */
  readonly rig: PendulumRig;
  readonly world: World;
  /** The imported spring joints, in the rig's order. */
  readonly joints: readonly PendulaVRMJoint[];
  /** The colliders made (one per VRM collider and collider group that holds it). */
  readonly colliders: readonly PendulaVRMCollider[];
  /** What the import skipped or replaced by a fallback (see `readVRMSpringBones`). */
  readonly warnings: readonly string[];
  /** `'1.0'` or `'0.x'` (from the JSON), `'three-vrm'` (from a VRM's springBoneManager). */
  readonly source: '1.0' | '0.x' | 'three-vrm' | 'none';
  /** three-vrm's manager, taken off the VRM (`replace`), or null. */
  readonly replaced: ThreeVRMManager | null = null;
  // For rescale(): each collider's index in rig.colliders.
  private readonly colliderIndex: number[] = [];

  /**
   * @param world The world of the trees (`pendula.createWorld()`).
   * @param avatar A three-vrm `VRM` (`gltf.userData.vrm`) or a `GLTFLoader` result of a VRM file
   *   (its `parser.json` is read: no three-vrm needed).
   * @throws PendulaError `INVALID_ARGUMENT` for an avatar that is neither, or (with `strict`) a
   *   malformed extension; the rig's and core's errors for what they refuse.
   */
  constructor(world: World, avatar: VRMLike | GLTFLike, options: PendulaVRMOptions = {}) {
    if (avatar === null || typeof avatar !== 'object' || !(avatar as VRMLike).scene?.isObject3D) {
      throw vrmError(`avatar must be a three-vrm VRM or a GLTFLoader result, got ${avatar === null ? 'null' : typeof avatar}`, 'avatar', avatar);
    }
    if (options === null || typeof options !== 'object') throw vrmError('options must be an object', 'options', options);
    this.world = world;
    const body = options.body ?? 'react';
    if (body !== 'react' && body !== 'pinned' && body !== 'none') throw vrmError(`body must be 'react', 'pinned' or 'none', got ${String(body)}`, 'body', body);
    const warnings: string[] = [];
    let joints: JointSpec[];
    let colliders: ColliderSpec[];
    let groups: number[][];
    const ends = new Set<Object3D>();
    const scene = avatar.scene;
    scene.updateMatrixWorld(true);

    const manager = (avatar as VRMLike).springBoneManager ?? ((avatar as GLTFLike).userData?.vrm as VRMLike | undefined)?.springBoneManager;
    const parser = (avatar as GLTFLike).parser;
    if (manager && typeof manager === 'object' && manager.joints instanceof Set) {
      this.source = 'three-vrm';
      if (options.replace !== false) {
        manager.reset();
        const owner = (avatar as VRMLike).springBoneManager ? avatar as VRMLike : (avatar as GLTFLike).userData!.vrm as VRMLike;
        owner.springBoneManager = null;
        this.replaced = manager;
        for (const j of manager.joints) j.bone.matrixAutoUpdate = true;
        scene.updateMatrixWorld(true);
      }
      ({ joints, colliders, groups } = fromManager(manager, ends));
    } else if (parser && parser.json && parser.associations instanceof Map) {
      const data = readVRMSpringBones(parser.json, { strict: options.strict, extendedColliders: options.extendedColliders });
      this.source = data.version;
      warnings.push(...data.warnings);
      ({ joints, colliders, groups } = fromData(data, parser.associations, ends, warnings, options.strict === true));
    } else {
      throw vrmError('avatar has neither a springBoneManager (three-vrm) nor parser.json and parser.associations (GLTFLoader)', 'avatar', avatar);
    }
    // `center`: inertia holds the tails still in that node (the rig's inertial frame), so its
    // motion drags nothing. One per avatar: the one most joints name.
    const centers = new Map<Object3D | null, number>();
    for (const j of joints) centers.set(j.center, (centers.get(j.center) ?? 0) + 1);
    let center: Object3D | null = null;
    for (const [c, n] of centers) if (c && (!center || n > centers.get(center)!)) center = c;
    if (center && centers.size > 1) {
      const others = [...centers.keys()].filter((c) => c !== center).map((c) => (c ? `'${c.name}'` : 'none'));
      warnings.push(`springs name ${centers.size} centers: Pendula holds every tail in one, '${center.name}' (${centers.get(center)} of ${joints.length} joints; the others name ${others.join(', ')})`);
    }
    if (groups.length > 32) warnings.push(`${groups.length} collider groups: Pendula has 32, group g uses bit g % 32 (some joints may meet colliders of another group)`);

    // The rig: the mesh with the most bones (hits and raycasts need a SkinnedMesh), plus every
    // spring bone, tail and collider node, and the other meshes' bones.
    const meshes: SkinnedMesh[] = [];
    scene.traverse((o) => { if ((o as SkinnedMesh).isSkinnedMesh) meshes.push(o as SkinnedMesh); });
    meshes.sort((a, b) => b.skeleton.bones.length - a.skeleton.bones.length);
    const include = new Set<Object3D>();
    for (const m of meshes.slice(1)) for (const b of m.skeleton.bones) include.add(b);
    for (const j of joints) include.add(j.bone);
    for (const e of ends) include.add(e);
    for (const c of colliders) include.add(c.node);
    const target: SkinnedMesh | Skeleton = meshes[0] ?? new Skeleton([...include] as never[]);
    // Without the body: the spring bones, their tails and the collider nodes, and the nodes from
    // them up to their nearest common ancestor (so that they make one tree, which its colliders
    // meet alone), the meshes still there for raycasts and hits.
    const springsOnly: Object3D[] = [];
    if (body === 'none') {
      for (const j of joints) springsOnly.push(j.bone);
      for (const e of ends) springsOnly.push(e);
      for (const c of colliders) springsOnly.push(c.node);
      const common = commonAncestor(springsOnly);
      if (common && !springsOnly.includes(common)) springsOnly.push(common);
    }

    const jointOf = new Map<Object3D, JointSpec>();
    for (const j of joints) {
      if (jointOf.has(j.bone)) warnings.push(`bone '${j.bone.name}' is in two springs: the first one's settings are kept`);
      else jointOf.set(j.bone, j);
    }
    // Descendants of spring joints that are not joints themselves (a 1.0 chain's tail and what
    // hangs below it) ride on them.
    const underSpring = (b: Object3D): boolean => {
      for (let p = b.parent; p; p = p.parent) if (jointOf.has(p)) return true;
      return false;
    };
    const mapped: PendulaVRMJoint[] = [];
    const bodyParams: JointParams = body !== 'react'
      ? { kinematic: true, targetSpace: 'parent', collisionMask: 0 }
      : { settlingTime: 0.5, dampingRatio: 0.5, ...options.bodyParams, collisionMask: 0 };
    const mapping: MappingOptions = {
      referenceRate: options.referenceRate ?? 60,
      settling: options.settling ?? world.options.settling,
      tolerance: options.tolerance ?? world.options.tolerance,
    };
    this.rig = new PendulumRig(world, target, {
      ...(body === 'none' ? { only: springsOnly } : { include: [...include] }),
      inertialFrame: center,
      tail: (b) => {
        const j = jointOf.get(b);
        return j ? [j.tail.x, j.tail.y, j.tail.z] : undefined;
      },
      bones: (b) => {
        const j = jointOf.get(b);
        if (!j) return underSpring(b) ? { kinematic: true, targetSpace: 'parent', collisionMask: 0 } : bodyParams;
        b.matrixWorld.decompose(_v, _q, _s);
        const length = j.tail.length() * Math.abs(_s.x);
        const axis = _w.copy(j.tail).transformDirection(b.matrixWorld);
        const m = vrmToPendula(j.settings, length, [axis.x, axis.y, axis.z], mapping);
        let mask = 0;
        for (const g of j.groups) mask |= 1 << (g % 32);
        mapped.push({ bone: b, settings: j.settings, params: m, length, spring: j.spring });
        // hitRadius is in the joint's units, as the colliders' radii are: it follows the scale.
        const params: JointParams = {
          kinematic: false, targetSpace: 'parent', inertia: 1,
          settlingTime: m.settlingTime, dampingRatio: m.dampingRatio, gravity: m.gravity,
          collisionRadius: j.settings.hitRadius * Math.abs(_s.x), collisionMask: mask >>> 0,
        };
        const own = options.springParams?.(b, j.settings, m);
        return own ? { ...params, ...own } : params;
      },
    });
    this.joints = mapped;
    // Colliders: one per (collider, group holding it), riding on its node. A VRM's colliders are
    // its own springs': one whose springs are all in its node's tree meets that tree alone (scope
    // 'tree'), so that avatars do not meet each other's and a crowd's step looks at each avatar's
    // own; one that springs of another tree of the avatar meet, every tree of the world.
    const treeOf = (o: Object3D): Tree | undefined => this.rig.treeJointOf(o)?.tree;
    const scopeOf = (node: Object3D, group: number): ColliderScope => {
      const own = treeOf(node);
      for (const j of joints) if (j.groups.includes(group) && treeOf(j.bone) !== own) return 'world';
      return 'tree';
    };
    const made: PendulaVRMCollider[] = [];
    groups.forEach((list, g) => {
      for (const k of list) {
        const c = colliders[k]!;
        const scope = scopeOf(c.node, g);
        made.push(addCollider(this.rig, c, g % 32, scope));
        this.colliderIndex.push(this.rig.colliders.length - 1);
      }
    });
    this.colliders = made;
    this.warnings = warnings;
  }

  /** A frame: `rig.capture()`, `world.step(dt)`, `rig.apply()`. Call after `vrm.update(dt)`. */
  update(dt: number): void {
    this.rig.update(dt);
  }

  /**
   * After moving, turning or scaling the avatar with no motion in between: no reaction. A new
   * scale (a uniform one, on the avatar's scene or any node above its bones) goes through
   * `rescale()` first.
   * @throws PendulaError `INVALID_ARGUMENT` (field `scale`) for a non-uniform, zero or non-finite scale.
   */
  teleport(): void {
    this.rescale();
    this.rig.teleport();
  }

  /**
   * After a change of the avatar's scale: rebuilds its trees at the new scale (`rig.rescale`) and
   * puts them there with no reaction, everything following the scale, colliders included (their
   * radii and offsets, the joints' hitRadius and gravity): the avatar rests and moves as before,
   * scaled. The parameters stay as mapped at import (an import at the new scale would map VRM's
   * stiffness, in world units per second, to longer periods on the longer bars: build a new
   * PendulaVRM for that). The swings under way go on. `teleport()` calls it. `rig.trees`,
   * `colliders[i].collider` and `joints[i]` are new objects afterwards.
   * @returns The ratio of the new scale to the old one (1: nothing changed).
   * @throws PendulaError `INVALID_ARGUMENT` (field `scale`) for a non-uniform, zero or non-finite
   *   scale; nothing changes then.
   */
  rescale(): number {
    const k = this.rig.rescale();
    if (k === 1) return 1;
    const joints = this.joints as PendulaVRMJoint[];
    for (let i = 0; i < joints.length; i++) {
      const j = joints[i]!, a = Math.abs(k);
      joints[i] = { ...j, length: j.length * a, params: { ...j.params, gravity: [j.params.gravity[0] * a, j.params.gravity[1] * a, j.params.gravity[2] * a] } };
    }
    const colliders = this.colliders as PendulaVRMCollider[];
    for (let i = 0; i < colliders.length; i++) colliders[i] = { ...this.rig.colliders[this.colliderIndex[i]!]!, group: colliders[i]!.group };
    return k;
  }

  /** Ends every reaction and puts the bones on the animation (three-vrm's `reset()`). */
  reset(): void {
    this.rig.reset();
  }

  /** Raycasts the avatar's skinned meshes on their animated surface (see `PendulumRig.raycast`). */
  raycast(raycaster: Raycaster, target?: Intersection[]): Intersection[] {
    return this.rig.raycast(raycaster, target);
  }

  /** A hit where a ray met the avatar: hair, ribbons, skirt or body (see `PendulumRig.hit`). */
  hit(intersection: Intersection, direction: Vector3, strength: number, options?: PerturbOptions): number {
    return this.rig.hit(intersection, direction, strength, options);
  }

  /** Frees the trees and colliders (the world stays). */
  dispose(): void {
    for (const c of this.colliders) c.collider.dispose();
    this.rig.dispose();
  }
}

/** The nearest node that is or holds every one of `nodes` (null: none, they are in different scenes). */
function commonAncestor(nodes: readonly Object3D[]): Object3D | null {
  if (nodes.length === 0) return null;
  const path: Object3D[] = [];
  for (let p: Object3D | null = nodes[0]!; p; p = p.parent) path.push(p);
  let best = 0;  // index in path of the deepest node holding all so far
  for (const n of nodes) {
    let k = -1;
    for (let p: Object3D | null = n; p && k < 0; p = p.parent) k = path.indexOf(p);
    if (k < 0) return null;
    if (k > best) best = k;
  }
  return path[best]!;
}

function addCollider(rig: PendulumRig, c: ColliderSpec, group: number, scope: ColliderScope): PendulaVRMCollider {
  const { node } = c;
  let shape: VRMColliderShape = c.shape;
  const position = c.offset.clone();
  const rotation = new Quaternion();
  let halfLength = 0;
  if (shape === 'capsule' || shape === 'insideCapsule') {
    const axis = _v.subVectors(c.tail, c.offset);
    halfLength = axis.length() / 2;
    if (halfLength > 0) {
      rotation.setFromUnitVectors(UP, axis.normalize());
      position.add(c.tail).multiplyScalar(0.5);
    } else shape = shape === 'capsule' ? 'sphere' : 'insideSphere';
  } else if (shape === 'plane') {
    rotation.setFromUnitVectors(UP, _v.copy(c.normal).normalize());
  }
  rig.addCollider(node, {
    shape, radius: shape === 'plane' ? 0 : c.radius, halfLength, group, scope,
    position: [position.x, position.y, position.z], rotation: [rotation.x, rotation.y, rotation.z, rotation.w],
  });
  return { ...rig.colliders[rig.colliders.length - 1]!, group };
}

/** From three-vrm's manager: its joints (both VRM versions, already read by three-vrm). */
function fromManager(manager: ThreeVRMManager, ends: Set<Object3D>): { joints: JointSpec[]; colliders: ColliderSpec[]; groups: number[][] } {
  const colliders: ColliderSpec[] = [];
  const colliderIndex = new Map<ThreeVRMCollider, number>();
  const groups: number[][] = [];
  const groupIndex = new Map<object, number>();
  const groupOf = (g: { colliders: ThreeVRMCollider[] }): number => {
    let i = groupIndex.get(g);
    if (i !== undefined) return i;
    i = groups.length;
    groupIndex.set(g, i);
    const list: number[] = [];
    for (const c of g.colliders) {
      let k = colliderIndex.get(c);
      if (k === undefined && c.parent) {
        k = colliders.length;
        colliderIndex.set(c, k);
        const s = c.shape;
        const base = s.type === 'sphere' ? 'sphere' : s.type === 'capsule' ? 'capsule' : 'plane';
        colliders.push({
          node: c.parent, shape: s.inside ? (base === 'sphere' ? 'insideSphere' : 'insideCapsule') : base,
          // (three-vrm types a shape's offset as optional: none is the node's origin)
          offset: s.offset?.clone() ?? new Vector3(), radius: s.radius ?? 0, tail: (s.tail ?? s.offset)?.clone() ?? new Vector3(), normal: (s.normal ?? new Vector3(0, 0, 1)).clone(),
        });
      }
      if (k !== undefined) list.push(k);
    }
    groups.push(list);
    return i;
  };
  for (const g of manager.colliderGroups ?? []) groupOf(g);
  const joints: JointSpec[] = [];
  const isJoint = new Set<Object3D>();
  for (const j of manager.joints) isJoint.add(j.bone);
  for (const j of manager.joints) {
    const tail = j.child ? localPoint(j.bone, j.child) : j.initialLocalChildPosition.clone();
    if (j.child && !isJoint.has(j.child)) ends.add(j.child);
    const s = j.settings;
    joints.push({
      bone: j.bone, tail, center: j.center ?? null, spring: j.bone.name,
      settings: { stiffness: s.stiffness, dragForce: s.dragForce, gravityPower: s.gravityPower, gravityDir: [s.gravityDir.x, s.gravityDir.y, s.gravityDir.z], hitRadius: s.hitRadius },
      groups: j.colliderGroups.map(groupOf),
    });
  }
  return { joints, colliders, groups };
}

/** From the JSON's data: glTF node indices to the loader's objects. */
function fromData(
  data: VRMSpringBoneData, associations: Map<Object3D, { nodes?: number }>, ends: Set<Object3D>, warnings: string[], strict: boolean,
): { joints: JointSpec[]; colliders: ColliderSpec[]; groups: number[][] } {
  const nodes: (Object3D | undefined)[] = [];
  for (const [o, a] of associations) {
    // A node with a mesh maps both its Object3D and the mesh; the node's own object is the one
    // whose parent is not associated with the same index.
    if (a && typeof a.nodes === 'number' && (nodes[a.nodes] === undefined || (o as { isBone?: boolean }).isBone)) nodes[a.nodes] = o;
  }
  const object = (i: number, path: string): Object3D | null => {
    const o = nodes[i];
    if (o) return o;
    const message = `${path}: node ${i} has no object in the loaded scene: skipped`;
    if (strict) throw new PendulaError('INVALID_ARGUMENT', `PendulaVRM: ${message}`, path, i);
    warnings.push(message);
    return null;
  };
  const colliders: ColliderSpec[] = [];
  const colliderIndex = new Map<number, number>();
  data.colliders.forEach((c, i) => {
    const node = object(c.node, `colliders[${i}].node`);
    if (!node) return;
    colliderIndex.set(i, colliders.length);
    colliders.push({
      node, shape: c.shape, radius: c.radius,
      offset: new Vector3(...c.offset), tail: new Vector3(...c.tail), normal: new Vector3(...c.normal),
    });
  });
  const groups = data.colliderGroups.map((g) => g.colliders.map((k) => colliderIndex.get(k)).filter((k): k is number => k !== undefined));
  const joints: JointSpec[] = [];
  const isJoint = new Set<number>();
  for (const s of data.springs) for (const j of s.joints) isJoint.add(j.node);
  data.springs.forEach((s, si) => {
    const center = s.center === null ? null : object(s.center, `springs[${si}].center`);
    s.joints.forEach((j, k) => {
      const bone = object(j.node, `springs[${si}].joints[${k}].node`);
      if (!bone) return;
      let tail: Vector3;
      if (j.tail !== null) {
        const t = object(j.tail, `springs[${si}].joints[${k + 1}].node`);
        if (!t) return;
        tail = localPoint(bone, t);
        if (!isJoint.has(j.tail)) ends.add(t);
      } else tail = new Vector3(...j.virtualTail!);
      if (!(tail.lengthSq() > 0)) {
        const message = `springs[${si}].joints[${k}]: the tail of '${bone.name}' is at the bone itself: skipped`;
        if (strict) throw new PendulaError('INVALID_ARGUMENT', `PendulaVRM: ${message}`, `springs[${si}].joints[${k}]`, j.node);
        warnings.push(message);
        return;
      }
      const { node: _n, tail: _t, virtualTail: _vt, ...settings } = j;
      joints.push({ bone, tail, settings, groups: s.colliderGroups, center, spring: s.name });
    });
  });
  return { joints, colliders, groups };
}

/** Where `point`'s origin is in `bone`'s frame and units (at the current pose). */
function localPoint(bone: Object3D, point: Object3D): Vector3 {
  if (point.parent === bone) return point.position.clone();
  point.getWorldPosition(_v);
  return bone.worldToLocal(_v.clone());
}

