// The recorded scenarios of wasm/tests/golden_test.cc, step for step through the TypeScript API,
// as one plain module for every runner: Node (tests/core/golden.test.ts) and Chromium
// (tests/e2e/demo.test.ts). Each takes a loaded Pendula and returns the FNV-1a hash (hex) of all
// outputs after every frame; tests/golden/scenarios.json holds the native build's constants.
// Inputs use only +, -, *, /, sqrt and % in double, which every runtime rounds identically.
function fnv(h, v) {
  const bytes = new Uint8Array(v.buffer, v.byteOffset, v.byteLength);
  for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i], 16777619) >>> 0;
  return h;
}
function hashTrees(h, trees) {
  for (const t of trees) {
    for (const v of [t.outputRotations, t.tailPositions, t.jointPositions, t.errors, t.rates]) h = fnv(h, v);
  }
  return h;
}
function runSinglePendulums(p, frames) {
  const worlds = [
    p.createWorld(),
    p.createWorld({ integrator: "verlet", settling: "paper", tolerance: 0.02, maxStep: 1 / 60 })
  ];
  const base = [[0, 0, 0], [1e3, 0, -2e3], [-1, 2, 0]];
  const defs = [
    { parent: -1, offset: [0, 0.1, 0], tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.2 },
    { parent: -1, offset: [0, 0, 0], tail: [0.3, -0.4, 0.1], settlingTime: 0.3, dampingRatio: 1 },
    { parent: -1, offset: [0.2, 0, 0], tail: [0, 0, 1], settlingTime: 0.8, dampingRatio: 1.5, maxAngle: 1, targetSpace: "parent" }
  ];
  const trees = worlds.map((w) => defs.map((d, k) => w.addTree({ joints: [d], rootPosition: base[k] })));
  const q = [0, 0, 0, 0], r = [0, 0, 0, 0], pos = [0, 0, 0];
  let h = 2166136261;
  for (let f = 0; f < frames; f++) {
    const dt = f % 7 === 6 ? 0.05 : 1 / 60;
    for (let w = 0; w < 2; w++) {
      for (let k = 0; k < 3; k++) {
        const u = f % 97 / 97 - 0.5 + 0.1 * k, v = f % 53 / 53 - 0.5;
        q[0] = 0.3 * u;
        q[1] = 0.2 * v;
        q[2] = u * v;
        q[3] = 1;
        let n = Math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        const input = trees[w][k].localRotations;
        for (let c = 0; c < 4; c++) input[c] = q[c] / n;
        r[0] = 0;
        r[1] = 0.1 * u;
        r[2] = 0;
        r[3] = 1;
        n = Math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
        for (let c = 0; c < 4; c++) r[c] = r[c] / n;
        pos[0] = base[k][0] + 1e-3 * f;
        pos[1] = base[k][1];
        pos[2] = base[k][2];
        trees[w][k].setRootTransform(pos, r);
      }
      if (f % 50 === 10) trees[w][Math.floor(f / 50) % 3].perturb(0, [0.1, 0.02 * (f % 3), -0.05]);
      worlds[w].step(dt);
    }
    for (const row of trees) h = hashTrees(h, row);
  }
  for (const w of worlds) w.dispose();
  return h.toString(16).padStart(8, "0");
}
function setRotation(q, at, x, y, z, w) {
  const n = Math.sqrt(x * x + y * y + z * z + w * w);
  q[at] = x / n;
  q[at + 1] = y / n;
  q[at + 2] = z / n;
  q[at + 3] = w / n;
}
function normalized(r, x, y, z, w) {
  const n = Math.sqrt(x * x + y * y + z * z + w * w);
  r[0] = x / n;
  r[1] = y / n;
  r[2] = z / n;
  r[3] = w / n;
  return r;
}
function runTrees(p, frames) {
  const worlds = [
    p.createWorld(),
    p.createWorld({ integrator: "verlet", iterations: 2, aggregate: "mass", sleep: false })
  ];
  const figure = [
    [-1, [0, 1, 0], [0, 0.3, 0]],
    [0, [0, 0.3, 0], [0, 0.3, 0]],
    [1, [0, 0.3, 0], [0, 0.2, 0]],
    [1, [-0.2, 0.25, 0], [-0.3, 0, 0]],
    [3, [-0.3, 0, 0], [-0.1, 0, 0]],
    [1, [0.2, 0.25, 0], [0.3, 0, 0]],
    [5, [0.3, 0, 0], [0.1, 0, 0]]
  ];
  const fig = figure.map(([parent, offset, tail], i) => ({ parent, offset, tail, mass: 1 + i }));
  fig[0].kinematic = true;
  Object.assign(fig[2], { settlingTime: 0.3, dampingRatio: 0.8 });
  fig[3].targetSpace = "parent";
  fig[4].targetSpace = "parent";
  fig[6].dampingRatio = 1.5;
  const rope = Array.from({ length: 6 }, (_, i) => ({
    parent: i - 1,
    offset: [0, i > 0 ? -0.2 : 0, 0],
    tail: [0, -0.2, 0],
    inertia: i === 0 ? 0 : i === 1 ? 0.5 : 1,
    dampingRatio: 0.3,
    settlingTime: 0.8
  }));
  const trees = worlds.map((w) => [w.addTree({ joints: fig }), w.addTree({ joints: rope, rootPosition: [2, 3, 0] })]);
  const rot = [0, 0, 0, 1], identity = [0, 0, 0, 1];
  let h = 2166136261;
  for (let f = 0; f < frames; f++) {
    const dt = f % 7 === 6 ? 0.05 : 1 / 60;
    const u0 = f % 89 / 89 - 0.5;
    const tri = 0.01 * (f % 120 < 60 ? f % 120 : 120 - f % 120);
    for (let w = 0; w < 2; w++) {
      const [a, r] = trees[w];
      const q = a.localRotations;
      for (let i = 0; i < 7; i++) {
        const u = (f + 13 * i) % 89 / 89 - 0.5, v = (3 * f + 7 * i) % 61 / 61 - 0.5;
        setRotation(q, 4 * i, 0.1 * u, 0.1 * v, 0.05 * u * v, 1);
      }
      a.setRootTransform([1e-3 * f, 0, 0], normalized(rot, 0, 0.05 * u0, 0, 1));
      if (f === 300) r.teleport([5, 3, 1], normalized(rot, 0, 0.3, 0, 1));
      if (f >= 300) r.setRootTransform([5 + tri, 3, 1], normalized(rot, 0, 0.3, 0, 1));
      else r.setRootTransform([2 + tri, 3, 0], identity);
      if (f % 40 === 5) {
        const k = Math.floor(f / 40);
        a.perturb(k % 7, [0.05, 0.03, -0.02], { duration: k % 2 ? 0.1 : 0 });
        r.perturb(k % 6, [-0.04, 0, 0.03]);
      }
      if (f === 200) {
        a.setJointParams(2, { settlingTime: 0.6, targetSpace: "parent" });
        r.setJointParams(3, { dampingRatio: 0.9 });
      }
      worlds[w].step(dt);
    }
    for (const row of trees) h = hashTrees(h, row);
  }
  for (const w of worlds) w.dispose();
  return h.toString(16).padStart(8, "0");
}
/**
 * The octopus of the paper with seeded pulls (as run_octopus_scenario in golden_test.cc): a
 * kinematic body and 8 tentacles of 18 pendulums; an LCG picks when and which tentacle root is
 * pulled toward the centre; `steps` steps at 60 Hz, outputs hashed every 10th frame.
 */
function runOctopus(p, steps) {
  const s = Math.sqrt(0.5);
  const dirs = [[1, 0], [s, s], [0, 1], [-s, s], [-1, 0], [-s, -s], [0, -1], [s, -s]];
  const joints = [{ parent: -1, tail: [0, 0.3, 0], kinematic: true }];
  for (let a = 0; a < 8; a++) {
    let ts = 1.2;
    for (let i = 0; i < 18; i++) {
      const d = [dirs[a][0] * 0.08, -0.02, dirs[a][1] * 0.08];
      joints.push({
        parent: i === 0 ? 0 : 18 * a + i, offset: i === 0 ? [d[0], 0, d[2]] : d, tail: d,
        settlingTime: ts, dampingRatio: 0.25,
      });
      ts *= 0.85;
    }
  }
  const world = p.createWorld();
  const t = world.addTree({ joints });
  let lcg = 12345;
  const next = () => (lcg = (Math.imul(lcg, 1664525) + 1013904223) >>> 0);
  let nextPull = 10, pulls = 0, h = 2166136261;
  for (let f = 0; f < steps; f++) {
    if (f === nextPull) {
      const a = (next() >>> 16) % 8;
      t.perturb(1 + 18 * a, [-0.15 * dirs[a][0], 0, -0.15 * dirs[a][1]], { duration: pulls % 2 ? 0.1 : 0 });
      nextPull = f + 20 + (next() >>> 16) % 60;
      pulls++;
    }
    world.step(1 / 60);
    if (f % 10 === 9) h = hashTrees(h, [t]);
  }
  world.dispose();
  return h.toString(16).padStart(8, '0');
}
export {
  runOctopus,
  runSinglePendulums,
  runTrees
};
