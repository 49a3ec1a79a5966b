// The demo's frame rate in headless Chromium (software WebGL: SwiftShader), at the quality the
// page picks for it ('low': half resolution, no antialiasing) and at ?quality=full, side by side
// for each 3D scene, with the step time the page measures. Run `npm run build:demo` first.
//
//   node scripts/demo-fps.mjs [seconds per page, default 8] [scene ...]
import { existsSync, readFileSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const dist = fileURLToPath(new URL('../demo/dist/', import.meta.url));
if (!existsSync(join(dist, 'index.html'))) throw new Error('demo-fps: no demo/dist: run `npm run build:demo` first');
const seconds = Number(process.argv[2] ?? 8);
const scenes = process.argv.length > 3 ? process.argv.slice(3) : ['characters', 'mocap', 'octopus', 'cloth', 'ropes'];
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm', '.json': 'application/json' };

const server = createServer((req, res) => {
  let file = join(dist, normalize(new URL(req.url ?? '/', 'http://x').pathname).replace(/^(\.\.[/\\])+/, ''));
  if (!file.startsWith(dist) || !existsSync(file) || statSync(file).isDirectory()) file = join(dist, 'index.html');
  res.writeHead(200, {
    'content-type': TYPES[extname(file)] ?? 'application/octet-stream',
    'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp',
  });
  res.end(readFileSync(file));
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
});
console.log(`| scene | quality | fps | step (µs, capture + step + apply) |\n|---|---|---|---|`);
let renderer = '';
try {
  for (const scene of scenes) {
    for (const quality of ['', 'full']) {
      const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
      await page.goto(`${base}?scene=${scene}${quality ? `&quality=${quality}` : ''}`);
      await page.waitForFunction(() => window.__pendula?.ready === true, null, { timeout: 120_000 });
      const f0 = await page.evaluate(() => window.__pendula.frames), t0 = Date.now();
      await page.waitForTimeout(seconds * 1000);
      const s = await page.evaluate(() => window.__pendula);
      renderer = s.rendering.renderer;
      const fps = (s.frames - f0) / ((Date.now() - t0) / 1000);
      console.log(`| ${scene} | ${s.rendering.quality}${quality ? '' : ' (chosen)'} | ${fps.toFixed(1)} | ${s.stepMicros.toFixed(0)} |`);
      await page.close();
    }
  }
  console.log(`\nrenderer: ${renderer}`);
} finally {
  await browser.close();
  server.close();
}
