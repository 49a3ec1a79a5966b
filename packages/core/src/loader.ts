import type { Pendula } from './pendula.js';
import { instantiate, type LoadOptions } from './load.js';

export type { LoadOptions, WasmSource } from './load.js';

/**
 * What to do when the default module is not where this file expects it: the usual cause is a
 * bundler that moved this code into a bundle of its own and left `wasm/pendula.wasm` behind
 * (esbuild, rollup, Vite 7's dev pre-bundling), which would otherwise surface as a bare ENOENT or
 * 404.
 */
const DEFAULT_SOURCE_HINT =
  ". @pendula/core looks for wasm/pendula.wasm next to its own files, and a bundler may have moved them: " +
  "import { loadPendula } from '@pendula/core/inline' instead (the module embedded, nothing to copy), " +
  "or copy node_modules/@pendula/core/wasm/pendula.wasm to your output and pass its URL or bytes, " +
  "e.g. loadPendula({ wasm: new URL('./pendula.wasm', import.meta.url) }). " +
  'See https://github.com/pendula/pendula/tree/main/packages/core#bundlers';

/** The shipped module, found relative to this file both in `src/` and in `dist/`. */
function defaultUrl(): URL {
  return new URL('../wasm/pendula.wasm', import.meta.url);
}

/**
 * Loads and instantiates the Pendula core. Call once and share the result: every world made
 * from it lives in the same WebAssembly memory.
 *
 * ```ts
 * const pendula = await loadPendula();
 * const world = pendula.createWorld();
 * ```
 * @throws PendulaError `LOAD_FAILED` when the module cannot be fetched or compiled,
 *   `ABI_MISMATCH` when it is not the version this package was built for.
 */
export async function loadPendula(options: LoadOptions = {}): Promise<Pendula> {
  return instantiate(options, defaultUrl, DEFAULT_SOURCE_HINT);
}
