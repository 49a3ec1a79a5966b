// The pool's benchmark (issue 17, point 4: crowds on every core): a reacting crowd stepped by one
// World on this thread against a WorldPool of 1, 2 and 4 workers (worker_threads; shared buffers,
// and 2 workers copying instead), in one process, the engines taking turns batch by batch. Each
// frame: every tree's root transform (one batched call), the step, and for the pool the wait for
// its workers. A benchmark, not a test: nothing here asserts a time.
//
//   npm run build && node tests/bench/pool.mjs [--trees N] [--joints J] [--seconds S] [--quick]
//   npm run build && node tests/bench/pool.mjs --scene crowd-1000x100 [--seconds S]
//
// The crowd: N ropes of J joints (default 1,000 x 20: 20,000 joints, about 18 ms a frame on one core of this machine), inertia 1 and zeta 0.3,
// each root bobbing at its own phase, so every joint reacts every frame (the pool's worst case:
// no tree sleeps). --scene NAME replays a benchmark scene of trees instead (tests/bench/scenes.mjs,
// tests/bench/wasm.mjs's replay: its clips, roots and hits), on one World and on the pools, and
// checks that they end with the same outputs (hash). The last stdout line is the JSON result.
import { performance } from 'node:perf_hooks';
import { availableParallelism } from 'node:os';
import { loadPendula } from '../../packages/core/dist/index.js';
import { createWorldPool } from '../../packages/core/dist/pool.js';
import { medianP95 } from './stats.mjs';

const argv = process.argv.slice(2);
const option = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? Number(argv[i + 1]) : fallback; };
const QUICK = argv.includes('--quick');
const TREES = option('--trees', QUICK ? 200 : 1000);
const JOINTS = option('--joints', 20);
const SECONDS = option('--seconds', QUICK ? 0.3 : 3);
const BATCH = 10, DT = 1 / 60;

const rope = {
  joints: Array.from({ length: JOINTS }, (_, j) => ({
    parent: j - 1, offset: [0, j ? -0.05 : 0, 0], tail: [0, -0.05, 0], settlingTime: 0.6, dampingRatio: 0.3, inertia: 1,
  })),
};

const pendula = await loadPendula();
const transforms = new Float64Array(7 * TREES);
/** Frame f's root transforms: each root bobbing 5 cm at 1.3 Hz, its own phase. */
function roots(f) {
  for (let k = 0; k < TREES; k++) {
    const x = 0.05 * Math.sin(2 * Math.PI * 1.3 * f * DT + k);
    const t = 7 * k;
    transforms[t] = x + (k % 100); transforms[t + 1] = 1; transforms[t + 2] = Math.floor(k / 100);
    transforms[t + 3] = 0; transforms[t + 4] = 0; transforms[t + 5] = 0; transforms[t + 6] = 1;
  }
}

function worldEngine() {
  const world = pendula.createWorld();
  const trees = Array.from({ length: TREES }, () => world.addTree(rope));
  let f = 0;
  return {
    name: 'World, this thread',
    async frame() { roots(f++); world.setRootTransforms(trees, transforms); world.step(DT); },
    dispose() { world.dispose(); },
    check: () => trees[TREES - 1].tailPositions[3 * JOINTS - 3],
  };
}

async function poolEngine(workers, shared) {
  const pool = await createWorldPool(pendula, { workers, shared });
  const trees = Array.from({ length: TREES }, () => pool.addTree(rope));
  let f = 0;
  return {
    name: `pool, ${workers} worker${workers > 1 ? 's' : ''}${shared ? '' : ', copying'}`,
    async frame() { roots(f++); pool.setRootTransforms(trees, transforms); await pool.step(DT); },
    dispose() { pool.dispose(); },
    check: () => trees[TREES - 1].tailPositions[3 * JOINTS - 3],
  };
}

const SCENE = (() => { const i = argv.indexOf('--scene'); return i >= 0 ? argv[i + 1] : null; })();

/** A scene's replay (wasm.mjs) on a pool: its `pendula.createWorld()` is the pool. */
async function sceneEngine(workers, shared) {
  const { buildScene } = await import('./scenes.mjs');
  const { createReplay } = await import('./wasm.mjs');
  const scene = buildScene(SCENE);
  if (scene.cloths.length || scene.colliders?.length) throw new Error(`--scene ${SCENE}: a pool has no cloths or colliders`);
  if (workers === 0) {
    const replay = createReplay(pendula, scene, { batchRoots: true });
    let f = 0;
    return { name: 'World, this thread', async frame() { replay.frame(f++); }, dispose() { replay.dispose(); }, check: () => replay.hash() };
  }
  const pool = await createWorldPool(pendula, { workers, shared, world: scene.world ?? {} });
  let pending = null;
  const facade = {
    createWorld: () => ({
      addTree: (def) => pool.addTree(def),
      setRootTransforms: (trees, t) => pool.setRootTransforms(trees, t),
      step: (dt) => { pending = pool.step(dt); },
      dispose: () => pool.dispose(),
    }),
  };
  const replay = createReplay(facade, scene, { batchRoots: true });
  let f = 0;
  return {
    name: `pool, ${workers} worker${workers > 1 ? 's' : ''}${shared ? '' : ', copying'}`,
    async frame() { replay.frame(f++); await pending; },
    dispose() { replay.dispose(); },
    check: () => replay.hash(),
  };
}

const engines = SCENE
  ? [await sceneEngine(0, true), await sceneEngine(1, true), await sceneEngine(2, true), await sceneEngine(4, true), await sceneEngine(2, false)]
  : [worldEngine(), await poolEngine(1, true), await poolEngine(2, true), await poolEngine(4, true), await poolEngine(2, false)];
const times = engines.map(() => []);
for (const e of engines) for (let i = 0; i < 30; i++) await e.frame();  // warm-up
const until = performance.now() + 1000 * SECONDS * engines.length;
while (performance.now() < until) {
  for (let k = 0; k < engines.length; k++) {
    const t0 = performance.now();
    for (let i = 0; i < BATCH; i++) await engines[k].frame();
    times[k].push((performance.now() - t0) / BATCH);
  }
}
// Every engine stepped the same frames: the last tree's tip is the same (the workers run the same core).
const tips = engines.map((e) => e.check());
console.log(`${SCENE ? `scene ${SCENE}` : `${TREES} ropes of ${JOINTS} joints (${TREES * JOINTS} joints, inertia 1, roots bobbing: every joint reacts)`}, ` +
  `${availableParallelism()} cores; per frame, median (p95) of ${times[0].length} batches of ${BATCH}:`);
const result = {};
const base = medianP95(times[0]).median;
for (let k = 0; k < engines.length; k++) {
  const { median, p95 } = medianP95(times[k]);
  result[engines[k].name] = median;
  console.log(`  ${engines[k].name.padEnd(26)} ${median.toFixed(2)} ms (p95 ${p95.toFixed(2)})  speed-up ${(base / median).toFixed(2)}x`);
}
console.log(`  ${SCENE ? 'outputs (hash)' : 'tips'} the same in every engine: ${tips.every((t) => t === tips[0])}`);
for (const e of engines) e.dispose();
console.log(JSON.stringify(SCENE ? { scene: SCENE, ms: result } : { trees: TREES, joints: JOINTS, ms: result }));
