import { Status, type Exports } from './abi.js';
import { errorFromCore, PendulaError, type ErrorContext } from './errors.js';

/** Bytes of permanent scratch: room for a joint's params and a few vectors. */
const SCRATCH_BYTES = 256;

/**
 * The module's memory, seen from TypeScript: typed-array views re-created only when the buffer
 * changes (memory growth detaches the old one), a scratch area for staging small inputs, and the
 * translation of failures into PendulaErrors. Internal to the package.
 * @internal
 */
export class Heap {
  readonly exports: Exports;
  readonly scratch: number;
  dead = false;
  private buffer: ArrayBuffer | null = null;
  private f64View!: Float64Array;
  private i32View!: Int32Array;
  private dataView!: DataView;

  constructor(exports: Exports) {
    this.exports = exports;
    this.scratch = exports.pdl_Alloc(SCRATCH_BYTES);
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
    if (this.dead) throw new PendulaError('ABORTED', 'this Pendula instance aborted earlier; load a new one with loadPendula()');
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
  writeF64(ptr: number, v: ArrayLike<number>, n: number): void {
    const f64 = this.f64;
    const at = ptr >> 3;
    for (let i = 0; i < n; i++) f64[at + i] = v[i] as number;
  }
}
