import { CLOTH_DEF, JOINT_DEF, View, WIND_DEF, WORLD_DEF } from './abi.js';
import { Cloth, writeClothDef, type ClothOptions } from './cloth.js';
import { checkColliderOptions, Collider, writeColliderDef } from './collider.js';
import { invalidArgument, PendulaError } from './errors.js';
import type { Heap } from './heap.js';
import type {
  Aggregate, ColliderOptions, Coupling, Integrator, JointDef, JointParams, PerturbOptions, Quat, ResolvedJointParams, SettlingMode, StepStats, TreeDef, Vec3,
  WindOptions, WorldOptions,
} from './types.js';
import {
  AGGREGATES, aggregateCode, checkJointIndex, checkOptions, checkTimeStep, checkVector, iterationsValue, PARAM_KEYS, readJointParams,
  writeJointParams,
} from './validate.js';

const TREE_KEYS = ['joints', 'rootPosition', 'rootRotation', 'iterations', 'aggregate'] as const;
const PERTURB_KEYS = ['duration', 'twist'] as const;
const WIND_KEYS = ['direction', 'strength', 'gustiness', 'gustFrequency', 'seed'] as const;
const _defaultWindDirection: readonly number[] = Object.freeze([1, 0, 0]);
const JOINT_KEYS = ['parent', 'offset', 'tail', ...PARAM_KEYS] as const;

function disposedError(what: string): PendulaError {
  return new PendulaError('DISPOSED', `this ${what} was disposed; create a new one`, what);
}

/**
 * A world: many trees stepped together. Made by `pendula.createWorld()`; owns its trees.
 */
export class World {
  /** @internal */
  readonly heap: Heap;
  private id: number;
  private readonly trees = new Set<Tree>();
  private readonly colliders = new Set<Collider>();
  // setRootTransforms's staging in the core's memory: 7 doubles and an id per tree, for `batchRoom` trees.
  private batch = 0;
  private batchRoom = 0;
  /** The options this world was created with, defaults filled in. */
  readonly options: Readonly<Required<WorldOptions>>;

  /** @internal Use `pendula.createWorld()`. */
  constructor(heap: Heap, id: number, maxDelta: number) {
    this.heap = heap;
    this.id = id;
    const def = heap.scratch;
    heap.check(heap.exports.pdl_World_GetDef(id, def));
    const f64 = heap.f64, i32 = heap.i32;
    this.options = Object.freeze({
      integrator: (['exact', 'verlet'] as const)[i32[(def + WORLD_DEF.integrator) >> 2]!] as Integrator,
      settling: (['exact', 'paper'] as const)[i32[(def + WORLD_DEF.settling) >> 2]!] as SettlingMode,
      tolerance: f64[(def + WORLD_DEF.tolerance) >> 3]!,
      maxStep: f64[(def + WORLD_DEF.maxStep) >> 3]!,
      maxSubsteps: i32[(def + WORLD_DEF.maxSubsteps) >> 2]!,
      iterations: i32[(def + WORLD_DEF.iterations) >> 2]!,
      aggregate: AGGREGATES[i32[(def + WORLD_DEF.aggregate) >> 2]!] as Aggregate,
      sleep: i32[(def + WORLD_DEF.sleep) >> 2] === 1,
      coupling: (['tree', 'joint'] as const)[i32[(def + WORLD_DEF.coupling) >> 2]!] as Coupling,
      fineSteps: i32[(def + WORLD_DEF.wholeSubsteps) >> 2] === 0,
      maxDelta,
    });
  }

  /** True after `dispose()`. */
  get disposed(): boolean {
    return this.id === 0;
  }

  /** The number of live trees. */
  get treeCount(): number {
    return this.trees.size;
  }

  /** @internal */
  alive(): number {
    if (this.id === 0) throw disposedError('world');
    this.heap.checkAlive();
    return this.id;
  }

  /**
   * Adds a tree of joints, given parents first. Validated whole: on any error nothing is added.
   * ```ts
   * const rope = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], dampingRatio: 0.3 }] });
   * ```
   */
  addTree(def: TreeDef): Tree {
    const worldId = this.alive();
    const heap = this.heap;
    checkOptions(def, TREE_KEYS, 'tree');
    const joints = def.joints;
    if (!Array.isArray(joints)) throw invalidArgument('joints', 'an array of joint definitions', joints);
    const count = joints.length;
    for (let j = 0; j < count; j++) {
      const joint = joints[j] as JointDef;
      const path = `joints[${j}]`;
      checkOptions(joint, JOINT_KEYS, path);
      if (typeof joint.parent !== 'number' || !Number.isInteger(joint.parent)) {
        throw invalidArgument(`${path}.parent`, 'an integer: -1 for a root or the index of an earlier joint', joint.parent);
      }
      // Checked here, before it is written as an int32 (which would wrap 2^32 - 1 to -1).
      if (joint.parent < -1) {
        throw new PendulaError('INVALID_STRUCTURE', `${path}.parent must be -1 (a root) or the index of an earlier joint, got ${joint.parent}`, `${path}.parent`, joint.parent);
      }
      if (joint.parent >= count) {
        throw new PendulaError('INVALID_STRUCTURE', `${path}.parent is ${joint.parent}, which is not a joint of this tree (give -1 for a root or an earlier joint's index)`, `${path}.parent`, joint.parent);
      }
      if (joint.offset !== undefined) checkVector(joint.offset, 3, `${path}.offset`);
      checkVector(joint.tail, 3, `${path}.tail`);
    }
    if (def.rootPosition !== undefined) checkVector(def.rootPosition, 3, 'rootPosition');
    if (def.rootRotation !== undefined) checkVector(def.rootRotation, 4, 'rootRotation');
    const iterations = def.iterations === undefined ? -1 : iterationsValue(def.iterations, 'iterations');
    const aggregate = def.aggregate === undefined ? -1 : aggregateCode(def.aggregate, 'aggregate');
    if (iterations !== -1 && (iterations < 1 || iterations > 16)) {
      throw new PendulaError('OUT_OF_RANGE', `iterations must be in [1, 16], got ${iterations}`, 'iterations', iterations);
    }

    const bytes = Math.max(1, count) * JOINT_DEF.size;
    const block = heap.exports.pdl_Alloc(bytes + 64);  // joints, then root position and rotation
    if (!block) throw new PendulaError('OUT_OF_MEMORY', `out of memory for a tree of ${count} joints`);
    try {
      const f64 = heap.f64, i32 = heap.i32;  // after the allocation, which may grow memory
      for (let j = 0; j < count; j++) {
        const joint = joints[j] as JointDef;
        const base = block + j * JOINT_DEF.size;
        heap.exports.pdl_DefaultJointDef(base);
        i32[(base + JOINT_DEF.parent) >> 2] = joint.parent;
        if (joint.offset !== undefined) heap.writeF64(base + JOINT_DEF.offset, joint.offset, 3);
        heap.writeF64(base + JOINT_DEF.tail, joint.tail, 3);
        writeJointParams(f64, i32, base + JOINT_DEF.params, joint, `joints[${j}].`);
      }
      const pos = block + bytes, rot = pos + 24;
      if (def.rootPosition !== undefined) heap.writeF64(pos, def.rootPosition, 3);
      if (def.rootRotation !== undefined) heap.writeF64(rot, def.rootRotation, 4);
      const id = heap.exports.pdl_World_AddTree(
        worldId, block, count,
        def.rootPosition !== undefined ? pos : 0,
        def.rootRotation !== undefined ? rot : 0,
      );
      if (!id) throw heap.lastError({ jointArray: true, jointCount: count });
      heap.check(heap.exports.pdl_Tree_SetOptions(id, iterations, aggregate));  // validated above
      const tree = new Tree(this, id, count);
      this.trees.add(tree);
      return tree;
    } finally {
      heap.exports.pdl_Free(block);
    }
  }

  /**
   * Advances every tree by dt seconds (split into equal substeps of at most `maxStep`), what a
   * game loop's clock gives: dt = 0 (a first frame, a paused clock) changes nothing and keeps
   * the outputs; a dt over the world's `maxDelta` (default 0.1 s) steps `maxDelta`.
   * Allocates nothing; throws only for a dt that is not a number >= 0 (NaN, negative, Infinity)
   * or a disposed world.
   */
  step(dt: number): void {
    const id = this.alive();
    checkTimeStep(dt);
    if (dt === 0) return;
    if (dt > this.options.maxDelta) dt = this.options.maxDelta;
    this.heap.checkStaleViews();
    const status = this.heap.exports.pdl_World_Step(id, dt);
    if (status !== 0) throw this.heap.lastError();
  }

  /**
   * Sets the root transforms of many trees of this world in one call into the core, so that a
   * crowd pays one crossing a frame instead of one per tree: `transforms` holds 7 numbers per
   * tree, its position (m) then its unit rotation [x, y, z, w], as `tree.setRootTransform(position,
   * rotation)` takes them (a `Float64Array` is copied in one go). The animation needs no call:
   * each tree's `localRotations` is already a view of the core's memory.
   * ```ts
   * for (let k = 0; k < crowd.length; k++) transforms.set(rootOf(k), 7 * k);  // x y z qx qy qz qw
   * world.setRootTransforms(crowd, transforms);
   * ```
   * All or nothing: a tree that is disposed or of another world, a `transforms` of another length
   * than 7 per tree, or a value that `setRootTransform` refuses (named as
   * `transforms[k].rootRotation`) throws a `PendulaError` and sets none. Allocates nothing once it
   * has had as many trees.
   */
  setRootTransforms(trees: readonly Tree[], transforms: ArrayLike<number>): void {
    const id = this.alive();
    const heap = this.heap;
    if (!Array.isArray(trees)) throw invalidArgument('trees', 'an array of trees of this world', trees);
    const n = trees.length;
    if (transforms === null || typeof transforms !== 'object' || typeof transforms.length !== 'number') {
      throw invalidArgument('transforms', 'an array of 7 numbers per tree', transforms);
    }
    if (transforms.length !== 7 * n) {
      throw new PendulaError('INVALID_ARGUMENT', `transforms must hold 7 numbers per tree (position x, y, z, then rotation x, y, z, w): ${7 * n} for ${n} tree${n === 1 ? '' : 's'}, got ${transforms.length}`, 'transforms', transforms.length);
    }
    if (n > this.batchRoom) {
      const room = Math.max(n, 2 * this.batchRoom);
      const block = heap.exports.pdl_Alloc(60 * room);
      if (!block) throw new PendulaError('OUT_OF_MEMORY', `could not allocate room for the root transforms of ${room} trees`);
      if (this.batch) heap.exports.pdl_Free(this.batch);
      this.batch = block;
      this.batchRoom = room;
    }
    const f64 = heap.f64, i32 = heap.i32;
    const at = this.batch >> 3, ids = (this.batch + 56 * this.batchRoom) >> 2;
    for (let k = 0; k < n; k++) {  // (what a throw leaves in the staging area is never read)
      const tree = trees[k];
      if (!(tree instanceof Tree)) throw invalidArgument(`trees[${k}]`, 'a Tree', tree);
      if (tree.world !== this) throw new PendulaError('INVALID_ARGUMENT', `trees[${k}] is a tree of another world`, `trees[${k}]`);
      const handle = tree.handle;
      if (handle === 0) throw new PendulaError('DISPOSED', `trees[${k}] was disposed; create a new one`, `trees[${k}]`);
      i32[ids + k] = handle;
    }
    if (transforms instanceof Float64Array) f64.set(transforms, at);
    else for (let i = 0; i < 7 * n; i++) f64[at + i] = transforms[i]!;
    const status = heap.exports.pdl_World_SetRootTransforms(id, ids << 2, n, this.batch);
    if (status !== 0) throw heap.lastError({ entryArray: 'transforms' });
  }

  /**
   * Adds a cloth sheet (the paper's section 4.2): `columns` vertical pendulum chains with
   * horizontal chains on every node, one tree each. About 1,500 pendulums by default.
   */
  addCloth(options: ClothOptions = {}): Cloth {
    const worldId = this.alive();
    if (options === null || typeof options !== 'object') throw invalidArgument('cloth', 'an object of cloth options', options);
    const heap = this.heap;
    const columns = options.columns ?? 16;
    const block = heap.exports.pdl_Alloc(160 + 4 * Math.max(2, Math.min(256, Number(columns) | 0)));
    if (!block) throw new PendulaError('OUT_OF_MEMORY', 'out of memory for a cloth');
    try {
      heap.exports.pdl_DefaultClothDef(block);
      writeClothDef(heap.f64, heap.i32, block, options);
      const ids = block + 160;
      const id = heap.exports.pdl_World_AddCloth(worldId, block, ids);
      if (!id) throw heap.lastError();
      const i32 = heap.i32;
      const n = i32[(block + CLOTH_DEF.columns) >> 2]!;  // as validated
      const trees: Tree[] = [];
      for (let c = 0; c < n; c++) {
        const tid = i32[(ids >> 2) + c]!;
        const tree = new Tree(this, tid, heap.exports.pdl_Tree_JointCount(tid));
        this.trees.add(tree);
        trees.push(tree);
      }
      return new Cloth(this, id, trees);
    } finally {
      heap.exports.pdl_Free(block);
    }
  }

  /**
   * Sets the wind (or stops it with `null` or strength 0); wakes every tree. Takes effect at the
   * next step; a tree in wind does not sleep.
   * ```ts
   * world.setWind({ direction: [1, 0, 0.3], strength: 3, gustiness: 0.6, gustFrequency: 0.4 });
   * ```
   */
  setWind(wind: WindOptions | null): void {
    const id = this.alive();
    const heap = this.heap;
    const def = heap.scratch;
    const w = wind ?? { strength: 0 };
    checkOptions(w, WIND_KEYS, 'wind');
    const direction = w.direction === undefined ? _defaultWindDirection : w.direction;  // (null is refused below)
    checkVector(direction, 3, 'wind.direction');
    const numbers = {
      strength: w.strength, gustiness: w.gustiness === undefined ? 0.5 : w.gustiness,
      gustFrequency: w.gustFrequency === undefined ? 0.5 : w.gustFrequency,
    };
    for (const [key, v] of Object.entries(numbers)) if (typeof v !== 'number') throw invalidArgument(`wind.${key}`, 'a number', v);
    const seed = w.seed === undefined ? 1 : w.seed;
    if (typeof seed !== 'number' || !Number.isInteger(seed) || seed < 0 || seed > 0xffffffff) {
      throw invalidArgument('wind.seed', 'an integer in [0, 2^32)', seed);
    }
    heap.writeF64(def + WIND_DEF.direction, direction, 3);
    const f64 = heap.f64;
    f64[(def + WIND_DEF.strength) >> 3] = numbers.strength;
    f64[(def + WIND_DEF.gustiness) >> 3] = numbers.gustiness;
    f64[(def + WIND_DEF.gustFrequency) >> 3] = numbers.gustFrequency;
    heap.check(heap.exports.pdl_World_SetWind(id, def, seed >>> 0));
  }

  /**
   * Adds a collider: a sphere, capsule or plane the joints are kept out of, or a sphere or capsule
   * they are kept inside. In the world (move it with `collider.setTransform` each frame) or riding
   * on a joint of one of this world's trees. Validated whole: on any error nothing is added.
   * ```ts
   * const ball = world.addCollider({ shape: 'sphere', radius: 0.2, position: [0, 1, 0] });
   * const arm = world.addCollider({ shape: 'capsule', radius: 0.05, halfLength: 0.15, tree: body, joint: 12 });
   * ```
   */
  addCollider(options: ColliderOptions): Collider {
    const id = this.alive();
    checkColliderOptions(options);
    let treeId = 0;
    if (options.tree !== undefined) {
      const tree = options.tree as unknown;
      if (!(tree instanceof Tree) || tree.world !== this) throw invalidArgument('tree', 'a tree of this world', tree);
      treeId = tree.alive();
      checkJointIndex(options.joint, tree.jointCount);
    } else if (options.joint !== undefined) {
      throw invalidArgument('joint', 'given only with a tree (the collider rides on that joint)', options.joint);
    }
    const heap = this.heap;
    const def = heap.scratch;
    heap.exports.pdl_DefaultColliderDef(def);
    const shape = writeColliderDef(heap.f64, heap.i32, def, options, treeId);
    const cid = heap.exports.pdl_World_AddCollider(id, def);
    if (!cid) throw heap.lastError();
    const collider = new Collider(this, cid, shape, options.tree ?? null, options.scope ?? 'world');
    this.colliders.add(collider);
    return collider;
  }

  /** @internal */
  removeCollider(collider: Collider): void {
    this.colliders.delete(collider);
  }

  /** @internal The colliders riding on a tree go with it. */
  forgetColliders(tree: Tree): void {
    for (const c of this.colliders) if (c.tree === tree) { c.forget(); this.colliders.delete(c); }
  }

  /** The wind's acceleration now at the origin (m/s², world space; gusts reach other places later), written into `target`. */
  windAcceleration(target: number[] | Float64Array = [0, 0, 0]): number[] | Float64Array {
    const id = this.alive();
    const t = target as unknown;
    if (t === null || typeof t !== 'object' || (t as ArrayLike<unknown>).length !== 3 || Object.isFrozen(t)) {
      throw invalidArgument('target', 'a writable array of 3 numbers', target);
    }
    const heap = this.heap;
    heap.check(heap.exports.pdl_World_GetWindAcceleration(id, heap.scratch));
    const f64 = heap.f64, at = heap.scratch >> 3;
    target[0] = f64[at]!; target[1] = f64[at + 1]!; target[2] = f64[at + 2]!;
    return target;
  }

  /**
   * The work of the last step (a sleeping tree integrates nothing). Pass `target` to reuse an
   * object instead of allocating one.
   */
  stats(target: StepStats = { integratedJoints: 0, awakeTrees: 0, sleepingTrees: 0, substeps: 0, requestedSubsteps: 0, contacts: 0 }): StepStats {
    const id = this.alive();
    if (target === null || typeof target !== 'object' || Object.isFrozen(target)) {
      throw invalidArgument('target', 'a writable object of step stats', target);
    }
    const heap = this.heap;
    heap.check(heap.exports.pdl_World_GetStats(id, heap.scratch));
    const i32 = heap.i32, at = heap.scratch >> 2;
    target.integratedJoints = i32[at]!;
    target.awakeTrees = i32[at + 1]!;
    target.sleepingTrees = i32[at + 2]!;
    target.substeps = i32[at + 3]!;
    target.requestedSubsteps = i32[at + 4]!;
    target.contacts = i32[at + 5]!;
    return target;
  }

  /**
   * The world's whole simulation state, as a copy: per tree the errors, rates, pushes under way,
   * inertia memory, the animation inputs (`localRotations`), root transforms, sleep, parameters
   * and outputs; per world the time and the wind. {@link World.restore} puts it back into this
   * world or into another one built the same way, and stepping from there is bit for bit what
   * stepping this world from now on gives. The bytes are the same in every Pendula instance of
   * this version, in the browser and in Node (and natively): save them, send them.
   * Cloths are covered: their vertical chains are trees of the world.
   * ```ts
   * const saved = world.snapshot();      // e.g. before a hit, to replay it
   * // ... step, hit, step ...
   * world.restore(saved);                // back to that moment
   * ```
   */
  snapshot(): Uint8Array {
    const id = this.alive();
    const heap = this.heap;
    const size = heap.exports.pdl_World_SnapshotSize(id);
    if (size < 0) throw heap.lastError();
    const ptr = heap.exports.pdl_Alloc(size);
    if (!ptr) throw new PendulaError('OUT_OF_MEMORY', `out of memory for a snapshot of ${size} bytes`);
    try {
      heap.check(heap.exports.pdl_World_Snapshot(id, ptr, size));
      return new Uint8Array(heap.memoryBuffer, ptr, size).slice();  // after the allocation, which may grow memory
    } finally {
      heap.exports.pdl_Free(ptr);
    }
  }

  /**
   * Puts back a state from {@link World.snapshot}. Restore needs the same world structure: the
   * same options and the same trees in the same order with the same joints; in the world the
   * snapshot was taken of, also the very same trees (a tree disposed and re-added is another
   * one). Nothing is created or disposed: every `Tree`, `Cloth` and typed array stays valid and
   * shows the restored state (call `cloth.update()` for a cloth's vertices, as after a step; a
   * cloth's rod transform is the roots of its trees, restored with them).
   * @throws PendulaError `INVALID_ARGUMENT` naming the problem (another structure, another
   *   version, truncated or corrupted bytes); the world is then unchanged.
   */
  restore(snapshot: Uint8Array | ArrayBuffer): void {
    const id = this.alive();
    const bytes = snapshot instanceof ArrayBuffer ? new Uint8Array(snapshot)
      : ArrayBuffer.isView(snapshot) ? new Uint8Array(snapshot.buffer, snapshot.byteOffset, snapshot.byteLength)
      : null;
    if (!bytes) throw invalidArgument('snapshot', 'the Uint8Array of world.snapshot()', snapshot);
    const heap = this.heap;
    const size = bytes.byteLength;
    const ptr = heap.exports.pdl_Alloc(Math.max(size, 1));
    if (!ptr) throw new PendulaError('OUT_OF_MEMORY', `out of memory for a snapshot of ${size} bytes`);
    try {
      new Uint8Array(heap.memoryBuffer, ptr, size).set(bytes);
      heap.check(heap.exports.pdl_World_Restore(id, ptr, size));
    } finally {
      heap.exports.pdl_Free(ptr);
    }
  }

  /** Frees the world and all its trees. Safe to call twice. */
  dispose(): void {
    if (this.id === 0) return;
    for (const tree of this.trees) tree.forget();
    this.trees.clear();
    for (const collider of this.colliders) collider.forget();
    this.colliders.clear();
    if (!this.heap.dead) {
      this.heap.exports.pdl_World_Destroy(this.id);
      if (this.batch) this.heap.exports.pdl_Free(this.batch);
    }
    this.batch = this.batchRoom = 0;
    this.id = 0;
  }

  /** @internal */
  removeTree(tree: Tree): void {
    this.trees.delete(tree);
  }

  declare [Symbol.dispose]: () => void;
}

/**
 * A tree of pendulums in a world (a single pendulum is a one-joint tree). Its typed arrays are
 * views of the WASM memory: write `localRotations` before `world.step`, read the outputs after.
 * A view is re-created only when the memory grows, so keep the tree, not the array.
 */
export class Tree {
  /** The world that owns this tree. */
  readonly world: World;
  /** Number of joints. */
  readonly jointCount: number;
  private id: number;
  private buffer: ArrayBuffer | null = null;
  private views: Float32Array[] = [];

  /** @internal Use `world.addTree()`. */
  constructor(world: World, id: number, jointCount: number) {
    this.world = world;
    this.id = id;
    this.jointCount = jointCount;
  }

  /** True after `dispose()` (of the tree or of its world). */
  get disposed(): boolean {
    return this.id === 0;
  }

  /** @internal The core's id, 0 once disposed (`world.setRootTransforms` checks it itself). */
  get handle(): number {
    return this.id;
  }

  /** @internal */
  alive(): number {
    if (this.id === 0) throw disposedError('tree');
    this.world.heap.checkAlive();
    return this.id;
  }

  private view(which: View): Float32Array {
    const id = this.alive();
    const heap = this.world.heap;
    const buffer = heap.memoryBuffer;
    if (buffer !== this.buffer) {
      const n = this.jointCount;
      const per = [4, 4, 3, 3, 2, 2, 3, 2, 3, 3];  // floats per joint, by View
      this.views = per.map((k, v) => new Float32Array(buffer, heap.exports.pdl_Tree_GetView(id, v), k * n));
      this.buffer = buffer;
    }
    return this.views[which]!;
  }

  /** In: the animated local rotation of each joint, 4 floats (x, y, z, w) per joint. Identity at creation. */
  get localRotations(): Float32Array { return this.view(View.LocalRotations); }
  /**
   * In: the animated offset of each joint, m, 3 per joint: its anchor in its parent's frame (the
   * root's, from the root position in the root's frame), the joint def's `offset` at creation.
   * Write it for a bone whose translation is animated (a hips' bob under a skeleton's root): the
   * anchor moves as `localRotations` turn it, felt through inertia and spread over a frame's
   * substeps as they are; the bars keep their defined length. A value that is not finite or is
   * beyond 1e6 m is taken as the defined offset.
   */
  get localOffsets(): Float32Array { return this.view(View.LocalOffsets); }
  /**
   * Out: the deviated local rotation of each joint, ready for the bones: 4 per joint. Equal to
   * `localRotations`, bit for bit, for a joint with no error.
   */
  get outputRotations(): Float32Array { return this.view(View.OutputRotations); }
  /** Out: world position of each mass point (the bar's end), m, 3 per joint. */
  get tailPositions(): Float32Array { return this.view(View.TailPositions); }
  /** Out: world position of each joint (the pendulum's anchor), m, 3 per joint. */
  get jointPositions(): Float32Array { return this.view(View.JointPositions); }
  /** Out: swing error (a, b) of each joint in its target frame, rad, 2 per joint. */
  get errors(): Float32Array { return this.view(View.Errors); }
  /** Out: rate of the swing error, rad/s, 2 per joint. */
  get rates(): Float32Array { return this.view(View.Rates); }
  /** Out: the twist about each bar's axis (rad) and its rate (rad/s), 2 per joint. */
  get twists(): Float32Array { return this.view(View.Twists); }
  /**
   * Out: how far the colliders pushed each joint's mass point (or bar) out of them during the last
   * step, m, world, 3 per joint, summed over its substeps: zero where it touched none. Its
   * direction is the contact's normal at the mass point (`tailPositions`).
   */
  get contacts(): Float32Array { return this.view(View.Contacts); }
  /**
   * Out: where each mass point would be on its target direction (zero error), from the deviated
   * anchor, m, 3 per joint: the paper's figure 3b draws these against `tailPositions`. Computed
   * from the current pose when read (the step does not: only debug drawing needs them).
   */

  get targetPositions(): Float32Array {
    const view = this.view(View.TargetPositions);
    this.world.heap.exports.pdl_Tree_UpdateTargets(this.id);  // on demand: the step does not
    return view;
  }

  /** Sets this frame's root transform: position (m) and unit rotation [x, y, z, w]. Allocates nothing. */
  setRootTransform(position: Vec3, rotation: Quat): void {
    const id = this.alive();
    const heap = this.world.heap;
    checkVector(position, 3, 'position');
    checkVector(rotation, 4, 'rotation');
    const pos = heap.scratch, rot = pos + 24;
    heap.writeF64(pos, position, 3);
    heap.writeF64(rot, rotation, 4);
    heap.check(heap.exports.pdl_Tree_SetRootTransform(id, pos, rot));
  }

  /**
   * Sets this frame's inertial frame: position (m, world) and unit rotation [x, y, z, w]. Inertia
   * holds each mass point still in this frame instead of in the world, so its motion drags nothing
   * (a VRM spring's `center`: a character's hips, so that walking does not drag the hair while
   * the body's own sway still does). Its motion is spread over the substeps as the root's is.
   * Default: the world (origin, identity); a frame set once and left still changes nothing.
   * `teleport: true` puts the frame there with no motion felt (to choose another frame, or after
   * a cut). Allocates nothing.
   */
  setInertialFrame(position: Vec3, rotation: Quat, teleport = false): void {
    const id = this.alive();
    const heap = this.world.heap;
    checkVector(position, 3, 'position');
    checkVector(rotation, 4, 'rotation');
    if (typeof teleport !== 'boolean') throw invalidArgument('teleport', 'a boolean', teleport);
    const pos = heap.scratch, rot = pos + 24;
    heap.writeF64(pos, position, 3);
    heap.writeF64(rot, rotation, 4);
    heap.check(heap.exports.pdl_Tree_SetInertialFrame(id, pos, rot, teleport ? 1 : 0));
  }

  /**
   * Displaces the mass point of `joint` by `displacement` (m, world space) from the next step on:
   * the pendulum turns about its anchor toward the displaced point, pulls its ancestors (son
   * pursuit) and moves its descendants (father pursuit), then springs back. With
   * `{ duration }` the displacement is spread evenly over that many seconds (a push, not a
   * jump). Pushes under way on a joint add up. Allocates nothing.
   */
  perturb(joint: number, displacement: Vec3, options?: PerturbOptions): void {
    const id = this.alive();
    checkJointIndex(joint, this.jointCount);
    checkVector(displacement, 3, 'displacement');
    let duration = 0, twist = 0;
    if (options !== undefined) {
      if (options === null || typeof options !== 'object') throw invalidArgument('options', 'an object { duration?, twist? }', options);
      for (const key in options) if (key !== 'duration' && key !== 'twist') checkOptions(options, PERTURB_KEYS, 'options');  // (no allocation)
      const d = options.duration;
      if (d !== undefined && typeof d !== 'number') throw invalidArgument('duration', 'a number of seconds', d);
      if (d !== undefined) duration = d;
      const w = options.twist;
      if (w !== undefined && typeof w !== 'number') throw invalidArgument('twist', 'a number of rad', w);
      if (w !== undefined) twist = w;
    }
    const heap = this.world.heap;
    // All or nothing: a twist the core would refuse is refused first (by the core, which then
    // changes nothing); past the displacement's checks the twist cannot fail.
    if (!(Math.abs(twist) <= Math.PI)) heap.check(heap.exports.pdl_Tree_PerturbTwist(id, joint, twist, duration), this.jointCount);
    heap.writeF64(heap.scratch, displacement, 3);
    heap.check(heap.exports.pdl_Tree_Perturb(id, joint, heap.scratch, duration), this.jointCount);
    if (twist !== 0) heap.check(heap.exports.pdl_Tree_PerturbTwist(id, joint, twist, duration), this.jointCount);
  }

  /**
   * Moves the root to a new transform without any reaction (respawns, teleports, cuts): the
   * inertia memory moves along rigidly; errors, rates and pushes under way are kept.
   */
  teleport(position: Vec3, rotation: Quat): void {
    const id = this.alive();
    checkVector(position, 3, 'position');
    checkVector(rotation, 4, 'rotation');
    const heap = this.world.heap;
    const pos = heap.scratch, rot = pos + 24;
    heap.writeF64(pos, position, 3);
    heap.writeF64(rot, rotation, 4);
    heap.check(heap.exports.pdl_Tree_Teleport(id, pos, rot));
  }

  /**
   * Ends every reaction at once (a cut, a respawn, a new animation): errors, rates, twists and
   * pushes under way are dropped, and the outputs are the animation from now on; the next step
   * takes its pose as the previous one, so inertia does not react to the jump either.
   * Parameters and colliders are kept. Allocates nothing.
   */
  reset(): void {
    const id = this.alive();
    this.world.heap.check(this.world.heap.exports.pdl_Tree_Reset(id));
  }

  /**
   * Seconds until the error of `joint` (default: every joint) stays within the tolerance band
   * (tolerance times the tree's peak error since it last rested) if nothing else happens: 0 when
   * settled. A pending push counts. Under `coupling: 'tree'` it is a forecast (a copy of the tree
   * stepped at about 240 Hz until its driven parts are gone, then each joint's closed-form
   * response), costing about a deadline's worth of steps of this tree: call it after a hit, not
   * every frame. Under `'joint'`: the closed-form response, Infinity while a push is pending.
   */
  settleTime(joint?: number): number {
    const id = this.alive();
    if (joint !== undefined) checkJointIndex(joint, this.jointCount);
    return this.world.heap.exports.pdl_Tree_SettleTime(id, joint ?? -1);
  }

  /** True when `settleTime(joint)` is 0: inside the band and staying there. */
  isSettled(joint?: number): boolean {
    return this.settleTime(joint) === 0;
  }

  /** True while the tree sleeps (settled: its output is the animation, a step costs it nothing). */
  get sleeping(): boolean {
    return this.world.heap.exports.pdl_Tree_IsSleeping(this.alive()) === 1;
  }

  /** The parameters of `joint`. */
  getJointParams(joint: number): ResolvedJointParams {
    const id = this.alive();
    checkJointIndex(joint, this.jointCount);
    const heap = this.world.heap;
    heap.check(heap.exports.pdl_Tree_GetJointParams(id, joint, heap.scratch));
    return readJointParams(heap.f64, heap.i32, heap.scratch);
  }

  /**
   * Changes some parameters of `joint`, from the next step on. The error and its rate are kept,
   * so the pose does not jump. On an invalid value nothing changes.
   */
  setJointParams(joint: number, params: JointParams): void {
    const id = this.alive();
    checkJointIndex(joint, this.jointCount);
    checkOptions(params, PARAM_KEYS, 'params');
    const heap = this.world.heap;
    const base = heap.scratch;
    heap.check(heap.exports.pdl_Tree_GetJointParams(id, joint, base));
    writeJointParams(heap.f64, heap.i32, base, params, '');
    heap.check(heap.exports.pdl_Tree_SetJointParams(id, joint, base), this.jointCount);
  }

  /** Frees the tree. Safe to call twice; its views must not be used after. */
  dispose(): void {
    if (this.id === 0) return;
    if (!this.world.heap.dead) this.world.heap.exports.pdl_Tree_Destroy(this.id);
    this.world.removeTree(this);
    this.world.forgetColliders(this);
    this.forget();
  }

  /** @internal The world freed this tree. */
  forget(): void {
    this.id = 0;
    this.views = [];
    this.buffer = null;
  }

  declare [Symbol.dispose]: () => void;
}

// The `[Symbol.dispose]` members above (here and in collider.ts) must compile without
// `esnext.disposable` or @types/node (`lib: ["ES2022", "DOM"]`): the symbol's declaration, as
// those libs have it (identical declarations merge).
declare global {
  interface SymbolConstructor { readonly dispose: unique symbol }
}

// `using world = pendula.createWorld()` where the runtime has explicit resource management.
const disposeSymbol = (Symbol as { dispose?: symbol }).dispose;
if (typeof disposeSymbol === 'symbol') {
  Object.defineProperty(World.prototype, disposeSymbol, { value: World.prototype.dispose });
  Object.defineProperty(Tree.prototype, disposeSymbol, { value: Tree.prototype.dispose });
}
