// The recorded scenarios of wasm/tests/golden_test.cc through the TypeScript API: the WASM core
// must hash to the constants the native build recorded (bit-identical results). The scenarios
// are one plain module (tests/golden/scenarios.mjs) that the e2e suite also runs in Chromium.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { runOctopus, runSinglePendulums, runTrees } from '../golden/scenarios.mjs';
import { pendula } from './helpers.js';

const golden = JSON.parse(readFileSync(new URL('../golden/scenarios.json', import.meta.url), 'utf8')) as {
  frames: number; 'single-pendulums-v2': string; 'trees-v1': string; 'octopus-steps': number; 'octopus-v1': string;
};

describe('determinism', () => {
  it('WASM reproduces the native hash of single-pendulums-v2', async () => {
    expect(runSinglePendulums(await pendula(), golden.frames)).toBe(golden['single-pendulums-v2']);
  });
  it('WASM reproduces the native hash of trees-v1', async () => {
    expect(runTrees(await pendula(), golden.frames)).toBe(golden['trees-v1']);
  });
  it('WASM reproduces the native hash of octopus-v1 (10,000 steps of seeded pulls)', async () => {
    expect(runOctopus(await pendula(), golden['octopus-steps'])).toBe(golden['octopus-v1']);
  });
});
