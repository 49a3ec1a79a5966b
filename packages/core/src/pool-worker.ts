// A worker of a WorldPool (pool.ts): it owns one world of the pool's trees, in its own instance of
// the core, and steps it when the page asks, reading each tree's inputs from its buffer and
// writing its outputs there (a SharedArrayBuffer; or, where the page is not cross-origin
// isolated, one buffer of all its trees that travels to the worker and back each step). Runs as
// a Web Worker (module) in browsers and as a worker_threads worker in Node.
import { instantiate } from './load.js';
import { treeLayout, treeViews, type Command, type ErrorData, type Reply, type Request, type TreeLayout, type TreeViews } from './pool-protocol.js';
import { PendulaError } from './errors.js';
import type { World, Tree } from './world.js';

interface Port {
  post(reply: Reply, transfer?: ArrayBuffer[]): void;
}

interface Slot {
  tree: Tree;
  joints: number;
  layout: TreeLayout;
  views: TreeViews | null;  // on the tree's SharedArrayBuffer (null in copy mode)
  // The tree's inputs and outputs as one block each, in its buffer (shared mode) and in the core's
  // memory (made again when that memory grows), when the core lays them out as the buffer does.
  // (As doubles: a copy out of a SharedArrayBuffer goes element by element, and doubles are the
  // fewest elements: 8x fewer than bytes. The blocks are 16-byte aligned and padded.)
  sharedIn: Float64Array | null;
  sharedOut: Float64Array | null;
  memory: ArrayBuffer | null;
  coreIn: Float64Array | null;
  coreOut: Float64Array | null;
}

let world: World | null = null;
const slots = new Map<number, Slot>();
let order: Slot[] = [];           // the worker's trees, in the order the page packs them
let trees: Tree[] = [];           // the same, for setRootTransforms
let transforms = new Float64Array(0);
const stats = { integratedJoints: 0, awakeTrees: 0, sleepingTrees: 0, substeps: 0, requestedSubsteps: 0, contacts: 0 };

function errorData(e: unknown): ErrorData {
  if (e instanceof PendulaError) return { code: e.code, message: e.message, field: e.field, value: typeof e.value === 'number' || typeof e.value === 'string' ? e.value : String(e.value) };
  return { code: 'ABORTED', message: `a pool worker failed: ${(e as Error)?.message ?? String(e)}`, field: undefined, value: undefined };
}

function slot(id: number): Slot {
  const s = slots.get(id);
  if (!s) throw new PendulaError('INVALID_HANDLE', `a pool worker has no tree ${id} (a bug of @pendula/core: please report it)`);
  return s;
}

function reorder(): void {
  order = [...slots.values()];
  trees = order.map((s) => s.tree);
  transforms = new Float64Array(7 * trees.length);
}

function apply(c: Command): void {
  const w = world!;
  switch (c.op) {
    case 'add': {
      const tree = w.addTree(c.def);
      const joints = tree.jointCount, layout = treeLayout(joints);
      const s: Slot = { tree, joints, layout, views: null, sharedIn: null, sharedOut: null, memory: null, coreIn: null, coreOut: null };
      if (c.buffer) {
        s.views = treeViews(c.buffer, joints);
        s.sharedIn = new Float64Array(c.buffer, layout.inputs, padded(layout.inputBytes) / 8);
        s.sharedOut = new Float64Array(c.buffer, layout.outputs, padded(layout.outputBytes) / 8);
      }
      slots.set(c.id, s);
      reorder();
      break;
    }
    case 'remove': {
      slot(c.id).tree.dispose();
      slots.delete(c.id);
      reorder();
      break;
    }
    default: {
      // A call on a tree the page disposed after it: nothing to do (it would have changed a tree
      // no one reads).
      const s = slots.get(c.id);
      if (!s) break;
      if (c.op === 'perturb') s.tree.perturb(c.joint, c.displacement, c.options);
      else if (c.op === 'teleport') s.tree.teleport(c.position, c.rotation);
      else if (c.op === 'reset') s.tree.reset();
      else s.tree.setJointParams(c.joint, c.params);
    }
  }
}

/** Bytes rounded up to 16: the blocks with their padding (the core's arrays are 16-byte aligned too). */
const padded = (bytes: number): number => (bytes + 15) & ~15;

/**
 * The tree's inputs and outputs as blocks of the core's memory, when the core lays them out as
 * the buffer does (it does: tree.cc's carve; checked, and copied array by array if not).
 */
function coreBlocks(s: Slot): boolean {
  const t = s.tree, n = s.joints, l = s.layout;
  const rotations = t.localRotations;  // (a view of the core's memory as it is now)
  if (s.memory === rotations.buffer) return s.coreIn !== null;
  s.memory = rotations.buffer as ArrayBuffer;
  const inAt = rotations.byteOffset, outAt = t.outputRotations.byteOffset;
  const same = t.localOffsets.byteOffset === inAt + 16 * n &&
    t.tailPositions.byteOffset === outAt + 16 * n &&
    t.jointPositions.byteOffset === outAt + l.outputBytes - 12 * n;
  s.coreIn = same ? new Float64Array(s.memory, inAt, padded(l.inputBytes) / 8) : null;
  s.coreOut = same ? new Float64Array(s.memory, outAt, padded(l.outputBytes) / 8) : null;
  return same;
}

/**
 * Copies each tree's inputs into the core, steps, copies the outputs out. (In copy mode the views
 * of `io` are made anew each step: a transferred buffer arrives as a new object.)
 */
function step(dt: number, commands: Command[], io: ArrayBuffer | null): number {
  const w = world!;
  // The trees added and removed first (the page packed `io` in the order that leaves), then this
  // frame's animation, then the other calls (a teleport or a reset poses the tree with it, as a
  // Tree's does after the page wrote its views), then the roots, as the page set them last.
  for (const c of commands) if (c.op === 'add' || c.op === 'remove') apply(c);
  let at = 0;
  for (let k = 0; k < order.length; k++) {
    const s = order[k]!;
    if (s.sharedIn && coreBlocks(s)) {
      s.coreIn!.set(s.sharedIn);
    } else {
      const v = s.views ?? treeViews(io!, s.joints, at);
      s.tree.localRotations.set(v.localRotations);
      s.tree.localOffsets.set(v.localOffsets);
    }
    at += s.layout.bytes;
  }
  for (const c of commands) if (c.op !== 'add' && c.op !== 'remove') apply(c);
  at = 0;
  for (let k = 0; k < order.length; k++) {
    const s = order[k]!;
    const root = s.views ? s.views.root : new Float64Array(io!, at, 7);
    for (let c = 0; c < 7; c++) transforms[7 * k + c] = root[c]!;
    at += s.layout.bytes;
  }
  if (order.length) w.setRootTransforms(trees, transforms);
  if (dt > 0) w.step(dt);
  writeOutputs(io);
  return dt > 0 ? w.stats(stats).integratedJoints : 0;
}

/** Each tree's outputs into its buffer (copy mode: into `io`, tree after tree). */
function writeOutputs(io: ArrayBuffer | null): void {
  let at = 0;
  for (const s of order) {
    if (s.sharedOut && coreBlocks(s)) {
      s.sharedOut.set(s.coreOut!);
    } else {
      const v = s.views ?? treeViews(io!, s.joints, at);
      v.outputRotations.set(s.tree.outputRotations);
      v.tailPositions.set(s.tree.tailPositions);
      v.jointPositions.set(s.tree.jointPositions);
    }
    at += s.layout.bytes;
  }
}

async function handle(port: Port, request: Request): Promise<void> {
  try {
    if (request.type === 'init') {
      const pendula = await instantiate({ wasm: request.module, debug: request.debug }, () => request.module, '');
      world = pendula.createWorld(request.world);
      port.post({ type: 'ready' });
      return;
    }
    const integrated = step(request.dt, request.commands, request.io);
    port.post({ type: 'stepped', io: request.io, integrated }, request.io ? [request.io] : []);
  } catch (e) {
    port.post({ type: 'failed', error: errorData(e) }, []);
  }
}

// Requests are handled one at a time, in order (init is asynchronous).
let queue: Promise<void> = Promise.resolve();
function listen(port: Port, on: (listener: (request: Request) => void) => void): void {
  on((request) => { queue = queue.then(() => handle(port, request)); });
}

declare const self: { postMessage(m: unknown, t?: ArrayBuffer[]): void; onmessage: ((e: { data: Request }) => void) | null } | undefined;
const isBrowserWorker = typeof self !== 'undefined' && typeof (globalThis as { WorkerGlobalScope?: unknown }).WorkerGlobalScope !== 'undefined';
if (isBrowserWorker) {
  listen({ post: (reply, transfer) => self!.postMessage(reply, transfer ?? []) }, (listener) => { self!.onmessage = (e) => listener(e.data); });
} else {
  const name = 'node:worker_threads';
  const { parentPort } = (await import(/* @vite-ignore */ /* webpackIgnore: true */ name)) as typeof import('node:worker_threads');
  if (parentPort) {
    listen({ post: (reply, transfer) => parentPort.postMessage(reply, transfer ?? []) }, (listener) => parentPort.on('message', listener));
  }
}
