import type { Pendula } from '@pendula/core';
import type { Scene } from './scene.d.mts';
/** reacting: joint-steps integrated over joints x substeps in the check frames. */
export interface WasmResult { engine: 'wasm'; name: string; joints: number; frames_timed: number; median_us: number; p95_us: number; reacting: number; hash: string }
/** batchRoots: the root transforms in one world.setRootTransforms call a frame (the same hash). */
export function runWasm(scene: Scene, options?: { seconds?: number; checkFrames?: number; warmup?: number; pendula?: Pendula; batchRoots?: boolean }): Promise<WasmResult>;
