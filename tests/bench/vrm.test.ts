// The VRM benchmark's smoke run (tests/bench/vrm.mjs --quick, over the built packages): it runs
// and reports positive times for both engines. Nothing here asserts a time.
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { expect, it } from 'vitest';

it('vrm.mjs --quick: one Godette, 10 Godettes and the frame rates, both engines', () => {
  const script = fileURLToPath(new URL('./vrm.mjs', import.meta.url));
  const r = spawnSync(process.execPath, [script, '--quick', '--avatars', '3'], { encoding: 'utf8' });
  expect(r.status, r.stderr).toBe(0);
  const out = JSON.parse(r.stdout.trim().split('\n').pop()!);
  expect(out.single.pendula_us).toBeGreaterThan(0);
  expect(out.single.three_vrm_us).toBeGreaterThan(0);
  expect(out.single.spring_joints).toBe(16);
  expect(out.crowd.avatars).toBe(3);
  expect(out.crowd.pendula_ms).toBeGreaterThan(0);
  for (const e of ['pendula', 'three-vrm']) for (const hz of ['hz30', 'hz144']) expect(out.rates[e][hz].max).toBeGreaterThanOrEqual(0);
}, 120000);
