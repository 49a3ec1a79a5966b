// The deepest penetration of the colliders-292 benchmark scene (docs/performance.md and
// "Colliders"): its hair and secondary joints against its 16 body capsules over 600 frames of the
// bench loop (walking, hit twice a cycle). Run after `npm run build`: node scripts/colliders-penetration.mjs
import { loadPendula } from '@pendula/core';
import { createReplay } from '../tests/bench/wasm.mjs';
import { buildScene } from '../tests/bench/scenes.mjs';
const p = await loadPendula();
const scene = buildScene('colliders-292');
const r = createReplay(p, scene);
const tree = r.trees[0];
const caps = scene.colliders.map((c) => ({ joint: c.joint, R: c.options.radius, sphere: c.options.shape === 'sphere', group: c.options.group ?? 0 }));
const J = tree.jointCount;
const seg = (p0, p1, q0, q1) => { // sampled segment distance
  let best = Infinity;
  for (let i = 0; i <= 20; i++) {
    const t = i / 20, x = [0, 1, 2].map((k) => p0[k] + (p1[k] - p0[k]) * t);
    const d = [0, 1, 2].map((k) => q1[k] - q0[k]), dd = d[0] ** 2 + d[1] ** 2 + d[2] ** 2;
    const u = dd > 0 ? Math.min(1, Math.max(0, ((x[0] - q0[0]) * d[0] + (x[1] - q0[1]) * d[1] + (x[2] - q0[2]) * d[2]) / dd)) : 0;
    best = Math.min(best, Math.hypot(...[0, 1, 2].map((k) => x[k] - (q0[k] + d[k] * u))));
  }
  return best;
};
let worst = -Infinity, worstFrame = -1, inContact = 0, worstJoint = -1, worstCap = -1, worstIn = false;
for (let f = 0; f < 600; f++) {
  r.frame(f);
  const a = tree.jointPositions, b = tree.tailPositions;
  const P = (arr, i) => [arr[3 * i], arr[3 * i + 1], arr[3 * i + 2]];
  for (const c of caps) {
    const q0 = P(a, c.joint), q1 = P(b, c.joint);
    const [c0, c1] = c.sphere ? [[0, 1, 2].map((k) => (q0[k] + q1[k]) / 2), [0, 1, 2].map((k) => (q0[k] + q1[k]) / 2)] : [q0, q1];
    for (let j = 54; j < J; j++) {
      if (!((scene.trees[0].joints[j].collisionMask >>> c.group) & 1)) continue;  // they do not collide
      // A bar whose anchor is inside the capsule is attached inside it (the tail on the hips, the
      // ponytail on the head): only its mass point is measured then.
      const anchorIn = c.R + 0.008 - seg(P(a, j), P(a, j), c0, c1) > 0;
      const pen = c.R + 0.008 - (anchorIn ? seg(P(b, j), P(b, j), c0, c1) : seg(P(a, j), P(b, j), c0, c1));
      if (pen > worst) { worst = pen; worstFrame = f; worstJoint = j; worstCap = c.joint; worstIn = anchorIn; }
    }
  }
  inContact = Math.max(inContact, r.world.stats().contacts);
}
console.log(`colliders-292, 600 frames at 60 Hz: deepest penetration of a hair or secondary joint's bar into a body capsule ${(worst * 1000).toFixed(3)} mm (frame ${worstFrame}, joint ${worstJoint} against the capsule on joint ${worstCap}, anchor inside: ${worstIn}); up to ${inContact} joints in contact in a step`);
