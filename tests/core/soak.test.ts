// The soak script (scripts/soak.mjs) says when it ran fewer steps than asked, and fails (issue 16:
// stopped by its time limit at 839,000 of 1,000,000 steps, it still printed "ok").
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';

const root = fileURLToPath(new URL('../..', import.meta.url));
const soak = (args: string[]) => spawnSync(process.execPath, ['scripts/soak.mjs', ...args], { cwd: root, encoding: 'utf8' });
const lastLine = (out: string) => out.trim().split('\n').pop();

describe('npm run soak', () => {
  it('fails, naming the count, when its time limit stops it short', () => {
    const r = soak(['--steps', '3000', '--seconds', '0.0001']);
    expect(lastLine(r.stdout)).toBe('  FAILED: ran 1,000 of the 3,000 steps asked (stopped by --seconds 0.0001)');
    expect(r.status).toBe(1);
  }, 60_000);

  it('passes, naming the count, when it runs every step', () => {
    const r = soak(['--steps', '2000']);
    expect(lastLine(r.stdout)).toBe('  ok: 2,000 of 2,000 steps');
    expect(r.status).toBe(0);
  }, 60_000);
});
