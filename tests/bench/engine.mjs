// One engine on one scene, in a process of its own (run.mjs starts one per row and engine, so
// that engines do not share a heap, a JIT or a garbage collector). Prints one JSON line.
//
//   node tests/bench/engine.mjs <wasm | peer> <scene-name> [--seconds S] [--warmup N] [--check-frames N]
//
// Scenes are those of scenes.mjs, and bcn-54 (adapter.mjs: the rig's trees and clip as a plain scene).
import { pathToFileURL } from 'node:url';

export async function sceneByName(name) {
  if (name === 'bcn-54') return (await import('./adapter.mjs')).buildBcnScene();
  return (await import('./scenes.mjs')).buildScene(name);
}

async function main(argv) {
  const [engine, name, ...rest] = argv;
  const opts = {};
  for (let i = 0; i < rest.length; i += 2) {
    const key = { '--seconds': 'seconds', '--warmup': 'warmup', '--check-frames': 'checkFrames' }[rest[i]];
    const value = Number(rest[i + 1]);
    if (!key || !Number.isFinite(value)) throw new Error(`engine.mjs: bad argument '${rest[i]} ${rest[i + 1]}'`);
    opts[key] = value;
  }
  const scene = await sceneByName(name);
  if (engine === 'wasm') {
    const { runWasm } = await import('./wasm.mjs');
    return runWasm(scene, opts);
  }
  if (engine === 'peer') {
    const { runPeer } = await import('./peer.mjs');
    if (opts.checkFrames !== undefined) scene.checkFrames = opts.checkFrames;
    return runPeer(scene, opts);
  }
  throw new Error(`engine.mjs: unknown engine '${engine}' (wasm or peer)`);
}

if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) {
  console.log(JSON.stringify(await main(process.argv.slice(2))));
}
