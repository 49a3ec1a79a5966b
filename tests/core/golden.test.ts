// The recorded scenario of wasm/tests/golden_test.cc, step for step through the TypeScript API:
// the WASM core must hash to the constant the native build recorded (bit-identical results).
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import type { JointDef, Tree, World } from '@pendula/core';
import { pendula } from './helpers.js';

const golden = JSON.parse(readFileSync(new URL('../golden/single-pendulums.json', import.meta.url), 'utf8')) as {
  scenario: string; frames: number; fnv1a32: string;
};

/** FNV-1a, 32 bits, over the bytes of the floats (little-endian, as the native test reads them). */
function fnv(h: number, v: Float32Array): number {
  const bytes = new Uint8Array(v.buffer, v.byteOffset, v.byteLength);
  for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i]!, 16777619) >>> 0;
  return h;
}

async function runScenario(): Promise<string> {
  const p = await pendula();
  const worlds: World[] = [
    p.createWorld(),
    p.createWorld({ integrator: 'verlet', settling: 'paper', tolerance: 0.02, maxStep: 1 / 60 }),
  ];
  const base = [[0, 0, 0], [1000, 0, -2000], [-1, 2, 0]] as const;
  const defs: JointDef[] = [
    { parent: -1, offset: [0, 0.1, 0], tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.2 },
    { parent: -1, offset: [0, 0, 0], tail: [0.3, -0.4, 0.1], settlingTime: 0.3, dampingRatio: 1.0 },
    { parent: -1, offset: [0.2, 0, 0], tail: [0, 0, 1], settlingTime: 0.8, dampingRatio: 1.5, maxAngle: 1.0, targetSpace: 'parent' },
  ];
  const trees: Tree[][] = worlds.map((w) => defs.map((d, k) => w.addTree({ joints: [d], rootPosition: base[k] })));
  const q = [0, 0, 0, 0], r = [0, 0, 0, 0], pos = [0, 0, 0];
  let h = 2166136261;
  for (let f = 0; f < golden.frames; f++) {
    const dt = f % 7 === 6 ? 0.05 : 1 / 60;
    for (let w = 0; w < 2; w++) {
      for (let k = 0; k < 3; k++) {
        const u = (f % 97) / 97 - 0.5 + 0.1 * k, v = (f % 53) / 53 - 0.5;
        q[0] = 0.3 * u; q[1] = 0.2 * v; q[2] = u * v; q[3] = 1;
        let n = Math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        const input = trees[w]![k]!.localRotations;
        for (let c = 0; c < 4; c++) input[c] = q[c]! / n;
        r[0] = 0; r[1] = 0.1 * u; r[2] = 0; r[3] = 1;
        n = Math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
        for (let c = 0; c < 4; c++) r[c] = r[c]! / n;
        pos[0] = base[k]![0] + 0.001 * f; pos[1] = base[k]![1]; pos[2] = base[k]![2];
        trees[w]![k]!.setRootTransform(pos, r);
      }
      if (f % 50 === 10) trees[w]![Math.floor(f / 50) % 3]!.perturb(0, [0.1, 0.02 * (f % 3), -0.05]);
      worlds[w]!.step(dt);
    }
    for (const row of trees) {
      for (const t of row) {
        for (const v of [t.outputRotations, t.tailPositions, t.jointPositions, t.errors, t.rates]) h = fnv(h, v);
      }
    }
  }
  for (const w of worlds) w.dispose();
  return h.toString(16).padStart(8, '0');
}

describe('determinism', () => {
  it(`WASM reproduces the native hash of ${golden.scenario}`, async () => {
    expect(await runScenario()).toBe(golden.fnv1a32);
  });
});
