// The benchmark's side-by-side mode (issue 17, point 6): Pendula's WASM core and the peer
// (@pixiv/three-vrm-springbone) in one Node process, taking turns batch by batch on the same scene,
// so that the machine's drift (other processes, turbo, thermal) falls on both alike. npm run bench
// runs each engine in a process of its own; this puts them side by side. The native core is a
// separate binary and cannot join (its figures stay npm run bench's).
//
//   npm run build && node tests/bench/side-by-side.mjs [scene ...] [--seconds S]
//   (default scenes: octopus-145 octopus-reacting-145 character-92 scale-1000 scale-reacting-1000;
//    S: the time per engine, default 2)
//
// Per scene: both engines replay the check frames (2 F) from frame 0, warm up 300 frames, then
// take turns: a batch of B frames of Pendula's frame (the spec loop of wasm.mjs: inputs, events,
// world.step), then B frames of the peer's (animation copy, updateMatrixWorld, manager.update; the
// update alone is timed inside each frame, as npm run bench's "peer springs" column), until each
// has run S seconds and at least 20 batches. Prints the medians of the batches' per-frame times,
// the peer's spring update over Pendula's frame, and each scene's react share. A benchmark, not a
// test: nothing here asserts a time.
import { performance } from 'node:perf_hooks';
import { loadPendula } from '../../packages/core/dist/index.js';
import { sceneByName } from './engine.mjs';
import { buildPeerRig } from './peer.mjs';
import { medianP95 } from './stats.mjs';
import { createReplay, replayCheckFrames } from './wasm.mjs';

const argv = process.argv.slice(2);
let seconds = 2;
const names = [];
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--seconds') {
    seconds = Number(argv[++i]);
    if (!(seconds > 0)) throw new Error(`--seconds takes a number of seconds > 0, got ${argv[i]}`);
  } else if (argv[i].startsWith('--')) throw new Error(`unknown argument '${argv[i]}'`);
  else names.push(argv[i]);
}
if (names.length === 0) names.push('octopus-145', 'octopus-reacting-145', 'character-92', 'scale-1000', 'scale-reacting-1000');

const pendula = await loadPendula();
const f = (x, d = 1) => x.toFixed(d);
console.log(`side by side in one process, ${seconds} s per engine per scene, Node ${process.version}`);
console.log(`${'scene'.padEnd(22)} ${'joints'.padStart(6)} ${'react'.padStart(6)} | ${'Pendula us'.padStart(10)} ${'p95'.padStart(7)} | ${'peer springs us'.padStart(15)} ${'p95'.padStart(7)} ${'peer frame'.padStart(10)} | ${'springs / Pendula'.padStart(17)}`);
for (const name of names) {
  const scene = await sceneByName(name);
  if ((scene.cloths?.length ?? 0) > 0 || (scene.colliders?.length ?? 0) > 0) {
    console.log(`${name.padEnd(22)} skipped: the peer has no cloth, and its colliders are not mapped`);
    continue;
  }
  const checkFrames = 2 * scene.frames;
  const replay = createReplay(pendula, scene);
  const reacting = replayCheckFrames(replay, checkFrames);
  let fw = checkFrames;
  const peer = buildPeerRig(scene);
  peer.addSprings();
  let fp = 0;
  for (; fp < checkFrames; fp++) peer.frame(fp);
  const { applyFrame, manager, dt, F } = peer;
  let springs = 0;
  const peerFrame = (g) => {  // the full frame, its manager.update timed inside
    applyFrame(g % F);
    peer.scene.updateMatrixWorld();
    const t0 = performance.now();
    manager.update(dt);
    springs += performance.now() - t0;
  };
  for (let i = 0; i < 300; i++) { replay.frame(fw++); peerFrame(fp++); }
  const probe = (frame, from) => { const t0 = performance.now(); for (let i = 0; i < 50; i++) frame(from + i); return (performance.now() - t0) / 50; };
  const bw = Math.max(1, Math.round(2 / Math.max(probe(replay.frame, fw), 1e-6)));
  fw += 50;
  const bp = Math.max(1, Math.round(2 / Math.max(probe(peerFrame, fp), 1e-6)));
  fp += 50;
  const ours = [], theirs = [], theirFrames = [];
  let spentOurs = 0, spentTheirs = 0;
  while (spentOurs < seconds * 1000 || spentTheirs < seconds * 1000 || ours.length < 20) {
    let t0 = performance.now();
    for (let i = 0; i < bw; i++) replay.frame(fw++);
    let t1 = performance.now();
    ours.push(((t1 - t0) * 1000) / bw);
    spentOurs += t1 - t0;
    springs = 0;
    t0 = performance.now();
    for (let i = 0; i < bp; i++) peerFrame(fp++);
    t1 = performance.now();
    theirFrames.push(((t1 - t0) * 1000) / bp);
    theirs.push((springs * 1000) / bp);
    spentTheirs += t1 - t0;
  }
  const a = medianP95(ours), b = medianP95(theirs), c = medianP95(theirFrames);
  const react = `${f(100 * reacting)}%`;
  console.log(`${name.padEnd(22)} ${String(replay.joints).padStart(6)} ${react.padStart(6)} | ${f(a.median, 2).padStart(10)} ${f(a.p95).padStart(7)} | ${f(b.median, 2).padStart(15)} ${f(b.p95).padStart(7)} ${f(c.median, 1).padStart(10)} | ${`${f(b.median / a.median, 2)}x`.padStart(17)}`);
  replay.dispose();
}
console.log(`\nPendula: its frame (inputs, events, world.step); peer springs: three-vrm's manager.update alone, inside`);
console.log(`its frame (peer frame: with the animation copy and updateMatrixWorld). Medians of batches of about 2 ms.`);
