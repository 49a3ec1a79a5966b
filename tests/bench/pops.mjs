// What the fine steps buy on a benchmark scene: its 60 Hz frames under coupling 'tree' with the
// fine steps, with whole substeps (fineSteps: false) and under coupling 'joint', against the same
// frames stepped in substeps of 1/7200 s (maxStep; the fine motion). Prints, for each, the largest
// mass-point distance from the fine motion and the worst frame rotation excess: how far a joint's
// output rotation change in a frame exceeds 1.25x the fine motion's change over it plus 0.05 rad
// (issue 12's bound for pops; negative is within it). A measurement, not a test.
//
//   npm run build && node tests/bench/pops.mjs [scene] [--frames N]   (default octopus-reacting-145, 240)
import { loadPendula } from '../../packages/core/dist/index.js';
import { sceneByName } from './engine.mjs';
import { createReplay } from './wasm.mjs';

const argv = process.argv.slice(2);
let name = 'octopus-reacting-145', frames = 240;
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--frames') frames = Number(argv[++i]);
  else if (argv[i].startsWith('--')) throw new Error(`unknown argument '${argv[i]}'`);
  else name = argv[i];
}
if (!(Number.isInteger(frames) && frames > 1)) throw new Error(`--frames takes an integer > 1, got ${frames}`);

const pendula = await loadPendula();
const scene = await sceneByName(name);

/** The scene's first `frames` frames with these world options: every tree's rotations and mass points. */
function run(world) {
  const replay = createReplay(pendula, { ...scene, world: { ...scene.world, ...world } });
  const rotations = [], tails = [];
  for (let f = 0; f < frames; f++) {
    replay.frame(f);
    rotations.push(replay.trees.map((t) => Float32Array.from(t.outputRotations)));
    tails.push(replay.trees.map((t) => Float32Array.from(t.tailPositions)));
  }
  replay.dispose();
  return { rotations, tails };
}

/** The angle between unit quaternions a[i..] and b[i..], rad. */
const angle = (a, b, i) => 2 * Math.acos(Math.min(1, Math.abs(a[i] * b[i] + a[i + 1] * b[i + 1] + a[i + 2] * b[i + 2] + a[i + 3] * b[i + 3])));

const fine = run({ maxStep: 1 / 7200, maxSubsteps: 200 });
console.log(`${name}, ${frames} frames at ${Math.round(1 / scene.dt)} Hz against substeps of 1/7200 s:`);
for (const [label, world] of [["'tree', fine steps", {}], ["'tree', whole substeps", { fineSteps: false }], ["'joint'", { coupling: 'joint' }]]) {
  const coarse = run(world);
  let distance = 0, excess = -Infinity, where = '';
  for (let f = 0; f < frames; f++) {
    for (let t = 0; t < coarse.tails[f].length; t++) {
      const c = coarse.tails[f][t], g = fine.tails[f][t];
      for (let i = 0; i < c.length; i += 3) distance = Math.max(distance, Math.hypot(c[i] - g[i], c[i + 1] - g[i + 1], c[i + 2] - g[i + 2]));
      if (f === 0) continue;
      const c0 = coarse.rotations[f - 1][t], c1 = coarse.rotations[f][t], g0 = fine.rotations[f - 1][t], g1 = fine.rotations[f][t];
      for (let i = 0; i < c1.length; i += 4) {
        const e = angle(c1, c0, i) - (1.25 * angle(g1, g0, i) + 0.05);
        if (e > excess) { excess = e; where = `tree ${t} joint ${i / 4}, frame ${f}: ${angle(c1, c0, i).toFixed(3)} against ${angle(g1, g0, i).toFixed(3)}`; }
      }
    }
  }
  console.log(`  ${label.padEnd(24)} distance ${(1000 * distance).toFixed(2)} mm, worst rotation excess ${excess >= 0 ? '+' : ''}${excess.toFixed(3)} rad (${where})`);
}
