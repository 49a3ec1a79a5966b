// What the examples' end-to-end tests share (worker.test.ts, pool.test.ts): Vite builds an example
// as a user would into a temp dir, a small server serves it, and Debian's Chromium runs it headless.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, statSync } from 'node:fs';
import { createServer, type Server } from 'node:http';
import { tmpdir } from 'node:os';
import { extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium, type Browser } from 'playwright-core';

export const CHROMIUM = '/usr/bin/chromium';
export const root = fileURLToPath(new URL('../../', import.meta.url));
export const haveChromium = existsSync(CHROMIUM);
if (!haveChromium && process.env.CI === 'true') throw new Error(`e2e: ${CHROMIUM} is missing; .ci/run installs Debian's chromium`);

const TYPES: Record<string, string> = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm' };

/**
 * Serves dir on a free port; every request's path goes into `requests`. isolated: with the headers
 * that make a page cross-origin isolated (COOP same-origin, COEP require-corp).
 */
export function serve(dir: string, requests: string[] = [], isolated = false): Promise<{ server: Server; url: string }> {
  const server = createServer((req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname)).replace(/^(\.\.[/\\])+/, '');
    requests.push(path);
    const file = join(dir, path === '/' ? 'index.html' : path);
    if (!file.startsWith(dir) || !existsSync(file) || statSync(file).isDirectory()) { res.writeHead(404); res.end(); return; }
    const headers: Record<string, string> = { 'content-type': TYPES[extname(file)] ?? 'application/octet-stream' };
    if (isolated) Object.assign(headers, { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' });
    res.writeHead(200, headers);
    res.end(readFileSync(file));
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => {
    const a = server.address();
    resolve({ server, url: `http://127.0.0.1:${typeof a === 'object' && a ? a.port : 0}/` });
  }));
}

/** Builds examples/<name> with Vite into a new temp dir (returned); needs the packages built. */
export function buildExample(name: string): string {
  if (!existsSync(join(root, 'packages/core/dist/index.js'))) throw new Error(`e2e ${name}: packages/core/dist is missing: run \`npm run build\``);
  const out = mkdtempSync(join(tmpdir(), `pendula-${name}-`));
  const vite = spawnSync(process.execPath, [join(root, 'node_modules/vite/bin/vite.js'), 'build', join(root, 'examples', name), '--outDir', out, '--emptyOutDir', '--logLevel', 'warn'], {
    cwd: root, encoding: 'utf8', timeout: 120_000,
  });
  if (vite.status !== 0) throw new Error(`vite build examples/${name} failed (exit ${vite.status}):\n${vite.stdout}\n${vite.stderr}`);
  return out;
}

/** Headless Chromium with the flags this machine needs. */
export function launchChromium(): Promise<Browser> {
  return chromium.launch({
    executablePath: CHROMIUM,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
  });
}
