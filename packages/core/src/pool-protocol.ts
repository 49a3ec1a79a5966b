// What the pool (pool.ts, the page's or the main thread's side) and its workers (pool-worker.ts)
// say to each other, and where a tree's inputs and outputs sit in its buffer.
import type { JointParams, PerturbOptions, TreeDef, Vec3, Quat, WorldOptions } from './types.js';

/**
 * A tree's buffer, bytes: its root transform (7 doubles: position, rotation; 64 bytes with
 * padding), then its inputs as floats, which the page writes: animated local rotations (4 per
 * joint) and offsets (3); then its outputs, which the worker writes after each step: output
 * rotations (4), tail positions (3) and joint positions (3). Each array starts 16-byte aligned,
 * as the core lays out the same arrays in a tree's block (tree.cc's carve: local_in, offset_in,
 * local_out, tail_pos, joint_pos, one after the other), so that a worker copies a tree's inputs in
 * and its outputs out in one block each.
 */
const pad = (bytes: number): number => (bytes + 15) & ~15;
export interface TreeLayout {
  joints: number;
  inputs: number;       // byte offset of the inputs (local rotations, then offsets)
  inputBytes: number;   // their length, padding between them included
  outputs: number;      // byte offset of the outputs (rotations, tail positions, joint positions)
  outputBytes: number;
  bytes: number;        // the whole buffer
}
export function treeLayout(joints: number): TreeLayout {
  const n = joints;
  const inputs = 64, inputBytes = 16 * n + 12 * n;
  const outputs = pad(inputs + inputBytes), outputBytes = 16 * n + pad(12 * n) + 12 * n;
  return { joints: n, inputs, inputBytes, outputs, outputBytes, bytes: pad(outputs + outputBytes) };
}
export function treeBytes(joints: number): number {
  return treeLayout(joints).bytes;
}

/** The views of a tree's buffer (the same on both sides). */
export interface TreeViews {
  root: Float64Array;
  localRotations: Float32Array;
  localOffsets: Float32Array;
  outputRotations: Float32Array;
  tailPositions: Float32Array;
  jointPositions: Float32Array;
}
export function treeViews(buffer: ArrayBufferLike, joints: number, byteOffset = 0): TreeViews {
  const n = joints, l = treeLayout(n), at = byteOffset;
  return {
    root: new Float64Array(buffer, at, 7),
    localRotations: new Float32Array(buffer, at + l.inputs, 4 * n),
    localOffsets: new Float32Array(buffer, at + l.inputs + 16 * n, 3 * n),
    outputRotations: new Float32Array(buffer, at + l.outputs, 4 * n),
    tailPositions: new Float32Array(buffer, at + l.outputs + 16 * n, 3 * n),
    jointPositions: new Float32Array(buffer, at + l.outputs + 16 * n + pad(12 * n), 3 * n),
  };
}

/** What the page asks a worker to do to a tree before its next step. */
export type Command =
  | { op: 'add'; id: number; def: TreeDef; buffer: SharedArrayBuffer | null }
  | { op: 'remove'; id: number }
  | { op: 'perturb'; id: number; joint: number; displacement: Vec3; options: PerturbOptions | undefined }
  | { op: 'teleport'; id: number; position: Vec3; rotation: Quat }
  | { op: 'reset'; id: number }
  | { op: 'params'; id: number; joint: number; params: JointParams };

/** Page to worker. */
export type Request =
  | { type: 'init'; module: WebAssembly.Module; world: WorldOptions; debug: boolean }
  /**
   * The commands, then a step of dt (none when dt is 0). `io` (copy mode only): every tree's
   * buffer, one after the other in the worker's order, inputs filled; it comes back with the
   * outputs.
   */
  | { type: 'step'; dt: number; commands: Command[]; io: ArrayBuffer | null };

/** A PendulaError as it crosses to the page. */
export interface ErrorData { code: string; message: string; field: string | undefined; value: unknown }

/** Worker to page. */
export type Reply =
  | { type: 'ready' }
  | { type: 'stepped'; io: ArrayBuffer | null; integrated: number }
  | { type: 'failed'; error: ErrorData };
