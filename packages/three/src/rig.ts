import { Matrix4, Quaternion, Skeleton, SkinnedMesh, Triangle, Vector3 } from 'three';
import type { Bone } from 'three';
import type { Intersection, Object3D, Raycaster } from 'three';
import { PendulaError } from '@pendula/core';
import { booleanOption, checkNumbers, checkOptionsObject, checkWorld, describe, numberOption, optionError, readVector } from './validate.js';
import type { Aggregate, Collider, ColliderScope, ColliderShape, JointDef, JointParams, TreeDef, PerturbOptions, Quat, ResolvedJointParams, Tree, Vec3, World } from '@pendula/core';

/**
 * Per-bone parameters: a map from bone name, or a function of the bone and its depth (root 0).
 * "Bones" are the skeleton's bones and any plain node between two of them (glTF exporters turn
 * joints that skin nothing into `Object3D`s): each is a pendulum.
 */
export type BoneParamsOption =
  | Readonly<Record<string, JointParams>>
  | ((bone: Object3D, depth: number) => JointParams | undefined);

/** Options of {@link PendulumRig}. */
export interface PendulumRigOptions {
  /** Parameters of every bone's pendulum (see `JointParams` of `@pendula/core`). */
  defaults?: JointParams;
  /** Per-bone overrides, applied over `defaults` (and over the root's `kinematic`). */
  bones?: BoneParamsOption;
  /**
   * Which child a bone with several children takes as its bar: a map from bone name to child
   * name, or a function. @default the child with the largest subtree; on a tie, the bar points
   * at the tied children's centroid
   */
  primaryChild?: Readonly<Record<string, string>> | ((bone: Object3D, children: readonly Object3D[]) => Object3D | undefined);
  /**
   * The virtual tail of a leaf bone: a fraction of its parent's bar, continuing the line from
   * the parent to the leaf; or a function giving the tail in the bone's own frame and units.
   * @default 0.5
   */
  leafTail?: number | ((bone: Object3D) => ArrayLike<number>);
  /**
   * The bar of any bone, in its own frame and units, or undefined for the rule above
   * (`primaryChild`, `leafTail`): for bars that point somewhere the skeleton does not say, such
   * as a VRM spring bone's tail. Over `primaryChild` and `leafTail`.
   */
  tail?: (bone: Object3D) => ArrayLike<number> | undefined;
  /**
   * More objects to make pendulums of, besides the target's bones: nodes that skin nothing but
   * should swing or carry colliders (a VRM's spring bones outside the mesh's skin). The plain
   * nodes between them and the skeleton are included too, as for the skeleton's own bones.
   */
  include?: readonly Object3D[];
  /**
   * Make pendulums of these objects only (with the plain nodes between them), instead of every
   * bone of the target; `include` adds to them. The target still gives the meshes that raycasts
   * and hits use: a hit where the skin follows only bones outside the rig pushes nothing. For a
   * few swinging chains on a large skeleton (a VRM's spring bones, as three-vrm simulates them),
   * whose other bones play the animation: the rig then costs what the chains do.
   * @default every bone of the target
   */
  only?: readonly Object3D[];
  /** The root bone is pinned to the animation (root motion plays as authored). @default true */
  rootKinematic?: boolean;
  /**
   * Bones whose bar is shorter than this fraction of the skeleton's size (the diagonal of its
   * joints' bounding box) are pinned to the animation (kinematic): fingers, face bones and
   * twist helpers are too short to show a swing and turn far when their anchor moves (a 1 cm
   * bar whose anchor moves 5 cm turns by 80 degrees). A pinned bone keeps its animated local
   * rotation (`kinematic` in `'parent'` space): it rides on its parent. 0 pins none; `bones`
   * overrides win. Left out, it is 0.03, and a bar is pinned only if it is also shorter than a
   * quarter of the rig's longest bar (its root's excepted): a rig made of short bones (a rope, a
   * tail, tentacles, hair) is never pinned whole. `rig.pinnedBelow` tells the length it used.
   * @default 0.03, at most a quarter of the longest bar
   */
  pinShorterThan?: number;
  /** Son-pursuit passes of the rig's trees, in [1, 16]. @default the world's */
  iterations?: number;
  /** How the rig's parents combine their children's pulls. @default the world's */
  aggregate?: Aggregate;
  /**
   * `apply()` (and so `update()`) also updates the bones' world matrices, parents first, so that
   * they can be read before the next render. `false` leaves them to the render's
   * `scene.updateMatrixWorld()`, as `AnimationMixer` does: the render recomputes every matrix
   * anyway, so this saves about what `updateMatrixWorld` costs for the skeleton, every frame.
   * Raycasts (`raycast`, `hit`) bring the matrices they read up to date themselves.
   * @default true
   */
  updateMatrices?: boolean;
  /**
   * An object whose motion inertia does not feel (the trees' inertial frame, read from its world
   * matrix at each `capture()`): with the hips, walking does not drag hair and tails, while the
   * body's own sway still does (a VRM spring's `center`). Settable later as `rig.inertialFrame`.
   * @default null: the world
   */
  inertialFrame?: Object3D | null;
}

/** A collider on a bone (`rig.addCollider`): its shape in the bone's own frame and units. */
export interface BoneColliderOptions {
  /** @default 'sphere' */
  shape?: ColliderShape;
  /** In the bone's units (scaled as the bone is), > 0 for the inside shapes. @default 0.1 */
  radius?: number;
  /** The capsule's half length along its local Y, in the bone's units. @default 0 */
  halfLength?: number;
  /** Its centre in the bone's frame and units. @default [0, 0, 0] (the bone's origin) */
  position?: Vec3;
  /** Its rotation in the bone's frame. @default identity */
  rotation?: Quat;
  /** Its group, in [0, 31]: joints collide with the groups in their `collisionMask`. @default 0 */
  group?: number;
  /**
   * `'tree'`: it meets only the tree of its bone (a character's colliders for its own hair and
   * skirt: characters in one world do not meet each other's, and each tree's step looks only at its
   * own); `'world'`: every tree of the world whose mask holds its group. @default 'world'
   */
  scope?: ColliderScope;
}

/** A collider riding on a rig's bone, as the helper draws it. */
export interface RigCollider {
  readonly bone: Object3D;
  readonly collider: Collider;
  /** In the bone's frame and units, as given. */
  readonly shape: ColliderShape;
  readonly radius: number;
  readonly halfLength: number;
  readonly position: readonly number[];
  readonly rotation: readonly number[];
}

/**
 * The last hit of a rig (`rig.lastHit`), in world space, for the helper's arrow. One object per
 * rig, overwritten in place by every `hit()`: copy its vectors to keep them.
 */
export interface RigHit {
  /** Where the ray met the body: the intersection's point, world space. */
  readonly point: Vector3;
  /** The push's direction, world space, unit length. */
  readonly direction: Vector3;
  /** The push's size as given to `hit()`, in world units. */
  strength: number;
}

// Module-level temporaries: the per-frame paths allocate nothing.
const _m = /*@__PURE__*/ new Matrix4();
const _p = /*@__PURE__*/ new Vector3();
const _q = /*@__PURE__*/ new Quaternion();
const _s = /*@__PURE__*/ new Vector3();
const _a = /*@__PURE__*/ new Vector3();
const _b = /*@__PURE__*/ new Vector3();
const _c = /*@__PURE__*/ new Vector3();
const _bary = /*@__PURE__*/ new Vector3();
const _dir = /*@__PURE__*/ new Vector3();
const _d = /*@__PURE__*/ new Vector3();
const _w = /*@__PURE__*/ new Vector3();
const _position = [0, 0, 0];
const _rotation = [0, 0, 0, 1];
const _framePosition = [0, 0, 0];
const _frameRotation = [0, 0, 0, 1];
const _origin = [0, 0, 0] as const;
const _identity = [0, 0, 0, 1] as const;
const _displacement = [0, 0, 0];
const _hitOptions = { duration: 0, twist: 0 };

function rigError(message: string, field?: string, value?: unknown): PendulaError {
  return new PendulaError('INVALID_ARGUMENT', message, field, value);
}

const RIG_KEYS = [
  'defaults', 'bones', 'primaryChild', 'leafTail', 'rootKinematic', 'pinShorterThan', 'iterations', 'aggregate', 'updateMatrices',
  'tail', 'include', 'only', 'inertialFrame',
] as const;

/** The rig's options, checked before anything is built (the joint parameters: by the core). */
function checkRigOptions(world: World, options: PendulumRigOptions): void {
  const P = 'PendulumRig: ';
  checkWorld(world, P);
  checkOptionsObject(options, RIG_KEYS, P);
  const o = options as Record<string, unknown>;
  const objectOrFunction = (key: string, what: string): void => {
    const v = o[key];
    if (v !== undefined && typeof v !== 'function' && (v === null || typeof v !== 'object' || Array.isArray(v))) throw optionError(P, key, what, v);
  };
  if (o.defaults !== undefined && (o.defaults === null || typeof o.defaults !== 'object' || Array.isArray(o.defaults))) {
    throw optionError(P, 'defaults', 'an object of joint parameters', o.defaults);
  }
  objectOrFunction('bones', 'a map from bone name to joint parameters, or a function');
  objectOrFunction('primaryChild', 'a map from bone name to child name, or a function');
  if (typeof o.leafTail !== 'function') numberOption(o.leafTail, 0.5, P, 'leafTail', { min: 0, max: 1e3, above: true });
  if (o.tail !== undefined && typeof o.tail !== 'function') throw optionError(P, 'tail', 'a function', o.tail);
  if (o.include !== undefined && (!Array.isArray(o.include) || o.include.some((b) => b === null || typeof b !== 'object' || !(b as Object3D).isObject3D))) {
    throw optionError(P, 'include', 'an array of Object3D', o.include);
  }
  if (o.only !== undefined && (!Array.isArray(o.only) || o.only.length === 0 || o.only.some((b) => b === null || typeof b !== 'object' || !(b as Object3D).isObject3D))) {
    throw optionError(P, 'only', 'a non-empty array of Object3D', o.only);
  }
  booleanOption(o.rootKinematic, true, P, 'rootKinematic');
  numberOption(o.pinShorterThan, 0.03, P, 'pinShorterThan', { min: 0, max: 1 });
  booleanOption(o.updateMatrices, true, P, 'updateMatrices');
  checkFrame(o.inertialFrame, P);
}

/** An inertial frame: an Object3D, null or undefined. */
function checkFrame(v: unknown, P: string): void {
  if (v !== undefined && v !== null && (typeof v !== 'object' || !(v as Object3D).isObject3D)) throw optionError(P, 'inertialFrame', 'an Object3D or null', v);
}

function isBone(o: Object3D | null | undefined): o is Bone {
  return !!o && (o as Bone).isBone === true;
}

/** A joint definition's vector (an array or an {x, y, z}) times k, as an array (rescale). */
function scaled(v: Vec3 | undefined, k: number): number[] | undefined {
  if (v === undefined) return undefined;
  const a = v as ArrayLike<number> & { x?: number; y?: number; z?: number };
  return typeof a.x === 'number' ? [a.x * k, a.y! * k, a.z! * k] : [a[0]! * k, a[1]! * k, a[2]! * k];
}

/**
 * The skeleton's bones and the plain nodes on the paths between them (a glTF joint that skins
 * nothing is an Object3D, and would otherwise cut the skeleton into separate trees).
 */
function withLinks(bones: readonly Object3D[]): Object3D[] {
  const set = new Set<Object3D>(bones);
  const out = bones.slice();
  for (const b of bones) {
    const path: Object3D[] = [];
    for (let p = b.parent; p; p = p.parent) {
      if (set.has(p)) {
        for (const x of path) { set.add(x); out.push(x); }
        break;
      }
      path.push(p);
    }
  }
  return out;
}

/**
 * A `SkinnedMesh`, `Skeleton` or root `Bone` driven by Pendula: one pendulum per bone, fed by the
 * animation each frame, writing the deviated rotations back into the bones.
 *
 * ```ts
 * const rig = new PendulumRig(world, skinnedMesh, { defaults: { settlingTime: 0.6 } });
 * // each frame, after mixer.update(dt):
 * rig.update(dt);     // capture(), world.step(dt), apply()
 * ```
 * With several rigs in one world, call `capture()` on all, `world.step(dt)` once, `apply()` on all.
 *
 * Bone rotations come from the animation every frame; bone translations are the ones at
 * construction (pendulums keep their lengths), except the root's, which is read every frame
 * (root motion). Build the rig in the rest pose, with the model at its final scale (a uniform
 * scale on the model is supported; rebuild the rig if it changes).
 */
export class PendulumRig {
  /** The world the rig's trees live in. */
  readonly world: World;
  /** The skinned mesh, when the target was one (hits need it). */
  readonly mesh: SkinnedMesh | null;
  /** Bones (and the plain nodes between them) in joint order: parents first, tree after tree. */
  readonly bones: readonly Object3D[];
  /** Every SkinnedMesh bound to the rig's skeleton under the target's root (for raycasts). */
  readonly meshes: readonly SkinnedMesh[];
  /** One tree per root bone. */
  readonly trees: readonly Tree[];
  /** The last hit (world space), or null. */
  lastHit: RigHit | null = null;
  /**
   * The skeleton's size at construction: the diagonal of its joints' world bounding box, in world
   * units. Strengths are world units; `0.1 * rig.size` pushes any model by the same share of its
   * size, whatever its scale.
   */
  readonly size: number;
  /**
   * The bar length (world units, as `size`) under which bones were pinned: `pinShorterThan *
   * size`, or by default the smaller of 3% of `size` and a quarter of the longest bar below a
   * root. 0: none was pinned for its length.
   */
  readonly pinnedBelow: number;
  // Per tree: what world.addTree was given, and the world scale of its root's parent then.
  private readonly defs: TreeDef[] = [];
  private readonly baseScale: number[] = [];
  // Per collider (as `colliders`): the options addCollider was given.
  private readonly colliderOptions: BoneColliderOptions[] = [];

  private readonly roots: Object3D[] = [];
  private readonly updateMatrices: boolean;
  private frame: Object3D | null;
  private readonly firstJoint: Int32Array;  // per tree: index of its first bone in `bones`
  private readonly jointOfBone = new Map<Object3D, number>();
  // Per joint: the nearest joint at or above it that is free to move (not kinematic), or -1:
  // where a push on it goes (a pinned bone rides on its parent).
  private readonly movable: Int32Array;
  private readonly treeOfJoint: Int32Array;
  private readonly pushedAt: Int32Array;  // per joint: the hit that last pushed it (counts joints once)
  private hits = 0;
  private readonly skinWeight: Float32Array; // scratch of hit(): weight per skeleton bone
  private readonly parentWorld: (Object3D | null)[] = [];
  // What apply() last wrote into each bone (NaN: nothing): a bone still holding it was not
  // animated since, so capture() keeps its last animated rotation instead of feeding the
  // deviation back in as animation.
  private written: Float32Array = new Float32Array(0);
  // Per joint: the uniform scale that carries the bone's units into world units.
  private boneScale: Float64Array;
  private readonly parentJoint: Int32Array;  // per joint: its parent's index in `bones`, -1 for a root
  /** The colliders added with `addCollider`, in order. */
  readonly colliders: RigCollider[] = [];

  /**
   * Builds one tree of pendulums per root bone in `world`, one pendulum per bone (and per plain
   * node between two bones), from the skeleton's current pose: build it in the rest pose, at the
   * model's final scale. Until something perturbs it (a hit, or a moving root with `inertia`),
   * `update(dt)` plays the animation exactly.
   * @param world Where the trees live (`pendula.createWorld()`); several rigs may share one.
   * @param target A `SkinnedMesh` (hits and raycasts need one: every mesh skinned to its bones
   *   under the same root is raycast), its `Skeleton`, or a root `Bone` (the bones under it).
   * @param options Per-bone parameters, bars and pinning: see {@link PendulumRigOptions}.
   * @throws PendulaError `INVALID_ARGUMENT` for a target with no bones, a non-uniform scale or a
   *   malformed option; the core's errors for out-of-range joint parameters.
   */
  constructor(world: World, target: SkinnedMesh | Skeleton | Bone, options: PendulumRigOptions = {}) {
    this.world = world;
    checkRigOptions(world, options);
    this.updateMatrices = options.updateMatrices ?? true;
    this.frame = options.inertialFrame ?? null;
    if (target === null || typeof target !== 'object') {
      throw rigError(`PendulumRig: target must be a SkinnedMesh, a Skeleton or a root Bone, got ${describe(target)}`, 'target', target);
    }
    let bones: Object3D[];
    let skeleton: Skeleton | null = null;
    if ((target as SkinnedMesh).isSkinnedMesh) {
      this.mesh = target as SkinnedMesh;
      skeleton = this.mesh.skeleton;
      bones = withLinks(skeleton.bones);
    } else if (target instanceof Skeleton || Array.isArray((target as unknown as Skeleton).bones)) {
      this.mesh = null;
      skeleton = target as Skeleton;
      bones = withLinks(skeleton.bones);
    } else if (isBone(target as Object3D)) {
      this.mesh = null;
      const found: Object3D[] = [];
      (target as Bone).traverse((o) => { if (isBone(o)) found.push(o); });
      bones = withLinks(found);
    } else {
      throw rigError('PendulumRig target must be a SkinnedMesh, a Skeleton or a Bone', 'target', target);
    }
    if (options.only) bones = withLinks([...new Set(options.only)]);
    if (options.include?.length) {
      const have = new Set(bones);
      for (const b of options.include) if (!have.has(b)) { have.add(b); bones.push(b); }
      bones = withLinks(bones);
    }
    if (bones.length === 0) throw rigError('PendulumRig target has no bones', 'target', target);
    const meshes: SkinnedMesh[] = [];
    if (this.mesh) {
      let top: Object3D = this.mesh;
      while (top.parent) top = top.parent;
      // Every mesh skinned to these bones, whatever its Skeleton object (SkeletonUtils.clone gives
      // each mesh of a model its own, over the same bones: the head and legs of a cloned character).
      const mine = new Set<Object3D>(skeleton?.bones ?? []);
      top.traverse((o) => {
        const m = o as SkinnedMesh;
        if (m.isSkinnedMesh && (m.skeleton === skeleton || m.skeleton.bones.some((b) => mine.has(b)))) meshes.push(m);
      });
    }
    this.meshes = meshes;

    // Trees: one per root (a bone whose parent is not one of the rig's bones), parents first.
    const inRig = new Set(bones);
    const children = new Map<Object3D, Object3D[]>();
    for (const b of bones) children.set(b, b.children.filter((c) => inRig.has(c)));
    const size = new Map<Object3D, number>();
    const subtree = (b: Object3D): number => {
      let n = 1;
      for (const c of children.get(b)!) n += subtree(c);
      size.set(b, n);
      return n;
    };
    const ordered: Object3D[] = [];
    const first: number[] = [];
    for (const b of bones) {
      if (b.parent && inRig.has(b.parent)) continue;
      subtree(b);
      this.roots.push(b);
      first.push(ordered.length);
      const stack = [b];
      while (stack.length) {
        const x = stack.pop()!;
        ordered.push(x);
        const cs = children.get(x)!;
        for (let i = cs.length - 1; i >= 0; i--) stack.push(cs[i]!);
      }
    }
    this.bones = ordered;
    this.firstJoint = Int32Array.from(first);
    ordered.forEach((b, i) => this.jointOfBone.set(b, i));

    // The uniform scale that bone units carry into world units: the root's parent's world scale
    // times the bones' own scales down the chain.
    const scaleOf = new Map<Object3D, number>();
    const depthOf = new Map<Object3D, number>();
    const uniform = (s: Vector3, what: string): number => {
      if (Math.abs(s.x - s.y) > 1e-4 * Math.abs(s.x) || Math.abs(s.x - s.z) > 1e-4 * Math.abs(s.x)) {
        throw rigError(`PendulumRig needs a uniform scale, but ${what} has scale (${s.x}, ${s.y}, ${s.z})`, 'scale', s.toArray());
      }
      return s.x;
    };
    // The skeleton's size, for pinShorterThan: the diagonal of its joints' world bounding box.
    const lo = new Vector3(Infinity, Infinity, Infinity), hi = new Vector3(-Infinity, -Infinity, -Infinity);
    for (const b of ordered) {
      b.updateWorldMatrix(true, false);
      _p.setFromMatrixPosition(b.matrixWorld);
      lo.min(_p);
      hi.max(_p);
    }
    this.size = hi.distanceTo(lo);
    // Every bone's bar first (a leaf's virtual tail is a share of its parent's bar), in world
    // units, then which are pinned.
    const bases: number[] = [];
    const tails: number[][] = [];
    const bars = new Float64Array(ordered.length);
    for (let t = 0; t < this.roots.length; t++) {
      const root = this.roots[t]!;
      const parent = root.parent;
      let base = 1;
      if (parent) {
        parent.updateWorldMatrix(true, false);
        parent.matrixWorld.decompose(_p, _q, _s);
        base = uniform(_s, `the parent '${parent.name || parent.type}' of root bone '${root.name}'`);
      }
      bases.push(base);
      const end = t + 1 < first.length ? first[t + 1]! : ordered.length;
      for (let i = first[t]!; i < end; i++) {
        const b = ordered[i]!;
        const pb = b.parent && inRig.has(b.parent) ? b.parent : null;
        const s = (pb ? scaleOf.get(pb)! : base) * uniform(b.scale, `bone '${b.name}'`);
        scaleOf.set(b, s);
        depthOf.set(b, pb ? depthOf.get(pb)! + 1 : 0);
        const tail = this.tailOf(b, children.get(b)!, size, s, pb ? bars[this.jointOfBone.get(pb)!]! : 0, options);
        tails.push(tail);
        bars[i] = Math.hypot(tail[0]!, tail[1]!, tail[2]!);
      }
    }
    // By default a bar under 3% of the skeleton's size is pinned only if it is also under a
    // quarter of the rig's longest bar below a root, so that a rig made of short bones (a rope, a
    // tail, a tentacle, hair) is never pinned whole.
    let longest = 0;
    for (let i = 0; i < ordered.length; i++) {
      const b = ordered[i]!;
      if (b.parent && inRig.has(b.parent) && bars[i]! > longest) longest = bars[i]!;
    }
    this.pinnedBelow = options.pinShorterThan !== undefined ? options.pinShorterThan * this.size : Math.min(0.03 * this.size, 0.25 * longest);
    const pinBelow = this.pinnedBelow;
    const trees: Tree[] = [];
    try {
      for (let t = 0; t < this.roots.length; t++) {
        this.parentWorld.push(this.roots[t]!.parent);
        const base = bases[t]!;
        const end = t + 1 < first.length ? first[t + 1]! : ordered.length;
        const joints: JointDef[] = [];
        for (let i = first[t]!; i < end; i++) {
          const b = ordered[i]!;
          const pb = b.parent && inRig.has(b.parent) ? b.parent : null;
          const parentScale = pb ? scaleOf.get(pb)! : base;
          const depth = depthOf.get(b)!;
          const tail = tails[i]!;
          const bar = bars[i]!;
          // The rest pose is the cone of an anatomical limit (limitSwing): its local rotation now.
        const params: JointParams = { limitRest: [b.quaternion.x, b.quaternion.y, b.quaternion.z, b.quaternion.w], ...options.defaults };
          if (!pb) params.kinematic = options.rootKinematic ?? true;
          else if (bar < pinBelow) {
            params.kinematic = true;         // pinned to its animated local rotation:
            params.targetSpace = 'parent';  // it rides on its (deviated) parent
          }
          const own = typeof options.bones === 'function' ? options.bones(b, depth) : options.bones?.[b.name];
          if (own !== undefined && (own === null || typeof own !== 'object' || Array.isArray(own))) {
            throw rigError(`PendulumRig: bones must give an object of joint parameters or undefined for bone '${b.name}', got ${describe(own)}`, 'bones', own);
          }
          if (own) Object.assign(params, own);
          joints.push({
            ...params,
            parent: pb ? this.jointOfBone.get(pb)! - first[t]! : -1,
            offset: pb ? [b.position.x * parentScale, b.position.y * parentScale, b.position.z * parentScale] : [0, 0, 0],
            tail,
          });
        }
        const def: TreeDef = {
          joints,
          ...(options.iterations !== undefined ? { iterations: options.iterations } : {}),
          ...(options.aggregate !== undefined ? { aggregate: options.aggregate } : {}),
        };
        const tree = world.addTree(def);
        trees.push(tree);
        this.defs.push(def);
        this.baseScale.push(base);
      }
    } catch (e) {
      for (const tree of trees) tree.dispose();  // all or nothing: no tree of a refused rig stays in the world
      throw e;
    }
    this.trees = trees;

    const skinBones = skeleton ? skeleton.bones : [];
    this.skinWeight = new Float32Array(Math.max(skinBones.length, ...this.meshes.map((m) => m.skeleton.bones.length)));
    this.written = new Float32Array(4 * ordered.length).fill(Number.NaN);
    this.boneScale = Float64Array.from(ordered, (b) => scaleOf.get(b) ?? 1);
    this.parentJoint = Int32Array.from(ordered, (b) => (b.parent && inRig.has(b.parent) ? this.jointOfBone.get(b.parent)! : -1));
    this.treeOfJoint = new Int32Array(ordered.length);
    for (let t = 0; t < trees.length; t++) this.treeOfJoint.fill(t, first[t]!, t + 1 < first.length ? first[t + 1]! : ordered.length);
    this.movable = new Int32Array(ordered.length);
    this.pushedAt = new Int32Array(ordered.length);
    this.findMovable();
    this.capture();
  }

  /** `movable` from the joints' `kinematic` flags (parents come first). */
  private findMovable(): void {
    for (let t = 0; t < this.trees.length; t++) {
      const tree = this.trees[t]!, from = this.firstJoint[t]!;
      for (let j = 0; j < tree.jointCount; j++) {
        const parent = this.bones[from + j]!.parent;
        const p = j === 0 || !parent ? -1 : this.jointOfBone.get(parent)!;
        this.movable[from + j] = tree.getJointParams(j).kinematic ? (p < 0 ? -1 : this.movable[p]!) : from + j;
      }
    }
  }

  /** The bar of bone b, in world units in its own frame. */
  private tailOf(
    b: Object3D, cs: readonly Object3D[], size: Map<Object3D, number>, scale: number, parentBar: number, options: PendulumRigOptions,
  ): number[] {
    if (options.tail) {
      const t = options.tail(b);
      if (t !== undefined) {
        checkNumbers(t, 3, 'PendulumRig: ', `tail('${b.name}')`, true);
        return [t[0]! * scale, t[1]! * scale, t[2]! * scale];
      }
    }
    let primary: Object3D | undefined;
    const choice = options.primaryChild;
    if (typeof choice === 'function') {
      primary = choice(b, cs);
      if (primary !== undefined && !cs.includes(primary)) {
        throw rigError(`PendulumRig: primaryChild must return one of the children of bone '${b.name}' or undefined, got ${describe(primary)}`, 'primaryChild', primary);
      }
    } else if (choice && choice[b.name] !== undefined) primary = cs.find((c) => c.name === choice[b.name]);
    if (primary === undefined && cs.length) {
      // The child with the largest subtree; on a tie (two ears, five fingers) the bar points at
      // the tied children's centroid, so that it leans to no side.
      const most = Math.max(...cs.map((c) => size.get(c)!));
      const tied = cs.filter((c) => size.get(c) === most);
      if (tied.length === 1) primary = tied[0];
      else {
        _dir.set(0, 0, 0);
        let reach = 0;
        for (const c of tied) { _dir.add(c.position); reach += c.position.length(); }
        _dir.divideScalar(tied.length);
        if (_dir.length() > 0.1 * (reach / tied.length)) return [_dir.x * scale, _dir.y * scale, _dir.z * scale];
        // Tied children all round the bone (their centroid near it): a bar like a leaf's.
      }
    }
    // (A child at the bone itself, or within the core's shortest bar, 1e-6 m: a leaf's bar.)
    if (primary && primary.position.length() * Math.abs(scale) >= 1e-6) {
      return [primary.position.x * scale, primary.position.y * scale, primary.position.z * scale];
    }
    if (typeof options.leafTail === 'function') {
      const t = options.leafTail(b);
      checkNumbers(t, 3, 'PendulumRig: ', `leafTail('${b.name}')`, true);
      return [t[0]! * scale, t[1]! * scale, t[2]! * scale];
    }
    // Continue the line from the parent to this bone, in this bone's frame.
    const fraction = options.leafTail ?? 0.5;
    const length = parentBar > 0 ? fraction * parentBar : 0.1 * Math.abs(scale);
    _dir.copy(b.position);
    if (_dir.lengthSq() === 0) _dir.set(0, 1, 0);
    _dir.applyQuaternion(_q.copy(b.quaternion).invert()).normalize().multiplyScalar(length);
    return [_dir.x, _dir.y, _dir.z];
  }

  /** Tree t's root transform now (from its root bone's parent), into `_position`, `_rotation`. */
  private rootTransform(t: number): void {
    const root = this.roots[t]!;
    const parent = this.parentWorld[t]!;
    if (parent) {
      parent.updateWorldMatrix(true, false);
      _m.copy(parent.matrixWorld);
      _m.decompose(_p, _q, _s);
      _p.copy(root.position).applyMatrix4(_m);
    } else {
      _p.copy(root.position);
      _q.identity();
    }
    _position[0] = _p.x; _position[1] = _p.y; _position[2] = _p.z;
    _rotation[0] = _q.x; _rotation[1] = _q.y; _rotation[2] = _q.z; _rotation[3] = _q.w;
  }

  /**
   * The object whose motion inertia does not feel (see the option), or null: the world. Setting it
   * changes nothing until the object moves.
   */
  get inertialFrame(): Object3D | null { return this.frame; }
  set inertialFrame(frame: Object3D | null) {
    checkFrame(frame, 'PendulumRig: ');
    this.frame = frame ?? null;
    if (!this.frame) for (const tree of this.trees) tree.setInertialFrame(_origin, _identity, true);  // the world again
    else this.placeFrame(true);
  }

  /** The trees' inertial frame where the object is now; `teleport`: with no motion felt. */
  private placeFrame(teleport: boolean): void {
    const frame = this.frame;
    if (!frame) return;
    frame.updateWorldMatrix(true, false);
    frame.matrixWorld.decompose(_p, _q, _s);
    _framePosition[0] = _p.x; _framePosition[1] = _p.y; _framePosition[2] = _p.z;
    _frameRotation[0] = _q.x; _frameRotation[1] = _q.y; _frameRotation[2] = _q.z; _frameRotation[3] = _q.w;
    for (const tree of this.trees) tree.setInertialFrame(_framePosition, _frameRotation, teleport);
  }

  /**
   * Copies the animated local rotations and translations (a hips' bob below the skeleton's root),
   * each root's transform and the inertial frame into the world.
   */
  capture(): void {
    const bones = this.bones;
    const parentJoint = this.parentJoint, scale = this.boneScale;
    this.placeFrame(false);
    for (let t = 0; t < this.trees.length; t++) {
      const tree = this.trees[t]!;
      this.rootTransform(t);
      tree.setRootTransform(_position, _rotation);
      const local = tree.localRotations, offsets = tree.localOffsets;
      const from = this.firstJoint[t]!;
      const n = tree.jointCount;
      const w = this.written;
      for (let j = 0; j < n; j++) {
        const bone = bones[from + j]!;
        const q = bone.quaternion;
        const k = 4 * (from + j);
        if (q.x !== w[k] || q.y !== w[k + 1] || q.z !== w[k + 2] || q.w !== w[k + 3]) {
          local[4 * j] = q.x; local[4 * j + 1] = q.y; local[4 * j + 2] = q.z; local[4 * j + 3] = q.w;
          w[k] = Number.NaN;  // the bone holds the animation's rotation now
        }
        const p = parentJoint[from + j]!;
        if (p < 0) continue;  // (a root's position is in its transform)
        // The offset as the tree was made with it (the bone's position in its parent's world units).
        const s = scale[p]!, o = 3 * j, x = bone.position;
        offsets[o] = x.x * s; offsets[o + 1] = x.y * s; offsets[o + 2] = x.z * s;
      }
    }
  }

  /**
   * Writes the deviated local rotations into `bone.quaternion` and updates the bones' world
   * matrices (parents first), which skinning and raycasts read (unless `updateMatrices` is false).
   */
  apply(): void {
    const bones = this.bones;
    for (let t = 0; t < this.trees.length; t++) {
      const tree = this.trees[t]!;
      const out = tree.outputRotations, local = tree.localRotations;
      const from = this.firstJoint[t]!;
      const n = tree.jointCount;
      for (let j = 0; j < n; j++) {
        const k = 4 * j;
        // An undeviated joint outputs its input verbatim: leave the animation's own (double)
        // quaternion untouched, so that the bone plays the animation exactly.
        const wk = 4 * (from + j);
        if (out[k] === local[k] && out[k + 1] === local[k + 1] && out[k + 2] === local[k + 2] && out[k + 3] === local[k + 3]) {
          if (this.written[wk] === this.written[wk]) {
            // Deviated last frame, not now, and not animated since: restore the animated rotation.
            bones[from + j]!.quaternion.fromArray(local, k);
            this.written[wk] = Number.NaN;
          }
          continue;
        }
        bones[from + j]!.quaternion.fromArray(out, k);
        this.written[wk] = out[k]!; this.written[wk + 1] = out[k + 1]!;
        this.written[wk + 2] = out[k + 2]!; this.written[wk + 3] = out[k + 3]!;
      }
      if (!this.updateMatrices) continue;
      for (let j = 0; j < n; j++) {
        const b = bones[from + j]!;
        b.updateMatrix();
        const p = b.parent;
        if (p) b.matrixWorld.multiplyMatrices(p.matrixWorld, b.matrix);
        else b.matrixWorld.copy(b.matrix);
        b.matrixWorldNeedsUpdate = false;
      }
    }
  }

  /**
   * `capture()`, `world.step(dt)`, `apply()`: the whole frame of a rig alone in its world. dt is
   * what a game clock gives: 0 keeps the last outputs, a long frame is clamped to the world's
   * `maxDelta` (0.1 s by default).
   */
  update(dt: number): void {
    this.capture();
    this.world.step(dt);
    this.apply();
  }

  /**
   * Call after moving the character somewhere without motion in between (a respawn, a cut, a
   * seamless level shift): the trees follow their roots there with no reaction. Reactions under
   * way go on from the new place; `reset()` ends them too.
   */
  teleport(): void {
    for (let t = 0; t < this.trees.length; t++) {
      this.rootTransform(t);
      this.trees[t]!.teleport(_position, _rotation);
    }
    this.placeFrame(true);  // (the inertial frame moved with the model: not felt either)
  }

  /**
   * After a change of the model's scale (a uniform scale on the model, or on any node above the
   * rig's roots): rebuilds the trees at the new scale and puts them there with no reaction: the
   * whole model as it was, scaled. Bars, offsets, the joints' `collisionRadius` and `gravity` (so
   * that each rests at the same angle on its longer bar) and the colliders' sizes and offsets
   * follow the scale; settling times and damping stay (the model moves as before, bigger), unless
   * `params(bone, ratio)` gives new parameters for a joint. The swings under way go on (each joint
   * keeps its errors, rates and twist; pushes under way and coupling 'tree''s driven parts are
   * dropped). Then call `teleport()` if the model also moved (PendulaVRM's `teleport()` does both).
   *
   * `rig.trees` and each `rig.colliders[i].collider` are new objects afterwards (the old ones are
   * disposed). Nothing changes when the scale did not (returns 1).
   * @returns The ratio of the new scale to the old one (of the first tree that changed).
   * @throws PendulaError `INVALID_ARGUMENT` (field `scale`) for a non-uniform, zero or non-finite
   *   scale, (field `params`) for a `params` that gives something else than an object; the core's
   *   errors for out-of-range parameters. On an error nothing changes.
   */
  rescale(params?: (bone: Object3D, ratio: number) => JointParams | undefined): number {
    if (params !== undefined && typeof params !== 'function') throw rigError(`rescale: params must be a function or undefined, got ${describe(params)}`, 'params', params);
    const ratios: number[] = [];
    let first = 1;
    for (let t = 0; t < this.trees.length; t++) {
      const parent = this.parentWorld[t];
      let scale = 1;
      if (parent) {
        parent.updateWorldMatrix(true, false);
        parent.matrixWorld.decompose(_p, _q, _s);
        const det = parent.matrixWorld.determinant();  // (decompose gives a singular matrix scale 1)
        if (!(det !== 0 && Number.isFinite(det)) || !(Number.isFinite(_s.x) && Number.isFinite(_s.y) && Number.isFinite(_s.z)) || _s.x === 0 ||
            Math.abs(_s.x - _s.y) > 1e-4 * Math.abs(_s.x) || Math.abs(_s.x - _s.z) > 1e-4 * Math.abs(_s.x)) {
          throw rigError(`rescale: PendulumRig needs a uniform, finite, nonzero scale, but '${parent.name || parent.type}' (the parent of root bone '${this.roots[t]!.name}') has world scale (${_s.x}, ${_s.y}, ${_s.z})`, 'scale', _s.toArray());
        }
        scale = _s.x;
      }
      const k = scale / this.baseScale[t]!;
      ratios.push(k);
      if (first === 1 && k !== 1) first = k;
    }
    if (ratios.every((k) => k === 1)) return 1;
    // New trees first (all or nothing), then the old ones go.
    const made: { t: number; tree: Tree; def: TreeDef }[] = [];
    try {
      for (let t = 0; t < this.trees.length; t++) {
        const k = ratios[t]!;
        if (k === 1) continue;
        const from = this.firstJoint[t]!;
        const joints = this.defs[t]!.joints.map((d, j): JointDef => {
          const out: JointDef = { ...d, offset: scaled(d.offset, k), tail: scaled(d.tail, k)! };
          if (typeof d.collisionRadius === 'number') out.collisionRadius = d.collisionRadius * Math.abs(k);
          if (d.gravity !== undefined) out.gravity = scaled(d.gravity, Math.abs(k))!;  // (the same rest angle on the longer bar)
          const own = params?.(this.bones[from + j]!, k);
          if (own !== undefined && (own === null || typeof own !== 'object' || Array.isArray(own))) {
            throw rigError(`rescale: params must give an object of joint parameters or undefined for bone '${this.bones[from + j]!.name}', got ${describe(own)}`, 'params', own);
          }
          return own ? { ...out, ...own } : out;
        });
        const def: TreeDef = { ...this.defs[t]!, joints };
        made.push({ t, tree: this.world.addTree(def), def });
      }
    } catch (e) {
      for (const m of made) m.tree.dispose();
      throw e;
    }
    const trees = this.trees as Tree[];
    for (const { t, tree, def } of made) {
      const old = trees[t]!;
      tree.localRotations.set(old.localRotations);
      tree.errors.set(old.errors);
      tree.rates.set(old.rates);
      tree.twists.set(old.twists);
      const k = ratios[t]!;
      const from = this.firstJoint[t]!, end = from + old.jointCount;
      for (let j = from; j < end; j++) this.boneScale[j] = this.boneScale[j]! * k;
      this.baseScale[t] = this.baseScale[t]! * k;
      this.defs[t] = def;
      old.dispose();  // (and the colliders riding on it)
      trees[t] = tree;
      this.rootTransform(t);
      tree.teleport(_position, _rotation);  // posed from its errors at the new scale: no reaction
    }
    // The colliders that rode on the old trees, again on the new ones at the new scale.
    const colliders = this.colliders;
    for (let i = 0; i < colliders.length; i++) {
      const c = colliders[i]!;
      if (!c.collider.disposed) continue;
      const j = this.jointOfBone.get(c.bone)!;
      const collider = this.makeCollider(j, this.colliderOptions[i]!, c.radius, c.halfLength, c.position as number[], c.rotation as number[]);
      colliders[i] = { ...c, collider };
    }
    (this as { size: number }).size = this.size * Math.abs(first);
    (this as { pinnedBelow: number }).pinnedBelow = this.pinnedBelow * Math.abs(first);
    return first;
  }

  /**
   * Ends every reaction at once and puts the bones back on the animation: errors, pushes and
   * twists under way are dropped (each tree's `reset()`), and the next frame does not react to
   * the jump from the last pose to the new one (a teleport, a new clip). Reads the bones' current
   * (animated) rotations and their parents' transforms, as `capture()` does.
   */
  reset(): void {
    this.capture();
    for (const tree of this.trees) tree.reset();
    this.apply();
    this.lastHit = null;
  }

  /** Seconds until every tree of the rig settles (the largest `tree.settleTime()`), 0 when settled. */
  settleTime(): number {
    let most = 0;
    for (const tree of this.trees) most = Math.max(most, tree.settleTime());
    return most;
  }

  /** True when every tree of the rig is settled (`settleTime()` is 0). */
  isSettled(): boolean {
    for (const tree of this.trees) if (!tree.isSettled()) return false;
    return true;
  }

  /** True while every tree sleeps: the bones play the animation and a step costs them nothing. */
  get sleeping(): boolean {
    for (const tree of this.trees) if (!tree.sleeping) return false;
    return true;
  }

  /** The parameters of `bone`'s pendulum. */
  getBoneParams(bone: Object3D): ResolvedJointParams {
    const { tree, joint } = this.boneJoint(bone, 'getBoneParams: ');
    return tree.getJointParams(joint);
  }

  /**
   * Changes some parameters of `bone`'s pendulum from the next step on, as `tree.setJointParams`
   * does (the pose does not jump; on an invalid value nothing changes). Pinning a bone
   * (`kinematic: true`) or freeing it also changes where pushes on its children go.
   */
  setBoneParams(bone: Object3D, params: JointParams): void {
    const { tree, joint } = this.boneJoint(bone, 'setBoneParams: ');
    tree.setJointParams(joint, params);
    if (params !== null && typeof params === 'object' && 'kinematic' in params) this.findMovable();
  }

  private boneJoint(bone: Object3D, P: string): { tree: Tree; joint: number } {
    if (bone === null || typeof bone !== 'object') throw rigError(`${P}bone must be a bone of this rig, got ${describe(bone)}`, 'bone', bone);
    const found = this.treeJointOf(bone);
    if (!found) throw rigError(`${P}bone '${bone.name}' is not part of this rig`, 'bone', bone.name);
    return found;
  }

  /**
   * A collider riding on `bone`'s pendulum: it moves with the bone's output, so a reacting arm
   * pushes hair. Shape, size and position are in the bone's own frame and units (scaled as the
   * bone is). It never collides with that bone or its ancestors; give it a group and the joints
   * that should meet it a `collisionMask` (and `collisionRadius`) through `defaults` or `bones`.
   * Disposed with the rig's trees.
   */
  addCollider(bone: Object3D, options: BoneColliderOptions = {}): Collider {
    const P = 'addCollider: ';
    if (bone === null || typeof bone !== 'object') throw rigError(`${P}bone must be a bone of this rig, got ${describe(bone)}`, 'bone', bone);
    const j = this.jointOfBone.get(bone);
    if (j === undefined) throw rigError(`${P}bone '${bone.name}' is not part of this rig`, 'bone', bone.name);
    checkOptionsObject(options, ['shape', 'radius', 'halfLength', 'position', 'rotation', 'group', 'scope'], P);
    const radius = numberOption(options.radius, 0.1, P, 'radius');
    const halfLength = numberOption(options.halfLength, 0, P, 'halfLength');
    const position = readVector(options.position ?? [0, 0, 0], 3, [0, 0, 0], P, 'position');
    const rotation = readVector(options.rotation ?? [0, 0, 0, 1], 4, [0, 0, 0, 1], P, 'rotation');
    const collider = this.makeCollider(j, options, radius, halfLength, position, rotation);
    this.colliders.push({
      bone, collider, shape: collider.shape, radius, halfLength,
      position, rotation,
    });
    this.colliderOptions.push({ ...options });
    return collider;
  }

  private makeCollider(j: number, options: BoneColliderOptions, radius: number, halfLength: number, position: number[], rotation: number[]): Collider {
    const scale = Math.abs(this.boneScale[j]!);
    let t = this.firstJoint.length - 1;
    while (this.firstJoint[t]! > j) t--;
    return this.world.addCollider({
      ...(options.shape !== undefined ? { shape: options.shape } : {}),
      ...(options.group !== undefined ? { group: options.group } : {}),
      ...(options.scope !== undefined ? { scope: options.scope } : {}),
      radius: radius * scale,
      halfLength: halfLength * scale,
      position: [position[0]! * scale, position[1]! * scale, position[2]! * scale],
      rotation,
      tree: this.trees[t]!,
      joint: j - this.firstJoint[t]!,
    });
  }

  /**
   * The tree and joint of a bone's pendulum, or null: what `tree.errors`, `tree.settleTime(joint)`
   * and `tree.getJointParams(joint)` take.
   */
  treeJointOf(bone: Object3D): { tree: Tree; joint: number } | null {
    const j = this.jointOfBone.get(bone);
    if (j === undefined) return null;
    const t = this.treeOfJoint[j]!;
    return { tree: this.trees[t]!, joint: j - this.firstJoint[t]! };
  }

  /** The index of a bone in `bones` (a rig-wide joint number, not a tree's joint), or -1. */
  jointOf(bone: Object3D): number {
    return this.jointOfBone.get(bone) ?? -1;
  }

  /**
   * Pushes the mass point of `bone`'s pendulum by `displacement` (world units; see `size`).
   * A pinned bone (kinematic: the root, bones shorter than `pinShorterThan`) cannot turn, so
   * the push goes to the nearest free bone above it, turned so that the pinned bone's mass point
   * moves by the push (its part across that bone's reach), and twisted by its moment about the
   * bar. Returns the number of pendulums pushed: 1, or 0 when no bone above can move.
   */
  hitBone(bone: Object3D, displacement: Vec3, options?: PerturbOptions): number {
    if (bone === null || typeof bone !== 'object') throw rigError(`bone must be a bone of this rig, got ${describe(bone)}`, 'bone', bone);
    const j = this.jointOfBone.get(bone);
    if (j === undefined) throw rigError(`bone '${bone.name}' is not part of this rig`, 'bone', bone.name);
    readVector(displacement, 3, _displacement, '', 'displacement');
    checkPushes(_displacement, options);
    const t = this.treeOfJoint[j]!, tree = this.trees[t]!, k = j - this.firstJoint[t]!;
    const tails = tree.tailPositions;
    _c.set(tails[3 * k]!, tails[3 * k + 1]!, tails[3 * k + 2]!);  // the pushed point: its mass point
    this.hits++;
    return this.push(j, _c, options?.duration ?? 0, options?.twist ?? 0) ? 1 : 0;
  }

  /**
   * Pushes joint j by `_displacement`, applied at `point` (world). A free joint takes it on its
   * mass point, plus `twist` and, for a point off its axis, the push's moment about it; a pinned
   * one passes it to `movable[j]`, turned by the rotation that moves `point` by the push.
   * Returns whether a joint was pushed for the first time in this hit (`hits`).
   */
  private push(j: number, point: Vector3, duration: number, twist: number): boolean {
    const a = this.movable[j]!;
    if (a < 0) return false;
    const t = this.treeOfJoint[a]!, tree = this.trees[t]!, k = a - this.firstJoint[t]!;
    const ja = tree.jointPositions, tb = tree.tailPositions;
    _a.set(tb[3 * k]! - ja[3 * k]!, tb[3 * k + 1]! - ja[3 * k + 1]!, tb[3 * k + 2]! - ja[3 * k + 2]!);  // the bar
    const bar = _a.length();
    _a.divideScalar(bar);  // its axis
    _b.copy(point).sub(_p.set(ja[3 * k]!, ja[3 * k + 1]!, ja[3 * k + 2]!));  // the point from the anchor
    _d.set(_displacement[0]!, _displacement[1]!, _displacement[2]!);
    if (a !== j) {
      // The rotation w = r x d / |r|^2 moves the point r by d's part across r; the free bar
      // turns with it (its mass point moves by w x bar) and twists by w's part along its axis.
      const r2 = _b.lengthSq();
      if (!(r2 > 1e-12)) return false;
      _w.crossVectors(_b, _d).divideScalar(r2);
      const angle = _w.length();
      if (angle > Math.PI / 2) _w.multiplyScalar(Math.PI / 2 / angle);  // (a push beyond the reach turns it by at most 90 degrees)
      twist += _w.dot(_a);
      _d.crossVectors(_w, _a).multiplyScalar(bar);
    } else {
      // An off-axis push also twists the bone: its moment about the bar's axis over the point's
      // distance from it (a tangential push of d at radius r turns it by d / r).
      _b.addScaledVector(_a, -_b.dot(_a));
      const r2 = _b.lengthSq();
      if (r2 > 1e-12) twist += _b.cross(_d).dot(_a) / r2;
    }
    _hitDisplacement[0] = _d.x; _hitDisplacement[1] = _d.y; _hitDisplacement[2] = _d.z;
    _hitOptions.duration = duration;
    _hitOptions.twist = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, twist));
    tree.perturb(k, _hitDisplacement, _hitOptions);
    const first = this.pushedAt[a] !== this.hits;
    this.pushedAt[a] = this.hits;
    return first;
  }

  /**
   * The bones that skin a point of the mesh surface, with their weights (summing to 1): the skin
   * weights of the hit face's three vertices, blended by the point's barycentric coordinates
   * on the skinned (animated) triangle. Fills and returns `bones` and `weights` (reused arrays).
   */
  skinningAt(intersection: Intersection, bones: Bone[] = [], weights: number[] = []): { bones: Bone[]; weights: number[] } {
    const mesh = this.mesh;
    if (!mesh) throw rigError('this rig has no SkinnedMesh: use hitBone()', 'target');
    const object = intersection.object as SkinnedMesh;
    if (object !== mesh && !this.meshes.includes(object)) {
      throw rigError('the intersection is not with a mesh skinned by this rig', 'intersection.object', object.name);
    }
    const face = intersection.face;
    if (!face) throw rigError('the intersection has no face (raycast a mesh, not points or lines)', 'intersection.face');
    const geometry = object.geometry;
    const skinIndex = geometry.getAttribute('skinIndex');
    const skinWeight = geometry.getAttribute('skinWeight');
    if (!skinIndex || !skinWeight) throw rigError('the mesh has no skinIndex/skinWeight attributes', 'intersection.object');
    const bary = (intersection as { barycoord?: Vector3 }).barycoord;
    if (bary) {
      _bary.copy(bary);
    } else {
      object.getVertexPosition(face.a, _a);
      object.getVertexPosition(face.b, _b);
      object.getVertexPosition(face.c, _c);
      object.worldToLocal(_p.copy(intersection.point));
      Triangle.getBarycoord(_p, _a, _b, _c, _bary);
    }
    const acc = this.skinWeight;
    acc.fill(0);
    const vertices = [face.a, face.b, face.c];
    const w3 = [_bary.x, _bary.y, _bary.z];
    let total = 0;
    for (let v = 0; v < 3; v++) {
      for (let k = 0; k < skinIndex.itemSize; k++) {
        const w = skinWeight.getComponent(vertices[v]!, k) * Math.max(0, w3[v]!);
        if (w <= 0) continue;
        acc[skinIndex.getComponent(vertices[v]!, k)] += w;
        total += w;
      }
    }
    bones.length = 0;
    weights.length = 0;
    // By the hit mesh's own skeleton: another mesh of the model may list the bones in another order.
    const skin = object.skeleton.bones;
    for (let k = 0; k < skin.length; k++) {
      if (acc[k]! <= 0 || !this.jointOfBone.has(skin[k]!)) continue;
      bones.push(skin[k]!);
      weights.push(acc[k]! / total);
    }
    return { bones, weights };
  }

  /**
   * A hit where a ray met the body: every bone that skins the point is pushed along `direction`
   * by `strength` (world units: `0.1 * rig.size` is a tenth of the model's size at any scale)
   * times its skin weight there, and twisted by the push's moment about its bar. The share of a
   * pinned bone goes to the nearest free bone above it, as in `hitBone`. `options.duration`
   * spreads the push; `options.twist` (rad) adds a twist, shared by the same weights. Returns the
   * number of pendulums pushed (0 when only pinned bones with no free bone above skin the point).
   */
  hit(intersection: Intersection, direction: Vector3, strength: number, options?: PerturbOptions): number {
    if (typeof strength !== 'number' || !(strength >= 0) || !Number.isFinite(strength)) {
      throw rigError(`strength must be a finite number >= 0, got ${describe(strength)}`, 'strength', strength);
    }
    if (strength > 1e6) throw new PendulaError('OUT_OF_RANGE', `strength must be at most 1000000 m, got ${strength}`, 'strength', strength);
    if (intersection === null || typeof intersection !== 'object' || !(intersection.point as Vector3 | undefined)?.isVector3) {
      throw rigError(`intersection must be a raycast Intersection (with a point), got ${describe(intersection)}`, 'intersection', intersection);
    }
    if (direction === null || typeof direction !== 'object' || !direction.isVector3) {
      throw rigError(`direction must be a Vector3, got ${describe(direction)}`, 'direction', direction);
    }
    if (direction.lengthSq() === 0 || !Number.isFinite(direction.lengthSq())) {
      throw rigError(`direction must be a finite non-zero vector, got (${direction.x}, ${direction.y}, ${direction.z})`, 'direction', direction.toArray());
    }
    _dir.copy(direction).normalize();
    _displacement[0] = _dir.x * strength; _displacement[1] = _dir.y * strength; _displacement[2] = _dir.z * strength;
    checkPushes(_displacement, options);
    const { bones, weights } = this.skinningAt(intersection, _hitBones, _hitWeights);
    const duration = options?.duration ?? 0, twist = options?.twist ?? 0;
    this.hits++;
    let pushed = 0;
    for (let i = 0; i < bones.length; i++) {
      const share = strength * weights[i]!;
      _displacement[0] = _dir.x * share; _displacement[1] = _dir.y * share; _displacement[2] = _dir.z * share;
      if (this.push(this.jointOfBone.get(bones[i]!)!, intersection.point, duration, twist * weights[i]!)) pushed++;
    }
    if (this.lastHit) {
      this.lastHit.point.copy(intersection.point);
      this.lastHit.direction.copy(_dir);
      this.lastHit.strength = strength;
    } else {
      this.lastHit = { point: intersection.point.clone(), direction: _dir.clone(), strength };
    }
    return pushed;
  }

  /**
   * Raycasts every mesh skinned by the rig's skeleton (`meshes`) on its animated surface, nearest
   * first: their bounding sphere and box are recomputed from the current pose first (three.js
   * caches them from whatever pose it first saw, and misses a body that has moved out of them).
   */
  raycast(raycaster: Raycaster, target: Intersection[] = []): Intersection[] {
    if (!this.mesh) throw rigError('this rig has no SkinnedMesh to raycast', 'target');
    target.length = 0;
    if (!this.updateMatrices) for (const root of this.roots) root.updateWorldMatrix(true, true);
    for (const mesh of this.meshes) {
      mesh.updateWorldMatrix(true, false);
      mesh.computeBoundingSphere();
      mesh.computeBoundingBox();
      raycaster.intersectObject(mesh, false, target);
    }
    return target.sort((a, b) => a.distance - b.distance);
  }

  /** Frees the rig's trees (the world stays). */
  dispose(): void {
    for (const tree of this.trees) tree.dispose();
  }
}

const _hitBones: Bone[] = [];
const _hitDisplacement = [0, 0, 0];

/**
 * Checks, before the first pendulum is pushed (a hit is all or nothing), what every push of a
 * hit must pass: the whole displacement (each push is a share of it, or a turn of at most 90
 * degrees) and the options.
 */
function checkPushes(displacement: readonly number[], options: PerturbOptions | undefined): void {
  for (let c = 0; c < 3; c++) {
    const d = displacement[c]!;
    if (!Number.isFinite(d)) throw rigError(`displacement[${c}] must be a finite number, got ${d}`, `displacement[${c}]`, d);
    if (Math.abs(d) > 1e6) throw new PendulaError('OUT_OF_RANGE', `displacement[${c}] must be within 1000000 m, got ${d}`, `displacement[${c}]`, d);
  }
  if (options === undefined) return;
  checkOptionsObject(options, ['duration', 'twist'], '');
  checkRange(options.duration, 0, 60, 'duration', '[0, 60] s');
  checkRange(options.twist, -Math.PI, Math.PI, 'twist', '[-pi, pi] rad');
}

/** An optional number in [min, max]: NaN and non-numbers INVALID_ARGUMENT, others OUT_OF_RANGE. */
function checkRange(value: unknown, min: number, max: number, field: string, range: string): void {
  if (value === undefined || (typeof value === 'number' && value >= min && value <= max)) return;
  throw new PendulaError(typeof value === 'number' && !Number.isNaN(value) ? 'OUT_OF_RANGE' : 'INVALID_ARGUMENT',
    `${field} must be in ${range}, got ${describe(value)}`, field, value);
}
const _hitWeights: number[] = [];
