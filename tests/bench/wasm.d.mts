import type { Pendula } from '@pendula/core';
import type { Scene } from './scene.d.mts';
export interface WasmResult { engine: 'wasm'; name: string; joints: number; frames_timed: number; median_us: number; p95_us: number; hash: string }
export function runWasm(scene: Scene, options?: { seconds?: number; checkFrames?: number; warmup?: number; pendula?: Pendula }): Promise<WasmResult>;
