import type { JointDef } from '@pendula/core';
/** A character-like skeleton of 54 joints, parents first (see skeleton.mjs). */
export function skeleton54(options?: { inertia?: boolean; parentForearms?: boolean; bend?: number }): JointDef[];
