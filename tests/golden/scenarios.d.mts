import type { Pendula } from '@pendula/core';
/** Hash (hex) of every output after every frame of the single-pendulums scenario. */
export function runSinglePendulums(p: Pendula, frames: number): string;
/** Hash (hex) of every output after every frame of the trees scenario. */
export function runTrees(p: Pendula, frames: number): string;
/** Hash (hex) of the octopus scenario's outputs every 10th of `steps` frames. */
export function runOctopus(p: Pendula, steps: number): string;
