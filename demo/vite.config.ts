import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const here = (p: string): string => fileURLToPath(new URL(p, import.meta.url));

// The demo runs straight from the TypeScript sources of @pendula/core and @pendula/three, so
// `npm start` needs no prior build. Only the bare specifiers are aliased:
// '@pendula/core/wasm/pendula.wasm' still goes through the package exports.
export default defineConfig({
  root: here('.'),
  resolve: {
    alias: [
      { find: /^@pendula\/core$/, replacement: here('../packages/core/src/index.ts') },
      { find: /^@pendula\/three$/, replacement: here('../packages/three/src/index.ts') },
    ],
    dedupe: ['three'], // one copy for the demo and the adapter's sources
  },
  server: {
    host: '127.0.0.1',
    port: 5173,
    strictPort: true,
    // The repository root: the demo, packages/*/src, packages/core/wasm/pendula.wasm and assets/.
    fs: { allow: [here('..')] },
  },
  preview: { host: '127.0.0.1', port: 4173 },
  // The characters scene's chunk carries three.js (~650 kB minified): warn only above that.
  build: { target: 'es2022', outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1000 },
});
