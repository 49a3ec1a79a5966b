import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vitest/config';

const here = (p: string): string => fileURLToPath(new URL(p, import.meta.url));

export default defineConfig({
  resolve: {
    // Tests run against the sources. Only the bare specifiers are aliased, so that subpaths such
    // as '@pendula/core/wasm/pendula.wasm' still resolve through the package exports.
    alias: [
      { find: /^@pendula\/core$/, replacement: here('./packages/core/src/index.ts') },
      { find: /^@pendula\/three$/, replacement: here('./packages/three/src/index.ts') },
      { find: /^@pendula\/vrm$/, replacement: here('./packages/vrm/src/index.ts') },
    ],
  },
  test: {
    include: ['tests/**/*.test.ts'],
    environment: 'node',
    testTimeout: 60000,
  },
});
