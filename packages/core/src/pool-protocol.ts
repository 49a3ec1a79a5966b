// What the pool (pool.ts, the page's or the main thread's side) and its workers (pool-worker.ts)
// say to each other, and where the trees' inputs and outputs sit.
import type { JointParams, PerturbOptions, TreeDef, Vec3, Quat, WorldOptions } from './types.js';

/**
 * A worker's trees live in chunks: three buffers each, for the root transforms (7 doubles per
 * tree slot), the inputs (7 floats per joint: a tree's animated local rotations, 4 per joint, then
 * its offsets, 3) and the outputs (10 floats per joint: output rotations 4, tail positions 3,
 * joint positions 3), trees one after the other. A worker copies a chunk's inputs into its core in
 * one block and its outputs out in one (pdl_World_SetInputs, pdl_World_GetOutputs), not tree by
 * tree. A tree keeps its place in its chunk (its views stay valid); a removed tree's place goes to
 * the next tree of the same size.
 */
export const CHUNK_JOINTS = 4096;  // joints a chunk holds (a larger tree gets a chunk of its own size)
export const CHUNK_TREES = 512;    // trees a chunk holds

export interface ChunkShape { joints: number; trees: number }
export interface ChunkBuffers { roots: ArrayBufferLike; inputs: ArrayBufferLike; outputs: ArrayBufferLike }

export function chunkBuffers(shape: ChunkShape, shared: boolean): ChunkBuffers {
  const make = (bytes: number) => (shared ? new SharedArrayBuffer(bytes) : new ArrayBuffer(bytes));
  return { roots: make(56 * shape.trees), inputs: make(28 * shape.joints), outputs: make(40 * shape.joints) };
}

/** Where a tree sits in its chunk: its root slot and its first joint. */
export interface Place { chunk: number; root: number; joint: number }

/** A tree's views of its chunk's buffers (the same on both sides). */
export interface TreeViews {
  root: Float64Array;
  localRotations: Float32Array;
  localOffsets: Float32Array;
  outputRotations: Float32Array;
  tailPositions: Float32Array;
  jointPositions: Float32Array;
}
export function treeViews(b: ChunkBuffers, place: Place, joints: number): TreeViews {
  const n = joints, i = 7 * place.joint, o = 10 * place.joint;
  return {
    root: new Float64Array(b.roots, 56 * place.root, 7),
    localRotations: new Float32Array(b.inputs, 4 * i, 4 * n),
    localOffsets: new Float32Array(b.inputs, 4 * (i + 4 * n), 3 * n),
    outputRotations: new Float32Array(b.outputs, 4 * o, 4 * n),
    tailPositions: new Float32Array(b.outputs, 4 * (o + 4 * n), 3 * n),
    jointPositions: new Float32Array(b.outputs, 4 * (o + 7 * n), 3 * n),
  };
}

/**
 * Copy mode: a worker's chunks travel in one buffer, chunk after chunk: its used inputs (28 bytes
 * per joint up to the last tree's end) and roots (56 per tree slot up to the last), then, after
 * every chunk's, their outputs (40 bytes per joint).
 */
export interface Used { joints: number; trees: number }
const pad8 = (bytes: number): number => (bytes + 7) & ~7;
export function ioLayout(used: readonly Used[]): { inputs: number[]; roots: number[]; outputs: number[]; bytes: number } {
  const inputs: number[] = [], roots: number[] = [], outputs: number[] = [];
  let at = 0;
  for (const u of used) {
    inputs.push(at);
    at = pad8(at + 28 * u.joints);
    roots.push(at);
    at += 56 * u.trees;
  }
  for (const u of used) {
    outputs.push(at);
    at += 40 * u.joints;
  }
  return { inputs, roots, outputs, bytes: at };
}

/** What the page asks a worker to do before its next step. */
export type Command =
  | { op: 'chunk'; index: number; shape: ChunkShape; buffers: ChunkBuffers | null }
  | { op: 'add'; id: number; def: TreeDef; place: Place }
  | { op: 'remove'; id: number }
  | { op: 'perturb'; id: number; joint: number; displacement: Vec3; options: PerturbOptions | undefined }
  | { op: 'teleport'; id: number; position: Vec3; rotation: Quat }
  | { op: 'reset'; id: number }
  | { op: 'params'; id: number; joint: number; params: JointParams };

/** Page to worker. */
export type Request =
  | { type: 'init'; module: WebAssembly.Module; world: WorldOptions; debug: boolean }
  /** The commands, then a step of dt (none when dt is 0). `io`: copy mode only (ioLayout). */
  | { type: 'step'; dt: number; commands: Command[]; io: ArrayBuffer | null };

/** A PendulaError as it crosses to the page. */
export interface ErrorData { code: string; message: string; field: string | undefined; value: unknown }

/** Worker to page. */
export type Reply =
  | { type: 'ready' }
  | { type: 'stepped'; io: ArrayBuffer | null; integrated: number }
  | { type: 'failed'; error: ErrorData };
