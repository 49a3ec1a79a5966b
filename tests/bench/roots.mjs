// Setting the root transforms of a crowd: one tree.setRootTransform per tree against one
// world.setRootTransforms for all, side by side in one process (the two take turns, three rounds;
// each round's figure is the median of 15 batches). Prints the microseconds per frame of each and
// their ratio. A benchmark, not a test.
//
//   npm run build && node tests/bench/roots.mjs [N ...]       (default: 100 1000 10000 trees)
import { loadPendula } from '../../packages/core/dist/index.js';

const sizes = process.argv.slice(2).map(Number);
const pendula = await loadPendula();
for (const n of sizes.length ? sizes : [100, 1000, 10000]) {
  if (!(Number.isInteger(n) && n > 0)) throw new Error(`a number of trees, got ${n}`);
  const world = pendula.createWorld();
  const trees = Array.from({ length: n }, () => world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0] }] }));
  const transforms = new Float64Array(7 * n);
  for (let k = 0; k < n; k++) transforms.set([0.001 * k, 0, 0, 0, 0, 0, 1], 7 * k);
  const position = [0, 0, 0], rotation = [0, 0, 0, 1];
  const perTree = () => {
    for (let k = 0; k < n; k++) {
      position[0] = transforms[7 * k];
      trees[k].setRootTransform(position, rotation);
    }
  };
  const batch = () => world.setRootTransforms(trees, transforms);
  const time = (fn) => {
    const reps = Math.max(20, Math.round(2e5 / n));
    for (let i = 0; i < reps; i++) fn();  // warm-up
    const samples = [];
    for (let b = 0; b < 15; b++) {
      const t0 = performance.now();
      for (let i = 0; i < reps; i++) fn();
      samples.push(((performance.now() - t0) * 1000) / reps);
    }
    return samples.sort((x, y) => x - y)[7];
  };
  const each = [], one = [];
  for (let round = 0; round < 3; round++) { each.push(time(perTree)); one.push(time(batch)); }
  const median = (v) => v.sort((x, y) => x - y)[1];
  console.log(`${n} trees: one setRootTransform per tree ${median(each).toFixed(1)} us, one setRootTransforms ${median(one).toFixed(1)} us (${(median(each) / median(one)).toFixed(1)}x)`);
  world.dispose();
}
