import type { ClothOptions, JointDef, WorldOptions } from '@pendula/core';
/** A benchmark scene (SCENES.md). */
export interface Scene {
  name: string;
  note?: string;
  dt: number;
  frames: number;
  world: WorldOptions;
  clips: { joints: number; rotations: Float32Array | number[]; root: Float64Array | number[] }[];
  trees: { joints: JointDef[]; rootPosition: number[]; clip: number; phase: number }[];
  events: { frame: number; tree: number; joint: number; delta: number[]; duration: number }[];
  cloths: { options: ClothOptions; pokes: { frame: number; point: number[]; delta: number[]; radius: number }[] }[];
  checkFrames?: number;
}
