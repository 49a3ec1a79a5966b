// Types of scene.js, for the e2e test (tests/e2e/pool.test.ts) that runs the same scene in Node.
import type { TreeDef } from '@pendula/core';

export declare const ROPES: number;
export declare const FRAMES: number;
export declare function ropeDef(k: number): TreeDef;
export declare function roots(f: number, out: Float64Array): Float64Array;
export declare function firstHit(k: number): { joint: number; push: [number, number, number]; duration: number };
