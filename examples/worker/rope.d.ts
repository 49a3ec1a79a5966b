// Types of rope.js, for the e2e test that runs the same scene in Node (tests/e2e/worker.test.ts).
import type { JointDef, Tree, Vec3, World } from '@pendula/core';

export function ropeJoints(segments?: number): JointDef[];
export function addRope(world: World, segments?: number): Tree;
export const FIRST_HIT: { readonly joint: number; readonly push: Vec3; readonly duration: number };
