// The benchmark's machinery, checked (not its times: nothing here asserts a time): the scenes
// survive their text file bit for bit, the native core and the WASM core replay them to the same
// hash (so the two columns of `npm run bench` measure the same work), and the peer runs.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { sceneByName } from './engine.mjs';
import { readScene, writeScene } from './scene-file.mjs';
import { runWasm } from './wasm.mjs';
import { runPeer } from './peer.mjs';

const native = fileURLToPath(new URL('../../build/native/pendula_bench', import.meta.url));
const haveNative = existsSync(native);
if (!haveNative && process.env.CI) throw new Error(`the native benchmark is missing (${native}): npm run test:native builds it`);
const SCENES = ['octopus-145', 'octopus-reacting-145', 'character-92', 'colliders-292', 'bcn-54', 'cloth-1520', 'scale-100', 'scale-reacting-1000'];
const dir = mkdtempSync(join(tmpdir(), 'pendula-scenes-'));

describe('benchmark scenes', () => {
  it.each(SCENES)('%s: the text file gives back the scene exactly', async (name) => {
    const scene = await sceneByName(name);
    const text = writeScene(scene);
    expect(writeScene(readScene(text))).toBe(text);
    const back = readScene(text);
    expect(back.trees.length).toBe(scene.trees.length);
    expect(back.events).toEqual(scene.events);
    for (const [k, clip] of scene.clips.entries()) {
      expect(Buffer.from(new Float32Array(back.clips[k].rotations).buffer).equals(Buffer.from(new Float32Array(clip.rotations).buffer))).toBe(true);
    }
  });

  it.skipIf(!haveNative).each(SCENES)('%s: native and WASM replay to the same hash', async (name) => {
    const scene = await sceneByName(name);
    const file = join(dir, `${name}.txt`);
    writeFileSync(file, writeScene(scene));
    const checkFrames = String(2 * scene.frames);
    const r = spawnSync(native, [file, '--seconds', '0', '--warmup', '1', '--check-frames', checkFrames], { encoding: 'utf8' });
    expect(r.stderr).toBe('');
    const n = JSON.parse(r.stdout);
    const w = await runWasm(scene, { seconds: 0, warmup: 1, checkFrames: 2 * scene.frames });
    expect(n.joints).toBe(w.joints);
    expect(w.hash).toMatch(/^[0-9a-f]{8}$/);
    expect(n.hash).toBe(w.hash);
  });

  it.each(['character-92', 'scale-1000'])('%s: root transforms set in one world.setRootTransforms call replay to the same hash', async (name) => {
    const scene = await sceneByName(name);
    const opts = { seconds: 0, warmup: 1, checkFrames: 2 * scene.frames };
    const each = await runWasm(scene, opts), batch = await runWasm(scene, { ...opts, batchRoots: true });
    expect(batch.hash).toBe(each.hash);
  });

  it('the native benchmark refuses a bad scene file by line and key', () => {
    if (!haveNative) return;
    const file = join(dir, 'bad.txt');
    writeFileSync(file, 'pendula-scene 1\nname bad\ndt 0.016\nframes 1\nworld gravity=9.8\n');
    const r = spawnSync(native, [file], { encoding: 'utf8' });
    expect(r.status).toBe(2);
    expect(r.stderr).toMatch(/bad.txt:5: unknown world key 'gravity' \(known: integrator/);
  });

  it('the peer runs a scene: a spring per free joint, a positive time', async () => {
    const r = (await runPeer(await sceneByName('scale-100'), { seconds: 0, warmup: 1 }))!;
    expect(r.engine).toBe('peer');
    expect(r.joints).toBe(100);
    expect(r.springs).toBeGreaterThan(50);
    expect(r.spring_direct_us).toBeGreaterThan(0);
  });
});
