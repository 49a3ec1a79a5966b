/**
 * `@pendula/core/pool`: worlds stepped in parallel, in Web Workers (browsers) or `worker_threads`
 * (Node: a game server stepping many characters).
 *
 * ```ts
 * import { loadPendula } from '@pendula/core';
 * import { createWorldPool } from '@pendula/core/pool';
 * const pendula = await loadPendula();
 * const pool = await createWorldPool(pendula, { workers: 2 });
 * const tree = pool.addTree({ joints });           // checked here, at once, as world.addTree checks
 * // each frame:
 * tree.localRotations.set(animation);              // inputs: write them between steps
 * tree.setRootTransform(position, rotation);
 * await pool.step(dt);                             // every worker steps its world
 * draw(tree.outputRotations);                      // outputs: read them between steps
 * pool.dispose();
 * ```
 * @packageDocumentation
 */
import { invalidArgument, PendulaError, type PendulaErrorCode } from './errors.js';
import type { Pendula } from './pendula.js';
import { CHUNK_JOINTS, CHUNK_TREES, chunkBuffers, ioLayout, treeViews, type ChunkBuffers, type ChunkShape, type Command, type Place, type Reply, type Request, type TreeViews, type Used } from './pool-protocol.js';
import type { JointParams, PerturbOptions, Quat, TreeDef, Vec3, WorldOptions } from './types.js';
import { checkJointIndex, checkOptions, checkTimeStep } from './validate.js';
import type { Tree, World } from './world.js';

/** Options of {@link createWorldPool}. */
export interface WorldPoolOptions {
  /**
   * How many workers, each stepping a world of its own (integer in [1, 64]). More workers than
   * cores gains nothing.
   * @default 2
   */
  workers?: number;
  /** The options of every worker's world, as `pendula.createWorld` takes them. */
  world?: WorldOptions;
  /**
   * Whether the trees' inputs and outputs live in `SharedArrayBuffer`s, which the workers read and
   * write in place (no copy on the page's side). Without them (a page that is not cross-origin
   * isolated has no `SharedArrayBuffer`), each step copies every tree's inputs to its worker and
   * its outputs back, in one buffer per worker.
   * @default true where `SharedArrayBuffer` is available and, in a browser, the page is
   *   cross-origin isolated (Node: always)
   */
  shared?: boolean;
}

const POOL_KEYS = ['workers', 'world', 'shared'] as const;

interface WorkerLike {
  post(request: Request, transfer: ArrayBuffer[]): void;
  terminate(): void;
}

const isNode = typeof process !== 'undefined' && typeof process.versions?.node === 'string' &&
  typeof (globalThis as { window?: unknown }).window === 'undefined';

async function spawn(onReply: (reply: Reply) => void, onError: (error: unknown) => void): Promise<WorkerLike> {
  if (isNode) {
    const name = 'node:worker_threads';
    const { Worker } = (await import(/* @vite-ignore */ /* webpackIgnore: true */ name)) as typeof import('node:worker_threads');
    const w = new Worker(new URL('./pool-worker.js', import.meta.url));
    w.on('message', onReply);
    w.on('error', onError);
    return { post: (r, t) => w.postMessage(r, t), terminate: () => { void w.terminate(); } };
  }
  const w = new Worker(new URL('./pool-worker.js', import.meta.url), { type: 'module' });
  w.onmessage = (e: MessageEvent<Reply>) => onReply(e.data);
  w.onerror = (e) => { e.preventDefault(); onError(e.message ? new Error(e.message) : e); };
  return { post: (r, t) => w.postMessage(r, t), terminate: () => w.terminate() };
}

function poolError(code: PendulaErrorCode, message: string, field?: string, value?: unknown): PendulaError {
  return new PendulaError(code, message, field, value);
}

/** Writes n numbers of v (an array-like or an { x, y, z[, w] }) into out from index at. */
function put(out: Float64Array | number[], at: number, v: Vec3 | Quat, n: number): void {
  if (typeof (v as ArrayLike<number>).length === 'number') {
    for (let i = 0; i < n; i++) out[at + i] = (v as ArrayLike<number>)[i]!;
    return;
  }
  const o = v as { x: number; y: number; z: number; w?: number };
  out[at] = o.x; out[at + 1] = o.y; out[at + 2] = o.z;
  if (n === 4) out[at + 3] = o.w!;
}
function list(v: Vec3 | Quat, n: number): number[] {
  const out: number[] = [];
  put(out, 0, v, n);
  return out;
}

/** A chunk of a worker's trees (pool-protocol.ts): its buffers, how far they are used, its holes. */
class Chunk {
  readonly used: Used = { joints: 0, trees: 0 };
  readonly free = new Map<number, Place[]>();  // the places of removed trees, by joint count
  constructor(readonly shape: ChunkShape, readonly buffers: ChunkBuffers) {}
}

/** One worker: its trees, their chunks, its queue of commands, its step under way. */
class Lane {
  worker: WorkerLike | null = null;
  trees: PooledTree[] = [];
  joints = 0;
  chunks: Chunk[] = [];
  commands: Command[] = [];
  io: ArrayBuffer | null = null;  // copy mode: every chunk's used part (ioLayout)
  resolve: ((reply: Reply) => void) | null = null;

  /** A place for a tree of n joints: a removed tree's of the same size, else the end of the last chunk, else a new chunk. */
  place(n: number, shared: boolean): Place {
    for (let c = 0; c < this.chunks.length; c++) {
      const reuse = this.chunks[c]!.free.get(n);
      if (reuse?.length) return reuse.pop()!;
    }
    let c = this.chunks.length - 1;
    const last = this.chunks[c];
    if (!last || last.used.joints + n > last.shape.joints || last.used.trees >= last.shape.trees) {
      const shape = { joints: Math.max(CHUNK_JOINTS, n), trees: CHUNK_TREES };
      const chunk = new Chunk(shape, chunkBuffers(shape, shared));
      this.chunks.push(chunk);
      c = this.chunks.length - 1;
      this.commands.push({ op: 'chunk', index: c, shape, buffers: shared ? chunk.buffers : null });
    }
    const chunk = this.chunks[c]!;
    const place = { chunk: c, root: chunk.used.trees, joint: chunk.used.joints };
    chunk.used.trees += 1;
    chunk.used.joints += n;
    return place;
  }
}

/**
 * Trees stepped in parallel: each worker owns a world (the same options for all) and steps it
 * when {@link WorldPool.step} asks; a tree goes to the worker with the fewest joints. Make it
 * with {@link createWorldPool}.
 *
 * A pooled tree's inputs (`localRotations`, `localOffsets`, the root transform) are read, and its
 * outputs written, only during a step: write and read them between steps, not while `step()`'s
 * promise is pending. Everything else (adding trees, pushes, teleports, resets, parameters) is
 * checked at once, on the calling thread, with the errors `World` and `Tree` throw, and is sent
 * with the next step. A worker takes, in this order: the trees added and removed, every tree's
 * animation, the other calls in the order they were made, the root transforms, then the step; so a
 * pool moves its trees bit for bit as a `World` does when the page writes a frame's animation,
 * then makes its calls, then sets the roots. The trees of different workers cannot meet the same
 * colliders or wind: a pool has none (use a `World` for those).
 *
 * Its step allocates the messages to its workers (a few small objects each); the trees' buffers
 * are made once.
 */
export class WorldPool {
  /** The number of workers. */
  readonly workers: number;
  /** Whether the trees' buffers are `SharedArrayBuffer`s (see {@link WorldPoolOptions.shared}). */
  readonly shared: boolean;
  /** The options of every worker's world, defaults filled in. */
  readonly options: World['options'];
  private readonly lanes: Lane[];
  private readonly probeWorld: World;
  private readonly probe: Tree;
  private chainProbe: Tree | null = null;
  private probes: Tree[] = [];      // the probe, once per tree: setRootTransforms' check
  private pending: Promise<void> | null = null;
  private failure: PendulaError | null = null;
  private nextId = 1;
  private dead = false;

  /** @internal Use `createWorldPool()`. */
  constructor(pendula: Pendula, workers: number, shared: boolean, world: WorldOptions) {
    this.workers = workers;
    this.shared = shared;
    // The calling thread's own check of everything the workers will be asked: a world with the
    // same options (which also refuses bad world options, before any worker starts) and a
    // one-joint tree for the calls whose checks do not depend on the tree.
    this.probeWorld = pendula.createWorld(world);
    this.options = this.probeWorld.options;
    this.probe = this.probeWorld.addTree({ joints: [{ parent: -1, tail: [0, -1, 0] }] });
    this.lanes = Array.from({ length: workers }, () => new Lane());
  }

  /** @internal */
  async start(module: WebAssembly.Module, debug: boolean, world: WorldOptions): Promise<void> {
    try {
      await Promise.all(this.lanes.map(async (lane, k) => {
        lane.worker = await spawn((reply) => this.received(lane, reply), (e) => this.crashed(k, e));
        const ready = new Promise<Reply>((resolve) => { lane.resolve = resolve; });
        lane.worker.post({ type: 'init', module, world, debug }, []);
        const reply = await ready;
        if (reply.type === 'failed') throw poolError(reply.error.code as PendulaErrorCode, reply.error.message);
      }));
    } catch (e) {
      this.dispose();
      throw e instanceof PendulaError ? e : poolError('LOAD_FAILED', `could not start the pool's workers: ${(e as Error)?.message ?? String(e)}`);
    }
  }

  private received(lane: Lane, reply: Reply): void {
    const resolve = lane.resolve;
    lane.resolve = null;
    resolve?.(reply);
  }

  private crashed(k: number, e: unknown): void {
    this.failure = poolError('ABORTED', `worker ${k} of the pool stopped: ${(e as Error)?.message ?? String(e)}; dispose the pool and make a new one`);
    for (const lane of this.lanes) {
      const resolve = lane.resolve;
      lane.resolve = null;
      resolve?.({ type: 'failed', error: { code: 'ABORTED', message: this.failure.message, field: undefined, value: undefined } });
    }
  }

  /** True after `dispose()`. */
  get disposed(): boolean { return this.dead; }

  /** Whether a step is under way (its promise not yet settled). */
  get stepping(): boolean { return this.pending !== null; }

  /** The number of live trees. */
  get treeCount(): number {
    let n = 0;
    for (const lane of this.lanes) n += lane.trees.length;
    return n;
  }

  /** @internal */
  alive(): void {
    if (this.dead) throw poolError('DISPOSED', 'this pool was disposed');
    if (this.failure) throw this.failure;
  }

  /** @internal A call that changes what the workers hold is refused during a step. */
  idle(what: string): void {
    this.alive();
    if (this.pending) throw poolError('INVALID_ARGUMENT', `${what} during a step: await pool.step() first`);
  }

  /** @internal The probe tree (checks), the calling thread's own. */
  get checker(): Tree { return this.probe; }

  /** @internal A probe chain of at least `joints` joints (setJointParams' checks name the joint). */
  chain(joints: number): Tree {
    if (!this.chainProbe || this.chainProbe.jointCount < joints) {
      this.chainProbe?.dispose();
      const n = Math.max(joints, 2 * (this.chainProbe?.jointCount ?? 4));
      this.chainProbe = this.probeWorld.addTree({ joints: Array.from({ length: n }, (_, j) => ({ parent: j - 1, tail: [0, -1, 0] })) });
    }
    return this.chainProbe;
  }

  /**
   * Adds a tree, as `world.addTree` does (the same checks and errors, at once), to the worker
   * with the fewest joints. Its outputs are its rest pose until the next step.
   */
  addTree(def: TreeDef): PooledTree {
    this.idle('addTree');
    // Made (and so checked) here once: its first outputs and inputs are the pooled tree's.
    const made = this.probeWorld.addTree(def);
    let copy: TreeDef;  // (what goes to the worker)
    try {
      copy = structuredClone(def);
    } catch {
      made.dispose();
      throw invalidArgument('tree', 'plain data (numbers, arrays and objects of them)', def);
    }
    let lane = this.lanes[0]!;
    for (const l of this.lanes) if (l.joints < lane.joints) lane = l;
    const joints = made.jointCount;
    const place = lane.place(joints, this.shared);
    const views = treeViews(lane.chunks[place.chunk]!.buffers, place, joints);
    put(views.root, 0, def.rootPosition ?? [0, 0, 0], 3);
    put(views.root, 3, def.rootRotation ?? [0, 0, 0, 1], 4);
    views.localRotations.set(made.localRotations);
    views.localOffsets.set(made.localOffsets);
    views.outputRotations.set(made.outputRotations);
    views.tailPositions.set(made.tailPositions);
    views.jointPositions.set(made.jointPositions);
    made.dispose();
    const id = this.nextId++;
    const tree = new PooledTree(this, lane, this.lanes.indexOf(lane), id, joints, views, place);
    lane.trees.push(tree);
    lane.joints += joints;
    lane.commands.push({ op: 'add', id, def: copy, place });
    return tree;
  }

  /**
   * Sets the root transforms of many pooled trees at once: `transforms` holds 7 numbers per tree,
   * position then unit rotation, as `world.setRootTransforms` takes them (the same checks, in one
   * call into the calling thread's core, and all or nothing). Read at the next step.
   * Allocates nothing once it has had as many trees.
   */
  setRootTransforms(trees: readonly PooledTree[], transforms: ArrayLike<number>): void {
    this.alive();
    if (!Array.isArray(trees)) throw invalidArgument('trees', 'an array of pooled trees', trees);
    const n = trees.length;
    for (let k = 0; k < n; k++) {
      const t = trees[k];
      if (!(t instanceof PooledTree) || t.pool !== this) throw invalidArgument(`trees[${k}]`, 'a tree of this pool', t);
      if (t.disposed) throw poolError('DISPOSED', `trees[${k}] was disposed`, `trees[${k}]`, t);
    }
    // Checked as one batch of the probe tree, n times over: the core's checks and messages.
    if (this.probes.length !== n) this.probes = new Array<Tree>(n).fill(this.probe);
    this.probeWorld.setRootTransforms(this.probes, transforms);
    for (let k = 0; k < n; k++) trees[k]!.setRoot(transforms, 7 * k);
  }

  /** @internal */
  removed(tree: PooledTree, lane: Lane, id: number, place: Place): void {
    lane.trees.splice(lane.trees.indexOf(tree), 1);
    lane.joints -= tree.jointCount;
    const free = lane.chunks[place.chunk]!.free;
    const same = free.get(tree.jointCount);
    if (same) same.push(place);
    else free.set(tree.jointCount, [place]);
    lane.commands.push({ op: 'remove', id });
  }

  /**
   * Steps every worker's world by dt seconds (as `world.step(dt)`: 0 changes nothing, a dt over
   * the worlds' `maxDelta` steps `maxDelta`), first applying what was asked since the last step.
   * Resolves when every worker is done; its outputs are then in the trees' views. One step at a
   * time: a call while one is pending throws.
   * @throws PendulaError `INVALID_ARGUMENT` / `OUT_OF_RANGE` for a dt that is not a finite number
   *   >= 0, and during a step; `DISPOSED`; the promise rejects with `ABORTED` if a worker stopped.
   */
  step(dt: number): Promise<void> {
    this.idle('step');
    checkTimeStep(dt);
    if (dt === 0) return Promise.resolve();
    const steps = this.lanes.map((lane) => this.stepLane(lane, dt));
    const pending = Promise.all(steps).then(() => { this.pending = null; }, (e: unknown) => { this.pending = null; throw e; });
    this.pending = pending;
    return pending;
  }

  private stepLane(lane: Lane, dt: number): Promise<void> {
    const commands = lane.commands;
    lane.commands = [];
    if (commands.length === 0 && lane.trees.length === 0) return Promise.resolve();
    // (A removed tree's place in its chunk is still copied, unread: holes cost their bytes only.)
    let io: ArrayBuffer | null = null;
    const layout = this.shared ? null : ioLayout(lane.chunks.map((c) => c.used));
    if (layout) {
      // Copy mode: the used part of every chunk's inputs and roots into the lane's buffer, which
      // goes and comes back with the outputs.
      io = lane.io && lane.io.byteLength === layout.bytes ? lane.io : new ArrayBuffer(layout.bytes);
      lane.io = null;  // (transferred: detached here until it comes back)
      const bytes = new Uint8Array(io);
      lane.chunks.forEach((c, k) => {
        bytes.set(new Uint8Array(c.buffers.inputs, 0, 28 * c.used.joints), layout.inputs[k]);
        bytes.set(new Uint8Array(c.buffers.roots, 0, 56 * c.used.trees), layout.roots[k]);
      });
    }
    const done = new Promise<Reply>((resolve) => { lane.resolve = resolve; });
    lane.worker!.post({ type: 'step', dt, commands, io }, io ? [io] : []);
    return done.then((reply) => {
      if (reply.type === 'failed') {
        const e = reply.error;
        throw poolError(e.code as PendulaErrorCode, e.message, e.field, e.value);
      }
      if (reply.type === 'stepped' && reply.io && layout) {
        lane.io = reply.io;
        lane.chunks.forEach((c, k) => {
          new Uint8Array(c.buffers.outputs, 0, 40 * c.used.joints).set(new Uint8Array(reply.io!, layout.outputs[k], 40 * c.used.joints));
        });
      }
    });
  }

  /**
   * Stops the workers and frees their worlds (and the calling thread's checking world). A step
   * under way is abandoned (its promise rejects with `DISPOSED`). Idempotent.
   */
  dispose(): void {
    if (this.dead) return;
    this.dead = true;
    for (const lane of this.lanes) {
      lane.worker?.terminate();
      lane.worker = null;
      for (const t of lane.trees) t.forget();
      lane.trees = [];
      const resolve = lane.resolve;
      lane.resolve = null;
      resolve?.({ type: 'failed', error: { code: 'DISPOSED', message: 'the pool was disposed during its step', field: undefined, value: undefined } });
    }
    if (!this.probeWorld.disposed) this.probeWorld.dispose();
  }

  declare [Symbol.dispose]: () => void;
}

// `using pool = await createWorldPool(...)` where the runtime has explicit resource management
// (the symbol's declaration is world.ts's).
const disposeSymbol = (Symbol as { dispose?: symbol }).dispose;
if (typeof disposeSymbol === 'symbol') Object.defineProperty(WorldPool.prototype, disposeSymbol, { value: WorldPool.prototype.dispose });

/**
 * A tree of a {@link WorldPool}: the inputs and outputs of a `Tree` as typed arrays, and its calls,
 * each checked at once and applied at the pool's next step.
 */
export class PooledTree {
  /** The pool that owns this tree. */
  readonly pool: WorldPool;
  /** Number of joints. */
  readonly jointCount: number;
  /** The index of the worker that steps it. */
  readonly worker: number;
  /** In: the animated local rotation of each joint, 4 floats (x, y, z, w) per joint (as `tree.localRotations`). */
  readonly localRotations: Float32Array;
  /** In: the animated offset of each joint, m, 3 per joint (as `tree.localOffsets`). */
  readonly localOffsets: Float32Array;
  /** Out: the deviated local rotations, 4 per joint, after the last step (as `tree.outputRotations`). */
  readonly outputRotations: Float32Array;
  /** Out: world positions of the mass points, 3 per joint (as `tree.tailPositions`). */
  readonly tailPositions: Float32Array;
  /** Out: world positions of the anchors, 3 per joint (as `tree.jointPositions`). */
  readonly jointPositions: Float32Array;
  private readonly root: Float64Array;
  private readonly lane: Lane;
  private readonly id: number;
  private readonly place: Place;
  private dead = false;

  /** @internal Use `pool.addTree()`. */
  constructor(pool: WorldPool, lane: Lane, worker: number, id: number, jointCount: number, views: TreeViews, place: Place) {
    this.pool = pool;
    this.lane = lane;
    this.worker = worker;
    this.id = id;
    this.jointCount = jointCount;
    this.root = views.root;
    this.localRotations = views.localRotations;
    this.localOffsets = views.localOffsets;
    this.outputRotations = views.outputRotations;
    this.tailPositions = views.tailPositions;
    this.jointPositions = views.jointPositions;
    this.place = place;
  }

  /** True after `dispose()` (of the tree or of its pool). */
  get disposed(): boolean { return this.dead; }

  private alive(): void {
    if (this.dead) throw poolError('DISPOSED', 'this tree was disposed');
    this.pool.alive();
  }

  /** @internal The pool was disposed. */
  forget(): void { this.dead = true; }

  /** @internal A checked root transform: 7 numbers of `from` at `at`. */
  setRoot(from: ArrayLike<number>, at: number): void {
    const r = this.root;
    for (let c = 0; c < 7; c++) r[c] = from[at + c]!;
  }

  /**
   * This frame's root transform: position (m, world) and unit rotation [x, y, z, w], as
   * `tree.setRootTransform` takes them (the same checks), read at the next step. Allocates nothing.
   */
  setRootTransform(position: Vec3, rotation: Quat): void {
    this.alive();
    this.pool.checker.setRootTransform(position, rotation);  // (its checks; the probe moves, harmlessly)
    put(this.root, 0, position, 3);
    put(this.root, 3, rotation, 4);
  }

  /** As `tree.perturb` (the same checks, at once), from the next step on. */
  perturb(joint: number, displacement: Vec3, options?: PerturbOptions): void {
    this.alive();
    checkJointIndex(joint, this.jointCount);
    const probe = this.pool.checker;
    probe.perturb(0, displacement, options);
    probe.reset();
    this.lane.commands.push({ op: 'perturb', id: this.id, joint, displacement: list(displacement, 3), options: options === undefined ? undefined : { ...options } });
  }

  /**
   * As `tree.teleport` (the same checks): the root moves there at the next step with no reaction,
   * and it is this frame's root transform too (the pool applies the calls before it reads the
   * roots: a World's teleport before its frame's `setRootTransform` to the same place).
   */
  teleport(position: Vec3, rotation: Quat): void {
    this.alive();
    this.pool.checker.teleport(position, rotation);
    put(this.root, 0, position, 3);
    put(this.root, 3, rotation, 4);
    this.lane.commands.push({ op: 'teleport', id: this.id, position: list(position, 3), rotation: list(rotation, 4) });
  }

  /** As `tree.reset`, at the next step. */
  reset(): void {
    this.alive();
    this.lane.commands.push({ op: 'reset', id: this.id });
  }

  /** As `tree.setJointParams` (the same checks of the parameters, at once), at the next step. */
  setJointParams(joint: number, params: JointParams): void {
    this.alive();
    checkJointIndex(joint, this.jointCount);
    const probe = this.pool.chain(joint + 1);  // (the joint's own index: the errors name it)
    const before = probe.getJointParams(joint);
    probe.setJointParams(joint, params);
    probe.setJointParams(joint, before);
    this.lane.commands.push({ op: 'params', id: this.id, joint, params: structuredClone(params) });
  }

  /**
   * Removes the tree from its worker's world at the next step. As a `Tree`'s, its views are then
   * another's to be: the next tree of the same size added to that worker takes its place in the
   * buffers. Drop them with the tree.
   */
  dispose(): void {
    if (this.dead) return;
    this.pool.idle('dispose a tree');
    this.dead = true;
    this.pool.removed(this, this.lane, this.id, this.place);
  }
}

/**
 * Starts a pool of `workers` workers, each with a world of `options.world` in its own instance of
 * `pendula`'s module (its memory is the worker's; `pendula` itself checks the pool's calls).
 * Dispose it when done: in Node its workers keep the process from exiting until then.
 * @throws PendulaError for bad options (as `createWorld` names them), `LOAD_FAILED` when a worker
 *   cannot start (a bundler that left `pool-worker.js` behind, a page whose policy forbids workers).
 */
export async function createWorldPool(pendula: Pendula, options: WorldPoolOptions = {}): Promise<WorldPool> {
  if (options === null || typeof options !== 'object') throw invalidArgument('options', 'an object { workers?, world?, shared? }', options);
  checkOptions(options, POOL_KEYS, 'options');
  const workers = options.workers ?? 2;
  if (typeof workers !== 'number' || !Number.isInteger(workers)) throw invalidArgument('workers', 'an integer in [1, 64]', workers);
  if (workers < 1 || workers > 64) throw poolError('OUT_OF_RANGE', `workers must be in [1, 64], got ${workers}`, 'workers', workers);
  const canShare = typeof SharedArrayBuffer !== 'undefined' && (isNode || (globalThis as { crossOriginIsolated?: boolean }).crossOriginIsolated === true);
  if (options.shared !== undefined && typeof options.shared !== 'boolean') throw invalidArgument('shared', 'a boolean', options.shared);
  if (options.shared === true && !canShare) {
    throw poolError('INVALID_ARGUMENT', 'shared: true needs SharedArrayBuffer, which a page has only when cross-origin isolated (COOP and COEP headers)', 'shared', true);
  }
  const shared = options.shared ?? canShare;
  const world = options.world ?? {};
  const module = pendula.module;
  if (!module) throw poolError('INVALID_ARGUMENT', 'this Pendula has no module to give the workers (load it with loadPendula)', 'pendula', pendula);
  const pool = new WorldPool(pendula, workers, shared, world);
  await pool.start(module, pendula.heap.debug, structuredClone(world));
  return pool;
}
