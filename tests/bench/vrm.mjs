// The VRM row of the benchmark: Pendula's VRM spring bones (@pendula/vrm's PendulaVRM over a world
// with coupling 'joint') against three-vrm 3.5.5's VRMSpringBoneManager on the Godette avatar
// (assets/vrm, VRM 0.x), in Node with no renderer, the same procedural motion for both
// (tests/vrm/avatar.ts's pose()). A benchmark, not a test: nothing here asserts a time.
//
//   node tests/bench/vrm.mjs [--seconds S] [--avatars N] [--quick]     (after npm run build)
//   npm run bench                                                        (calls it: the VRM section)
//
// 1. One avatar: the time of Pendula's frame, springs.update(dt) (capture, world.step, apply with
//    the bones' world matrices), against three-vrm's vrm.springBoneManager.update(dt). The
//    humanoid update (pose() and vrm.update(dt): normalized -> raw bones, look-at, expressions) is
//    run identically for both and timed for neither (three-vrm's manager is taken off its VRM, as
//    PendulaVRM does, and called on its own). Batches of 20 frames, the engines taking turns batch
//    by batch in this one process, after a warm-up of 300 frames each; medians (and p95) of the
//    batches' per-frame means. A third avatar times Pendula's parts (capture / step / apply).
// 2. N avatars (100): N PendulaVRMs in one world (capture all, one world.step, apply all) against
//    N three-vrm managers (update each), the same way.
// 3. Frame-rate independence: the largest tip-direction difference (degrees, over Godette's 8
//    chains) between 30 and 60 Hz and between 144 and 60 Hz over 3 s of the motion, each engine
//    against its own 60 Hz run (tests/vrm/run.ts's run() and rateDifference(), the helpers of
//    tests/vrm/fit.test.ts, which prints the per-chain table of docs/vrm.md).
//
// tests/vrm/*.ts are TypeScript: this script compiles run.ts (with avatar.ts) once with esbuild
// (a dev dependency) into build/bench/vrm-helpers.mjs, leaving the packages as imports (so they
// resolve to the built packages, as the rest of the benchmark's do), and imports that.
//
// --quick: a smoke run (0.2 s per cell, 10 avatars, 1 s of motion for the frame rates).
// The last stdout line is the JSON result (run.mjs reads it).
import { mkdirSync } from 'node:fs';
import { performance } from 'node:perf_hooks';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { build } from 'esbuild';
import { medianP95 } from './stats.mjs';

const root = fileURLToPath(new URL('../..', import.meta.url));
const argv = process.argv.slice(2);
const option = (name) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : undefined; };
const QUICK = argv.includes('--quick');
const SECONDS = Number(option('--seconds') ?? process.env.BENCH_SECONDS ?? (QUICK ? 0.2 : 2));
const AVATARS = Number(option('--avatars') ?? (QUICK ? 10 : 100));
const RATE_SECONDS = QUICK ? 1 : 3;
const DT = 1 / 60;

/** tests/vrm/run.ts and avatar.ts in one bundle, build/bench/vrm-helpers.mjs (same depth as tests/vrm: their asset URL holds). */
export async function loadHelpers() {
  mkdirSync(`${root}build/bench`, { recursive: true });
  const outfile = `${root}build/bench/vrm-helpers.mjs`;
  await build({
    stdin: {
      contents: "export * from './tests/vrm/run.ts';\nexport * from './tests/vrm/avatar.ts';\n",
      resolveDir: root, sourcefile: 'vrm-helpers.ts', loader: 'ts',
    },
    bundle: true, packages: 'external', external: ['@pendula/*'], format: 'esm', platform: 'node', outfile, logLevel: 'error',
  });
  return import(pathToFileURL(outfile).href);
}

/**
 * Times engines taking turns: each entry's `frame(acc)` runs one frame (its own motion, untimed, and
 * the timed part, adding ms into acc[part]). Warm-up, then rounds of one batch of B frames per
 * engine until `seconds` per engine and at least 20 batches; per engine and part, the median and
 * p95 of the batches' per-frame means, in microseconds.
 */
function interleaved(engines, { seconds, warmup, B }) {
  for (const e of engines) {
    e.acc = Object.fromEntries(e.parts.map((p) => [p, 0]));
    e.samples = Object.fromEntries(e.parts.map((p) => [p, []]));
    e.spent = 0;
    for (let f = 0; f < warmup; f++) e.frame(e.acc);
  }
  for (;;) {
    for (const e of engines) {
      for (const p of e.parts) e.acc[p] = 0;
      const t0 = performance.now();
      for (let f = 0; f < B; f++) e.frame(e.acc);
      e.spent += performance.now() - t0;
      for (const p of e.parts) e.samples[p].push((e.acc[p] * 1000) / B);
    }
    if (engines.every((e) => e.samples[e.parts[0]].length >= 20 && e.spent >= seconds * 1000)) break;
  }
  const out = {};
  for (const e of engines) {
    out[e.name] = { batches: e.samples[e.parts[0]].length, frames: e.samples[e.parts[0]].length * B };
    for (const p of e.parts) { const s = medianP95(e.samples[p]); out[e.name][p] = s.median; out[e.name][`${p}_p95`] = s.p95; }
  }
  return out;
}

export async function runVRM({ seconds = SECONDS, avatars = AVATARS, rateSeconds = RATE_SECONDS, log = console.log } = {}) {
  const H = await loadHelpers();
  const { loadPendula } = await import('@pendula/core');
  const { PendulaVRM } = await import('@pendula/vrm');
  const pendula = await loadPendula();
  const bytes = H.fileBytes(H.GODETTE);

  /** A Godette with its motion clock; `place` puts its scene at a grid position. */
  async function avatar(i = 0) {
    const gltf = await H.loadGLTF(bytes, true);
    const vrm = gltf.userData.vrm;
    vrm.scene.position.set(1.5 * (i % 10), 0, 1.5 * Math.floor(i / 10));
    vrm.scene.updateMatrixWorld(true);
    return { vrm, t: 0, phase: 0.037 * i };
  }
  /** The motion of the next frame, the same for both engines, untimed. */
  const move = (a) => { a.t += DT; H.pose(a.vrm, a.t + a.phase); a.vrm.update(DT); };
  const threeVRM = (a) => { const m = a.vrm.springBoneManager; a.vrm.springBoneManager = null; return m; };

  // 1. One avatar.
  const world = pendula.createWorld({ coupling: 'joint' });
  const p = await avatar();
  const springs = new PendulaVRM(world, p.vrm);
  const worldSplit = pendula.createWorld({ coupling: 'joint' });
  const ps = await avatar();
  const split = new PendulaVRM(worldSplit, ps.vrm);
  const v = await avatar();
  const manager = threeVRM(v);
  // The profile's other half: the same avatar with no colliders (its springs' collider groups emptied).
  const worldFree = pendula.createWorld({ coupling: 'joint' });
  const pf = await avatar();
  for (const j of pf.vrm.springBoneManager.joints) j.colliderGroups = [];
  const free = new PendulaVRM(worldFree, pf.vrm);
  // body: 'none': the springs alone in the trees, as three-vrm simulates them.
  const worldNone = pendula.createWorld({ coupling: 'joint' });
  const pn = await avatar();
  const none = new PendulaVRM(worldNone, pn.vrm, { body: 'none' });
  const joints = springs.rig.trees.reduce((n, t) => n + t.jointCount, 0);
  const noneJoints = none.rig.trees.reduce((n, t) => n + t.jointCount, 0);
  const springJoints = springs.joints.length;
  const one = interleaved([
    { name: 'pendula', parts: ['frame'], frame(acc) { move(p); const t0 = performance.now(); springs.update(DT); acc.frame += performance.now() - t0; } },
    { name: 'three-vrm', parts: ['frame'], frame(acc) { move(v); const t0 = performance.now(); manager.update(DT); acc.frame += performance.now() - t0; } },
    { name: 'pendula-no-colliders', parts: ['frame'], frame(acc) { move(pf); const t0 = performance.now(); free.update(DT); acc.frame += performance.now() - t0; } },
    { name: 'pendula-none', parts: ['frame'], frame(acc) { move(pn); const t0 = performance.now(); none.update(DT); acc.frame += performance.now() - t0; } },
    {
      name: 'pendula-parts', parts: ['frame', 'capture', 'step', 'apply'],
      frame(acc) {
        move(ps);
        const t0 = performance.now();
        split.rig.capture();
        const t1 = performance.now();
        worldSplit.step(DT);
        const t2 = performance.now();
        split.rig.apply();
        const t3 = performance.now();
        acc.capture += t1 - t0; acc.step += t2 - t1; acc.apply += t3 - t2; acc.frame += t3 - t0;
      },
    },
  ], { seconds, warmup: 300, B: 20 });
  const single = {
    joints, spring_joints: springJoints, three_vrm_joints: manager.joints.size, colliders: springs.colliders.length,
    pendula_us: one.pendula.frame, pendula_p95_us: one.pendula.frame_p95,
    three_vrm_us: one['three-vrm'].frame, three_vrm_p95_us: one['three-vrm'].frame_p95,
    ratio: one['three-vrm'].frame / one.pendula.frame,
    capture_us: one['pendula-parts'].capture, step_us: one['pendula-parts'].step, apply_us: one['pendula-parts'].apply,
    parts_frame_us: one['pendula-parts'].frame, no_colliders_us: one['pendula-no-colliders'].frame, batches: one.pendula.batches,
    none_joints: noneJoints, none_us: one['pendula-none'].frame, none_p95_us: one['pendula-none'].frame_p95,
    none_ratio: one['three-vrm'].frame / one['pendula-none'].frame,
  };
  springs.dispose(); split.dispose(); free.dispose(); none.dispose(); world.dispose(); worldSplit.dispose(); worldFree.dispose(); worldNone.dispose();
  const f = (x, d = 1) => x.toFixed(d);
  log(`Godette (VRM 0.x, ${springJoints} spring joints and ${single.colliders} colliders; Pendula's rig ${joints} joints with the body; three-vrm ${single.three_vrm_joints} joints), per frame at 60 Hz, medians of ${single.batches} batches of 20 frames:`);
  log(`  Pendula  springs.update(dt) ${f(single.pendula_us, 2)} us (p95 ${f(single.pendula_p95_us, 2)}): capture ${f(single.capture_us, 2)}, step ${f(single.step_us, 2)}, apply ${f(single.apply_us, 2)}; with no colliders ${f(single.no_colliders_us, 2)} us`);
  log(`  Pendula  body 'none' (${noneJoints} joints: the springs and the bones they hang from) ${f(single.none_us, 2)} us (p95 ${f(single.none_p95_us, 2)})`);
  log(`  three-vrm springBoneManager.update(dt) ${f(single.three_vrm_us, 2)} us (p95 ${f(single.three_vrm_p95_us, 2)}): three-vrm / Pendula ${f(single.ratio, 2)}x, with body 'none' ${f(single.none_ratio, 2)}x`);

  // 2. N avatars.
  const worldN = pendula.createWorld({ coupling: 'joint' }), worldNN = pendula.createWorld({ coupling: 'joint' });
  const ours = [], theirs = [], oursNone = [];
  for (let i = 0; i < avatars; i++) {
    const a = await avatar(i);
    ours.push({ a, springs: new PendulaVRM(worldN, a.vrm) });
    const b = await avatar(i);
    theirs.push({ a: b, manager: threeVRM(b) });
    const c = await avatar(i);
    oursNone.push({ a: c, springs: new PendulaVRM(worldNN, c.vrm, { body: 'none' }) });
  }
  /** One world of avatars as an engine: capture all, one step, apply all. */
  const crowdOf = (name, w, list) => ({
    name, parts: ['frame'],
    frame(acc) {
      for (const o of list) move(o.a);
      const t0 = performance.now();
      for (const o of list) o.springs.rig.capture();
      w.step(DT);
      for (const o of list) o.springs.rig.apply();
      acc.frame += performance.now() - t0;
    },
  });
  const many = interleaved([
    crowdOf('pendula', worldN, ours),
    crowdOf('pendula-none', worldNN, oursNone),
    {
      name: 'three-vrm', parts: ['frame'],
      frame(acc) {
        for (const o of theirs) move(o.a);
        const t0 = performance.now();
        for (const o of theirs) o.manager.update(DT);
        acc.frame += performance.now() - t0;
      },
    },
  ], { seconds, warmup: QUICK ? 10 : 60, B: 5 });
  const crowd = {
    avatars,
    pendula_ms: many.pendula.frame / 1000, pendula_p95_ms: many.pendula.frame_p95 / 1000,
    three_vrm_ms: many['three-vrm'].frame / 1000, three_vrm_p95_ms: many['three-vrm'].frame_p95 / 1000,
    ratio: many['three-vrm'].frame / many.pendula.frame, batches: many.pendula.batches,
    none_ms: many['pendula-none'].frame / 1000, none_p95_ms: many['pendula-none'].frame_p95 / 1000,
    none_ratio: many['three-vrm'].frame / many['pendula-none'].frame,
  };
  for (const o of ours) o.springs.dispose();
  for (const o of oursNone) o.springs.dispose();
  worldN.dispose(); worldNN.dispose();
  const share = (ms) => `${f((100 * ms) / (1000 / 60), 1)}% of a 16.7 ms frame`;
  log(`${avatars} Godettes, per frame, medians of ${crowd.batches} batches of 5 frames:`);
  log(`  Pendula (one world: capture all, one step, apply all) ${f(crowd.pendula_ms, 3)} ms (${share(crowd.pendula_ms)}); three-vrm (${avatars} managers) ${f(crowd.three_vrm_ms, 3)} ms (${share(crowd.three_vrm_ms)}): ${f(crowd.ratio, 2)}x`);
  log(`  Pendula with body 'none' ${f(crowd.none_ms, 3)} ms (${share(crowd.none_ms)}): ${f(crowd.none_ratio, 2)}x`);

  // 3. Frame rates (tests/vrm/run.ts).
  const J = { coupling: 'joint' };
  const rates = {};
  for (const engine of ['pendula', 'three-vrm']) {
    const r60 = await H.run(engine, 60, rateSeconds, {}, J);
    const most = (r) => { const d = H.rateDifference(r, r60); return { max: Math.max(...d.map((x) => x.max)), chain: d.reduce((a, b) => (b.max > a.max ? b : a)).name }; };
    rates[engine] = { hz30: most(await H.run(engine, 30, rateSeconds, {}, J)), hz144: most(await H.run(engine, 144, rateSeconds, {}, J)) };
  }
  log(`Frame rates over ${rateSeconds} s, largest tip difference over the 8 chains against the engine's own 60 Hz run:`);
  for (const e of ['pendula', 'three-vrm']) log(`  ${e.padEnd(9)} 30 Hz ${f(rates[e].hz30.max, 2)} deg (${rates[e].hz30.chain}), 144 Hz ${f(rates[e].hz144.max, 2)} deg (${rates[e].hz144.chain})`);

  return { engine: 'vrm', name: 'vrm-godette', seconds_per_cell: seconds, single, crowd, rates: { seconds: rateSeconds, ...rates } };
}

if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) {
  const r = await runVRM();
  console.log(JSON.stringify(r));
}
