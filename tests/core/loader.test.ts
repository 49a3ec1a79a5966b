// The loader: every source it accepts, the imports the module may have, failures it reports.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { loadPendula, PendulaError } from '@pendula/core';

const wasmUrl = new URL('../../packages/core/wasm/pendula.wasm', import.meta.url);
const bytes = readFileSync(wasmUrl);

async function works(p: Awaited<ReturnType<typeof loadPendula>>): Promise<void> {
  const w = p.createWorld();
  const t = w.addTree({ joints: [{ parent: -1, tail: [0, -1, 0] }] });
  t.perturb(0, [0.5, 0, 0]);
  w.step(1 / 60);
  expect(t.errors[0]).toBeGreaterThan(0.4);
  w.dispose();
}

describe('loadPendula', () => {
  it('finds the shipped module by default', async () => { await works(await loadPendula()); });
  it('takes bytes', async () => { await works(await loadPendula({ wasm: new Uint8Array(bytes) })); });
  it('takes a file URL and a compiled module', async () => {
    await works(await loadPendula({ wasm: wasmUrl }));
    await works(await loadPendula({ wasm: await WebAssembly.compile(new Uint8Array(bytes)) }));
  });
  it('takes a Response', async () => {
    await works(await loadPendula({ wasm: new Response(new Uint8Array(bytes), { headers: { 'content-type': 'application/wasm' } }) }));
  });

  it('keeps the import list to what the loader provides', () => {
    const imports = WebAssembly.Module.imports(new WebAssembly.Module(new Uint8Array(bytes)));
    expect(imports.map((i) => `${i.module}.${i.name}`)).toEqual(['env.emscripten_notify_memory_growth']);
  });

  it('reports a broken module as LOAD_FAILED', async () => {
    const e = await loadPendula({ wasm: new Uint8Array([0, 97, 115, 109, 9, 9]) }).catch((x: unknown) => x);
    expect(e).toBeInstanceOf(PendulaError);
    expect((e as PendulaError).code).toBe('LOAD_FAILED');
    const missing = await loadPendula({ wasm: new URL('file:///nonexistent/pendula.wasm') }).catch((x: unknown) => x);
    expect((missing as PendulaError).code).toBe('LOAD_FAILED');
    expect((missing as PendulaError).message).toContain('/nonexistent/pendula.wasm');
  });

  it('refuses options that are not options, and a module that is not the core, as PendulaErrors', async () => {
    // Issue 16: loadPendula(null) and another valid WebAssembly module threw TypeErrors.
    const code = async (options: unknown) => ((await loadPendula(options as never).catch((x: unknown) => x)) as PendulaError);
    for (const options of [null, 5, 'pendula.wasm']) {
      const e = await code(options);
      expect(e).toBeInstanceOf(PendulaError);
      expect(e.code).toBe('INVALID_ARGUMENT');
      expect(e.message).toMatch(/^options must be an object \{ wasm\?, debug\? \}, got /);
    }
    expect((await code({ module: new Uint8Array(bytes) })).message).toBe("options has an unknown field 'module' (known: wasm, debug)");
    const other = await code({ wasm: new WebAssembly.Module(new Uint8Array([0, 97, 115, 109, 1, 0, 0, 0])) });
    expect(other.code).toBe('ABI_MISMATCH');
    expect(other.message).toBe('the WebAssembly module is not the Pendula core: it has no pdl_AbiVersion and pdl_SizeOf exports');
  });

  it('gives every instance its own memory', async () => {
    const a = await loadPendula(), b = await loadPendula();
    expect(a.memory).not.toBe(b.memory);
    const before = b.heapBytes();
    const w = a.createWorld();
    w.addTree({ joints: [{ parent: -1, tail: [0, -1, 0] }] });
    expect(b.heapBytes()).toBe(before);
    w.dispose();
  });
});
