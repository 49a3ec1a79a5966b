// A worker of a WorldPool (pool.ts): it owns one world of the pool's trees, in its own instance of
// the core, and steps it when the page asks: each chunk of trees (pool-protocol.ts) copied into the
// core in one block, the step, the outputs copied out in one block. The chunks are
// SharedArrayBuffers, or, where the page is not cross-origin isolated, one buffer of them all that
// travels to the worker and back each step. Runs as a Web Worker (module) in browsers and as a
// worker_threads worker in Node.
import { instantiate } from './load.js';
import { ioLayout, type ChunkBuffers, type ChunkShape, type Command, type ErrorData, type Place, type Reply, type Request, type Used } from './pool-protocol.js';
import { PendulaError } from './errors.js';
import type { Heap } from './heap.js';
import type { World, Tree } from './world.js';

interface Port {
  post(reply: Reply, transfer?: ArrayBuffer[]): void;
}

interface Member { id: number; tree: Tree; place: Place }

/** A chunk as the worker holds it: its trees, its staging in the core's memory, its buffers. */
interface Chunk {
  shape: ChunkShape;
  used: Used;               // up to the end of its last tree (holes included)
  members: Member[];        // its live trees
  stale: boolean;           // members changed: the ids and offsets below are written again
  ids: number; atIn: number; atOut: number;      // the core's: tree ids, input/root and output offsets
  inputs: number; roots: number; outputs: number; // the core's staging of the chunk's buffers
  shared: ChunkBuffers | null;
  // Views of the shared buffers' used parts (made again when `used` grows).
  sharedIn: Float32Array | null; sharedRoots: Float64Array | null; sharedOut: Float32Array | null;
}

let world: World | null = null;
let heap: Heap | null = null;
let worldId = 0;
const members = new Map<number, { chunk: Chunk; member: Member }>();
const chunks: Chunk[] = [];
const stats = { integratedJoints: 0, awakeTrees: 0, sleepingTrees: 0, substeps: 0, requestedSubsteps: 0, contacts: 0 };
// The core's memory as floats and doubles (made again when it grows).
let memory: ArrayBuffer | null = null;
let f32 = new Float32Array(0), f64 = new Float64Array(0), i32 = new Int32Array(0);

function views(): void {
  const buffer = heap!.memoryBuffer;
  if (buffer === memory) return;
  memory = buffer;
  f32 = new Float32Array(buffer);
  f64 = new Float64Array(buffer);
  i32 = new Int32Array(buffer);
}

function alloc(bytes: number): number {
  const p = heap!.exports.pdl_Alloc(Math.max(8, bytes));
  if (!p) throw new PendulaError('OUT_OF_MEMORY', `a pool worker could not allocate ${bytes} bytes of staging`);
  return p;
}

function errorData(e: unknown): ErrorData {
  if (e instanceof PendulaError) return { code: e.code, message: e.message, field: e.field, value: typeof e.value === 'number' || typeof e.value === 'string' ? e.value : String(e.value) };
  return { code: 'ABORTED', message: `a pool worker failed: ${(e as Error)?.message ?? String(e)}`, field: undefined, value: undefined };
}

function sharedViews(c: Chunk): void {
  if (!c.shared) return;
  c.sharedIn = new Float32Array(c.shared.inputs, 0, 7 * c.used.joints);
  c.sharedRoots = new Float64Array(c.shared.roots, 0, 7 * c.used.trees);
  c.sharedOut = new Float32Array(c.shared.outputs, 0, 10 * c.used.joints);
}

function apply(c: Command): void {
  const w = world!;
  switch (c.op) {
    case 'chunk': {
      const s = c.shape;
      const chunk: Chunk = {
        shape: s, used: { joints: 0, trees: 0 }, members: [], stale: true,
        ids: alloc(4 * s.trees), atIn: alloc(8 * s.trees), atOut: alloc(4 * s.trees),
        inputs: alloc(28 * s.joints), roots: alloc(56 * s.trees), outputs: alloc(40 * s.joints),
        shared: c.buffers, sharedIn: null, sharedRoots: null, sharedOut: null,
      };
      chunks[c.index] = chunk;
      break;
    }
    case 'add': {
      const tree = w.addTree(c.def);
      const chunk = chunks[c.place.chunk]!;
      const member = { id: c.id, tree, place: c.place };
      chunk.members.push(member);
      chunk.stale = true;
      const u = chunk.used;
      const end = { joints: Math.max(u.joints, c.place.joint + tree.jointCount), trees: Math.max(u.trees, c.place.root + 1) };
      if (end.joints !== u.joints || end.trees !== u.trees) { chunk.used = end; sharedViews(chunk); }
      members.set(c.id, { chunk, member });
      break;
    }
    case 'remove': {
      const m = members.get(c.id);
      if (!m) throw new PendulaError('INVALID_HANDLE', `a pool worker has no tree ${c.id} (a bug of @pendula/core: please report it)`);
      m.member.tree.dispose();
      m.chunk.members.splice(m.chunk.members.indexOf(m.member), 1);
      m.chunk.stale = true;
      members.delete(c.id);
      break;
    }
    default: {
      // A call on a tree the page disposed after it: nothing to do (it would have changed a tree
      // no one reads).
      const m = members.get(c.id);
      if (!m) break;
      const t = m.member.tree;
      if (c.op === 'perturb') t.perturb(c.joint, c.displacement, c.options);
      else if (c.op === 'teleport') t.teleport(c.position, c.rotation);
      else if (c.op === 'reset') t.reset();
      else t.setJointParams(c.joint, c.params);
    }
  }
}

/** The chunk's tree ids and offsets into the core's memory, when its members changed. */
function index(c: Chunk): void {
  if (!c.stale) return;
  views();
  c.members.forEach((m, k) => {
    i32[(c.ids >> 2) + k] = m.tree.handle;
    i32[(c.atIn >> 2) + 2 * k] = 7 * m.place.joint;
    i32[(c.atIn >> 2) + 2 * k + 1] = 7 * m.place.root;
    i32[(c.atOut >> 2) + k] = 10 * m.place.joint;
  });
  c.stale = false;
}

function check(status: number): void {
  if (status !== 0) throw heap!.lastError({ entryArray: 'trees' });
}

/**
 * The trees added and removed first (the page's order of chunks and places is the worker's),
 * then this frame's animation, then the other calls in order (a teleport or a reset poses the
 * tree with it, as a Tree's does after the page wrote its views), then the roots, as the page set
 * them last; the step; the outputs.
 */
function step(dt: number, commands: Command[], io: ArrayBuffer | null): number {
  const w = world!, x = heap!.exports;
  for (const c of commands) if (c.op === 'chunk' || c.op === 'add' || c.op === 'remove') apply(c);
  const layout = io ? ioLayout(chunks.map((c) => c.used)) : null;
  for (const c of chunks) index(c);
  views();
  chunks.forEach((c, k) => {
    if (!c.members.length) return;
    if (c.sharedIn) {
      f32.set(c.sharedIn, c.inputs >> 2);
      f64.set(c.sharedRoots!, c.roots >> 3);
    } else {
      f32.set(new Float32Array(io!, layout!.inputs[k], 7 * c.used.joints), c.inputs >> 2);
      f64.set(new Float64Array(io!, layout!.roots[k], 7 * c.used.trees), c.roots >> 3);
    }
    check(x.pdl_World_SetInputs(worldId, c.ids, c.members.length, c.atIn, c.inputs, 0));
  });
  for (const c of commands) if (c.op !== 'chunk' && c.op !== 'add' && c.op !== 'remove') apply(c);
  for (const c of chunks) if (c.members.length) check(x.pdl_World_SetInputs(worldId, c.ids, c.members.length, c.atIn, 0, c.roots));
  if (dt > 0) w.step(dt);
  views();
  chunks.forEach((c, k) => {
    if (!c.members.length) return;
    check(x.pdl_World_GetOutputs(worldId, c.ids, c.members.length, c.atOut, c.outputs));
    const out = f32.subarray(c.outputs >> 2, (c.outputs >> 2) + 10 * c.used.joints);
    if (c.sharedOut) c.sharedOut.set(out);
    else new Float32Array(io!, layout!.outputs[k], 10 * c.used.joints).set(out);
  });
  return dt > 0 ? w.stats(stats).integratedJoints : 0;
}

async function handle(port: Port, request: Request): Promise<void> {
  try {
    if (request.type === 'init') {
      const pendula = await instantiate({ wasm: request.module, debug: request.debug }, () => request.module, '');
      world = pendula.createWorld(request.world);
      heap = world.heap;
      worldId = world.alive();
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
