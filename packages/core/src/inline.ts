/**
 * `@pendula/core/inline`: the same API as `@pendula/core`, with the WebAssembly core embedded
 * (base64) in the JavaScript, so that it loads with zero configuration in any bundler, in Node,
 * in workers and from a CDN: no `.wasm` file to serve, copy or locate.
 *
 * ```ts
 * import { loadPendula } from '@pendula/core/inline';
 * const pendula = await loadPendula();   // the embedded module; `{ wasm }` still overrides it
 * ```
 *
 * The embedded bytes are generated at build time from the package's own `wasm/pendula.wasm`
 * (`scripts/embed-wasm.mjs`), so both entries run the same module, bit for bit. The price is
 * about a third more bytes than the `.wasm` (base64), decoded once per {@link loadPendula} call.
 * @packageDocumentation
 */
import { PendulaError } from './errors.js';
import { wasmBase64 } from './generated/wasm-inline.js';
import { instantiate, type LoadOptions } from './load.js';
import type { Pendula } from './pendula.js';

// What index.ts exports, but for loadPendula, which is this file's own. Listed rather than
// `export * from './index.js'`: index.ts imports loader.ts, whose
// `new URL('../wasm/pendula.wasm', import.meta.url)` makes Vite and webpack emit the .wasm into
// any build that reaches it, used or not. (The packaging test checks that both entries export
// the same names, and that a Vite build of this entry holds no .wasm.)
export type { LoadOptions, WasmSource } from './load.js';
export { Pendula } from './pendula.js';
export { World, Tree } from './world.js';
export { Cloth, type ClothOptions } from './cloth.js';
export { Collider } from './collider.js';
export { PendulaError, type PendulaErrorCode } from './errors.js';
export {
  DEFAULT_JOINT_PARAMS,
  DEFAULT_WORLD_OPTIONS,
  type Aggregate,
  type ColliderOptions,
  type ColliderScope,
  type ColliderShape,
  type PerturbOptions,
  type StepStats,
  type Gains,
  type GainsOptions,
  type Coupling,
  type Integrator,
  type JointDef,
  type JointParams,
  type ResolvedJointParams,
  type Quat,
  type SettlingMode,
  type TargetSpace,
  type TreeDef,
  type Vec3,
  type XYZ,
  type XYZW,
  type WindOptions,
  type WorldOptions,
} from './types.js';

/** A base64 character's value, 0 to 63, or -1. No table: nothing is allocated. */
function sextet(c: number): number {
  if (c >= 65 && c <= 90) return c - 65; // A-Z
  if (c >= 97 && c <= 122) return c - 71; // a-z: 26..51
  if (c >= 48 && c <= 57) return c + 4; // 0-9: 52..61
  if (c === 43) return 62; // +
  if (c === 47) return 63; // /
  return -1;
}

/**
 * Decodes padded or unpadded base64 straight into one `Uint8Array`: no intermediate binary
 * string (as `atob` would make) and no Node-only API.
 */
function decodeBase64(text: string): Uint8Array<ArrayBuffer> {
  let end = text.length;
  while (end > 0 && text.charCodeAt(end - 1) === 61) end--; // trailing '='
  const out = new Uint8Array((end * 3) >>> 2);
  let acc = 0;
  let bits = 0;
  let j = 0;
  for (let i = 0; i < end; i++) {
    const v = sextet(text.charCodeAt(i));
    if (v < 0) {
      throw new PendulaError('LOAD_FAILED', `the embedded Pendula WebAssembly module is corrupt (character ${i} is not base64)`);
    }
    acc = ((acc << 6) | v) & 0xffffff;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out[j++] = (acc >>> bits) & 0xff;
    }
  }
  return out;
}

/**
 * Loads and instantiates the Pendula core, by default from the module embedded in this entry.
 * Otherwise the same as `loadPendula` of `@pendula/core`: call once and share the result.
 *
 * ```ts
 * const pendula = await loadPendula();
 * const world = pendula.createWorld();
 * ```
 * @param options `wasm` overrides the embedded module (bytes, a URL, a `Response` or a
 *   `WebAssembly.Module`).
 * @throws PendulaError `LOAD_FAILED` when the module cannot be compiled,
 *   `ABI_MISMATCH` when it is not the version this package was built for.
 */
export async function loadPendula(options: LoadOptions = {}): Promise<Pendula> {
  return instantiate(options, () => decodeBase64(wasmBase64), '');
}
