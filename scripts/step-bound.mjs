// The cost of one step against the world's substep bound (docs/reliability.md, "Limits"): a 100,000-joint chain,
// every joint with inertia 1 and its root moved each step, maxStep 1e-4, stepped by 0.01 and 0.1 s
// under the default maxSubsteps (64) and under 10,000 (unbounded for dt <= 1 s).
// Run after `npm run build`: node scripts/step-bound.mjs
import { loadPendula } from '@pendula/core';

const pendula = await loadPendula();
const n = 100000;
const joints = [];
for (let i = 0; i < n; i++) joints.push({ parent: i - 1, offset: [0, i ? -0.01 : 0, 0], tail: [0, -0.01, 0], inertia: 1 });
for (const maxSubsteps of [64, 10000]) {
  const world = pendula.createWorld({ maxStep: 1e-4, maxSubsteps, sleep: false });
  const tree = world.addTree({ joints });
  world.step(0.01);
  let x = 0;
  for (const dt of [0.01, 0.1]) {
    tree.setRootTransform([(x += 0.3), 0, 0], [0, 0, 0, 1]);
    const t0 = performance.now();
    world.step(dt);
    const s = world.stats();
    console.log(`maxSubsteps ${maxSubsteps}: step(${dt}) ${((performance.now() - t0) / 1000).toFixed(2)} s, ` +
      `${s.substeps} substeps (maxStep asked for ${s.requestedSubsteps}), ${s.integratedJoints} joint integrations`);
  }
  world.dispose();
}
