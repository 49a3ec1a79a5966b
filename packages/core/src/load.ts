// The loader shared by both entries: compiles a module from any source, instantiates it, checks
// its ABI. It holds no default module: `loader.ts` (the default entry) adds the shipped file's
// URL, `inline.ts` the embedded bytes. Kept apart so that the inline entry's module graph never
// holds `new URL('../wasm/pendula.wasm', import.meta.url)`, which bundlers (Vite, webpack) turn
// into an emitted copy of the .wasm even where nothing calls it.
import { ABI_VERSION, CLOTH_DEF, COLLIDER_DEF, ERROR_INFO, JOINT_DEF, JOINT_PARAMS, WIND_DEF, WORLD_DEF, type Exports } from './abi.js';
import { invalidArgument, PendulaError } from './errors.js';
import { CoreExit } from './heap.js';
import { Pendula } from './pendula.js';
import { checkOptions } from './validate.js';

/** Where the module comes from. */
export type WasmSource =
  | BufferSource
  | URL
  | string
  | Response
  | PromiseLike<Response>
  | WebAssembly.Module;

/** Options of `loadPendula` (of either entry). */
export interface LoadOptions {
  /**
   * The compiled core: its bytes, a URL (or URL string) to fetch (or to read, for `file:` URLs
   * in Node), a `Response`, or an already compiled `WebAssembly.Module`.
   * @default `@pendula/core`: the `wasm/pendula.wasm` shipped in the package, found next to its
   *   code (`new URL('../wasm/pendula.wasm', import.meta.url)`); `@pendula/core/inline`: the
   *   module embedded in its JavaScript
   */
  wasm?: WasmSource;
  /**
   * The stale-view guard, for development: the memory of a disposed tree or cloth is filled with
   * NaN and kept from reuse (up to 16 MB, oldest released first), so a typed array kept past
   * `dispose()` reads NaN instead of another tree's state, and writing it makes the next
   * `world.step()` throw `STALE_VIEW` instead of silently moving another tree. It costs memory
   * and a scan of the held bytes per step: turn it on in development (`debug: import.meta.env.DEV`
   * in Vite), not in production.
   * @default false
   */
  debug?: boolean;
}

async function readFileUrl(url: URL): Promise<Uint8Array> {
  // Kept out of bundlers' sight: browsers never take this path. A variable alone is not enough
  // for webpack, which turns `import(expression)` into a context module that finds nothing.
  const fsName = 'node:fs/promises';
  const fs = (await import(/* @vite-ignore */ /* webpackIgnore: true */ fsName)) as typeof import('node:fs/promises');
  return fs.readFile(url);
}

async function compile(source: WasmSource): Promise<WebAssembly.Module> {
  if (source instanceof WebAssembly.Module) return source;
  if (typeof source === 'string' || source instanceof URL) {
    const url = source instanceof URL ? source : new URL(source, globalThis.location?.href ?? import.meta.url);
    if (url.protocol === 'file:') return WebAssembly.compile(await readFileUrl(url) as BufferSource);
    return compile(await fetch(url));
  }
  if (ArrayBuffer.isView(source) || source instanceof ArrayBuffer) return WebAssembly.compile(source);
  const response = await (source as PromiseLike<Response>);
  if (!response.ok) throw new Error(`HTTP ${response.status} ${response.statusText} for ${response.url}`);
  const type = response.headers.get('content-type') ?? '';
  if (type.startsWith('application/wasm') && typeof WebAssembly.compileStreaming === 'function') {
    return WebAssembly.compileStreaming(response);
  }
  return WebAssembly.compile(await response.arrayBuffer());
}

/**
 * @internal What both entries' `loadPendula` do: checks the options, compiles `options.wasm` or,
 * when it is undefined, `fallback()` (a failure of which gets `hint` appended: what to do),
 * instantiates it and checks its ABI.
 */
export async function instantiate(options: LoadOptions, fallback: () => WasmSource, hint: string): Promise<Pendula> {
  if (options === null || typeof options !== 'object') throw invalidArgument('options', 'an object { wasm?, debug? }', options);
  checkOptions(options, ['wasm', 'debug'], 'options');
  if (options.debug !== undefined && typeof options.debug !== 'boolean') throw invalidArgument('debug', 'a boolean', options.debug);
  let module: WebAssembly.Module;
  let source = options.wasm;
  try {
    // In the try: a default that cannot even be formed (a CommonJS bundle has no
    // `import.meta.url`) is a LOAD_FAILED with its hint too.
    if (source === undefined) source = fallback();
    module = await compile(source);
  } catch (cause) {
    const where = typeof source === 'string' || source instanceof URL ? ` from ${String(source)}` : '';
    const more = options.wasm === undefined ? hint : '';
    const err = new PendulaError('LOAD_FAILED', `could not load the Pendula WebAssembly module${where}: ${(cause as Error).message ?? cause}${more}`);
    (err as { cause?: unknown }).cause = cause;
    throw err;
  }
  let pendula: Pendula | undefined;
  const imports = {
    env: {
      // Memory grew: typed-array views over the old buffer are detached. Views are re-created
      // lazily, on the next access that sees a different buffer.
      emscripten_notify_memory_growth: (_index: number): void => {},
    },
    wasi_snapshot_preview1: {
      // Only reachable through abort(): the instance cannot be trusted after it. The exception
      // unwinds the WebAssembly call; the export's guard (heap.ts) turns it into ABORTED.
      proc_exit: (code: number): never => {
        pendula?.markDead();
        throw new CoreExit(code);
      },
    },
  };
  let instance: WebAssembly.Instance;
  try {
    instance = await WebAssembly.instantiate(module, imports);
  } catch (cause) {
    throw new PendulaError('LOAD_FAILED', `could not instantiate the Pendula WebAssembly module: ${(cause as Error).message}`);
  }
  const exports = instance.exports as unknown as Exports;
  if (typeof exports.pdl_AbiVersion !== 'function' || typeof exports.pdl_SizeOf !== 'function') {
    throw new PendulaError('ABI_MISMATCH', 'the WebAssembly module is not the Pendula core: it has no pdl_AbiVersion and pdl_SizeOf exports');
  }
  exports._initialize?.();
  const version = exports.pdl_AbiVersion();
  const sizes = [WORLD_DEF.size, JOINT_PARAMS.size, JOINT_DEF.size, ERROR_INFO.size, CLOTH_DEF.size, WIND_DEF.size, COLLIDER_DEF.size];
  const actual = sizes.map((_, i) => exports.pdl_SizeOf(i));
  if (version !== ABI_VERSION || actual.some((s, i) => s !== sizes[i])) {
    throw new PendulaError(
      'ABI_MISMATCH',
      `the Pendula WebAssembly module has ABI version ${version} (struct sizes ${actual.join(', ')}), ` +
        `but this @pendula/core expects version ${ABI_VERSION} (sizes ${sizes.join(', ')}): rebuild it with wasm/build-wasm.sh`,
    );
  }
  pendula = new Pendula(exports, module);
  if (options.debug) {
    exports.pdl_SetDebug(1);
    pendula.heap.debug = true;
  }
  return pendula;
}
