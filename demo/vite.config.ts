import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const here = (p: string): string => fileURLToPath(new URL(p, import.meta.url));

// The demo runs straight from the TypeScript sources of @pendula/core, so `npm start` needs no
// prior build. Only the bare specifier is aliased: '@pendula/core/wasm/pendula.wasm' still goes
// through the package exports.
export default defineConfig({
  root: here('.'),
  resolve: {
    alias: [{ find: /^@pendula\/core$/, replacement: here('../packages/core/src/index.ts') }],
  },
  server: {
    host: '127.0.0.1',
    port: 5173,
    strictPort: true,
    // The repository root: the demo, packages/core/src and packages/core/wasm/pendula.wasm.
    fs: { allow: [here('..')] },
  },
  preview: { host: '127.0.0.1', port: 4173 },
  build: { target: 'es2022', outDir: 'dist', emptyOutDir: true },
});
