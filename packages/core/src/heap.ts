import { Status, type Exports } from './abi.js';
import { errorFromCore, PendulaError, type ErrorContext } from './errors.js';
import type { Quat, Vec3, XYZW } from './types.js';

/** Bytes of permanent scratch: room for a joint's params and a few vectors. */
const SCRATCH_BYTES = 256;

/**
 * Thrown by the module's `proc_exit` import (reached only through `abort()`), so that the call
 * that aborted unwinds out of the WebAssembly code and is reported like a trap.
 * @internal
 */
export class CoreExit extends Error {
  constructor(readonly code: number) {
    super(`abort (proc_exit ${code})`);
  }
}

type Fn = (...args: number[]) => unknown;

/**
 * The module's memory, seen from TypeScript: typed-array views re-created only when the buffer
 * changes (memory growth detaches the old one), a scratch area for staging small inputs, and the
 * translation of failures into PendulaErrors. Internal to the package.
 *
 * Every export is called through a guard: a call after the instance died throws ABORTED, and a
 * trap inside a call (a `WebAssembly.RuntimeError`, an abort through `proc_exit`, a stack
 * overflow) kills the instance, since its memory may be half-updated, and throws ABORTED too.
 * The guard is a closure of fixed arity with a try/catch that costs nothing while nothing throws,
 * and allocates nothing.
 * @internal
 */
export class Heap {
  readonly exports: Exports;
  readonly scratch: number;
  dead = false;
  /** The stale-view guard is on (`loadPendula({ debug: true })`). */
  debug = false;
  /** What killed the instance, for the messages of every later call. */
  private reason = '';
  private buffer: ArrayBuffer | null = null;
  private f64View!: Float64Array;
  private i32View!: Int32Array;
  private dataView!: DataView;

  constructor(raw: Exports) {
    this.exports = guardExports(raw, this);
    this.scratch = this.exports.pdl_Alloc(SCRATCH_BYTES);
    if (!this.scratch) throw new PendulaError('OUT_OF_MEMORY', 'could not allocate the scratch area of the Pendula core');
  }

  /** The current buffer; views made on an older one are stale. */
  get memoryBuffer(): ArrayBuffer {
    return this.exports.memory.buffer as ArrayBuffer;
  }

  private refresh(): void {
    const buffer = this.memoryBuffer;
    if (buffer === this.buffer) return;
    this.buffer = buffer;
    this.f64View = new Float64Array(buffer);
    this.i32View = new Int32Array(buffer);
    this.dataView = new DataView(buffer);
  }

  get f64(): Float64Array {
    this.refresh();
    return this.f64View;
  }

  get i32(): Int32Array {
    this.refresh();
    return this.i32View;
  }

  checkAlive(): void {
    if (this.dead) throw this.abortedError();
  }

  /** With the stale-view guard on: throws STALE_VIEW if a view of freed memory was written. */
  checkStaleViews(): void {
    if (!this.debug) return;
    const written = this.exports.pdl_StaleWrites();
    if (written > 0) {
      throw new PendulaError(
        'STALE_VIEW',
        `a view kept after dispose() was written (${written} freed block${written === 1 ? '' : 's'} of memory changed): ` +
          'typed arrays of a tree or cloth die with it; read them again from a live object (nothing was stepped)',
      );
    }
  }

  /** The error of every call into a dead instance. */
  abortedError(cause?: unknown): PendulaError {
    const err = new PendulaError(
      'ABORTED',
      `the Pendula core trapped (${this.reason || 'abort'}) and this instance is dead; load a new instance with loadPendula()`,
    );
    if (cause !== undefined) (err as { cause?: unknown }).cause = cause;
    return err;
  }

  /**
   * An exception out of export `name`: a trap kills the instance (its memory may be half-updated)
   * and becomes ABORTED; anything else (a bad argument type, before the call ran) is returned as is.
   */
  trapped(e: unknown, name: string): unknown {
    let reason: string;
    if (e instanceof CoreExit) reason = `${e.message} in ${name}`;
    else if (e instanceof WebAssembly.RuntimeError || e instanceof RangeError) reason = `${e.name}: ${e.message} in ${name}`;
    else if (e instanceof PendulaError && e.code === 'ABORTED') reason = `${e.message} in ${name}`;
    else return e;
    if (!this.reason) this.reason = reason;
    this.dead = true;
    return this.abortedError(e);
  }

  /** The last failure of the core, as a PendulaError. */
  lastError(ctx?: ErrorContext): PendulaError {
    this.refresh();
    return errorFromCore(this.dataView, this.exports.pdl_LastError(), ctx);
  }

  /**
   * Throws the core's last failure unless status is Ok. Takes the error context as plain values,
   * so that the calls that succeed (every frame) allocate nothing.
   */
  check(status: Status, jointCount = -1): void {
    if (status !== Status.Ok) throw this.lastError(jointCount >= 0 ? { jointCount } : {});
  }

  /** Writes n numbers of v as doubles at byte address ptr (8-aligned). */
  writeF64(ptr: number, v: Vec3 | Quat, n: number): void {
    const f64 = this.f64;
    const at = ptr >> 3;
    if (typeof (v as ArrayLike<number>).length === 'number') {
      for (let i = 0; i < n; i++) f64[at + i] = (v as ArrayLike<number>)[i]!;
      return;
    }
    const o = v as XYZW;  // named loads, as in checkVector: no boxing
    f64[at] = o.x;
    f64[at + 1] = o.y;
    f64[at + 2] = o.z;
    if (n === 4) f64[at + 3] = o.w;
  }
}

/** The exports, each function behind a guard of its own arity (no rest arguments: no allocation). */
function guardExports(raw: Exports, heap: Heap): Exports {
  const out: Record<string, unknown> = {};
  for (const [name, value] of Object.entries(raw)) {
    out[name] = typeof value === 'function' ? guard(value as Fn, name, heap) : value;
  }
  return Object.freeze(out) as unknown as Exports;
}

function guard(f: Fn, name: string, heap: Heap): Fn {
  // The arguments are made numbers before the call (unary plus, as the call itself would), so that
  // whatever a caller's valueOf throws (a RangeError too) comes out before the core runs and is
  // not taken for a trap: only an exception from inside the call kills the instance.
  switch (f.length) {
    case 0:
      return () => {
        if (heap.dead) throw heap.abortedError();
        try { return f(); } catch (e) { throw heap.trapped(e, name); }
      };
    case 1:
      return (a: number) => {
        if (heap.dead) throw heap.abortedError();
        const x = +a;
        try { return f(x); } catch (e) { throw heap.trapped(e, name); }
      };
    case 2:
      return (a: number, b: number) => {
        if (heap.dead) throw heap.abortedError();
        const x = +a, y = +b;
        try { return f(x, y); } catch (e) { throw heap.trapped(e, name); }
      };
    case 3:
      return (a: number, b: number, c: number) => {
        if (heap.dead) throw heap.abortedError();
        const x = +a, y = +b, z = +c;
        try { return f(x, y, z); } catch (e) { throw heap.trapped(e, name); }
      };
    case 4:
      return (a: number, b: number, c: number, d: number) => {
        if (heap.dead) throw heap.abortedError();
        const x = +a, y = +b, z = +c, w = +d;
        try { return f(x, y, z, w); } catch (e) { throw heap.trapped(e, name); }
      };
    case 5:
      return (a: number, b: number, c: number, d: number, e: number) => {
        if (heap.dead) throw heap.abortedError();
        const x = +a, y = +b, z = +c, w = +d, v = +e;
        try { return f(x, y, z, w, v); } catch (err) { throw heap.trapped(err, name); }
      };
    default:
      return (...args: number[]) => {
        if (heap.dead) throw heap.abortedError();
        const xs = args.map((a) => +a);
        try { return f(...xs); } catch (e) { throw heap.trapped(e, name); }
      };
  }
}
