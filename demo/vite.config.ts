import { defineConfig } from 'vite';

// The demo imports @pendula/core and @pendula/three like a user would: through their package
// exports, i.e. the built dist/ (run `npm run build` at the root first). Nothing here is needed
// for the WASM: the core finds it with `new URL('../wasm/pendula.wasm', import.meta.url)`, which
// vite serves in dev and copies into dist/assets in a build.
//
// The headers make the page cross-origin isolated, so that performance.now() has 5 µs resolution
// instead of 100 µs (the stats line's step time); the demo works without them.
const isolated = { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' };

export default defineConfig({
  server: { host: '127.0.0.1', port: 5173, strictPort: true, headers: isolated },
  preview: { host: '127.0.0.1', port: 4173, headers: isolated },
  // Scene chunks carry three.js (~650 kB minified): warn only above that.
  build: { target: 'es2022', outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1000 },
});
