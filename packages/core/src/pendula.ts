import { WORLD_DEF, type Exports } from './abi.js';
import { invalidArgument, PendulaError } from './errors.js';
import { Heap } from './heap.js';
import { aggregateCode, checkOptions, integerInRange, iterationsValue, settlingCode } from './validate.js';
import { DEFAULT_WORLD_OPTIONS, type Gains, type GainsOptions, type WorldOptions } from './types.js';
import { World } from './world.js';

const GAINS_KEYS = ['settling', 'tolerance'] as const;
const WORLD_KEYS = ['integrator', 'settling', 'tolerance', 'maxStep', 'maxSubsteps', 'iterations', 'aggregate', 'sleep', 'coupling', 'fineSteps', 'maxDelta'] as const;

let warnedHeapInUse = false;

/** A loaded Pendula core (from {@link loadPendula}): makes worlds and computes gains. */
export class Pendula {
  /** @internal */
  readonly heap: Heap;

  /** @internal The compiled module this instance runs (a pool's workers instantiate it too). */
  readonly module: WebAssembly.Module | null;

  /** @internal Use `loadPendula()`. */
  constructor(exports: Exports, module: WebAssembly.Module | null = null) {
    this.heap = new Heap(exports);
    this.module = module;
  }

  /** @internal */
  markDead(): void {
    this.heap.dead = true;
  }

  /**
   * Spring gains per unit mass for a settling time and a damping ratio, as a world computes them.
   * @param settlingTime Ts, s, in [1e-3, 1e3].
   * @param dampingRatio ζ in [1e-3, 1e3].
   */
  gains(settlingTime: number, dampingRatio: number, options: GainsOptions = {}): Gains {
    this.heap.checkAlive();
    checkOptions(options, GAINS_KEYS, 'options');
    if (typeof settlingTime !== 'number') throw invalidArgument('settlingTime', 'a number', settlingTime);
    if (typeof dampingRatio !== 'number') throw invalidArgument('dampingRatio', 'a number', dampingRatio);
    const tolerance = options.tolerance ?? 0.05;
    if (typeof tolerance !== 'number') throw invalidArgument('tolerance', 'a number', tolerance);
    const settling = settlingCode(options.settling ?? 'exact', 'settling');
    const out = this.heap.scratch;
    this.heap.check(this.heap.exports.pdl_Gains(settlingTime, dampingRatio, settling, tolerance, out));
    const f64 = this.heap.f64;
    const at = out >> 3;
    return { w0: f64[at]!, k: f64[at + 1]!, c: f64[at + 2]!, unitSettlingTime: f64[at + 3]! };
  }

  /** A new, empty world. Dispose it (or let `using` do it) when done. */
  createWorld(options: WorldOptions = {}): World {
    this.heap.checkAlive();
    checkOptions(options, WORLD_KEYS, 'options');
    const heap = this.heap;
    const def = heap.scratch;
    heap.exports.pdl_DefaultWorldDef(def);
    const f64 = heap.f64, i32 = heap.i32;
    if (options.tolerance !== undefined) {
      if (typeof options.tolerance !== 'number') throw invalidArgument('tolerance', 'a number', options.tolerance);
      f64[(def + WORLD_DEF.tolerance) >> 3] = options.tolerance;
    }
    if (options.maxStep !== undefined) {
      if (typeof options.maxStep !== 'number') throw invalidArgument('maxStep', 'a number', options.maxStep);
      f64[(def + WORLD_DEF.maxStep) >> 3] = options.maxStep;
    }
    if (options.maxSubsteps !== undefined) {
      i32[(def + WORLD_DEF.maxSubsteps) >> 2] = integerInRange(options.maxSubsteps, 'maxSubsteps', 1, 10000);
    }
    if (options.integrator !== undefined) {
      const code = ['exact', 'verlet'].indexOf(options.integrator);
      if (code < 0) throw invalidArgument('integrator', "'exact' or 'verlet'", options.integrator);
      i32[(def + WORLD_DEF.integrator) >> 2] = code;
    }
    if (options.settling !== undefined) i32[(def + WORLD_DEF.settling) >> 2] = settlingCode(options.settling, 'settling');
    if (options.iterations !== undefined) i32[(def + WORLD_DEF.iterations) >> 2] = iterationsValue(options.iterations, 'iterations');
    if (options.aggregate !== undefined) i32[(def + WORLD_DEF.aggregate) >> 2] = aggregateCode(options.aggregate, 'aggregate');
    if (options.sleep !== undefined) {
      if (typeof options.sleep !== 'boolean') throw invalidArgument('sleep', 'a boolean', options.sleep);
      i32[(def + WORLD_DEF.sleep) >> 2] = options.sleep ? 1 : 0;
    }
    if (options.fineSteps !== undefined) {
      if (typeof options.fineSteps !== 'boolean') throw invalidArgument('fineSteps', 'a boolean', options.fineSteps);
      i32[(def + WORLD_DEF.wholeSubsteps) >> 2] = options.fineSteps ? 0 : 1;
    }
    if (options.coupling !== undefined) {
      const code = ['tree', 'joint'].indexOf(options.coupling);
      if (code < 0) throw invalidArgument('coupling', "'tree' or 'joint'", options.coupling);
      i32[(def + WORLD_DEF.coupling) >> 2] = code;
    }
    let maxDelta = DEFAULT_WORLD_OPTIONS.maxDelta;
    if (options.maxDelta !== undefined) {
      maxDelta = options.maxDelta;
      if (typeof maxDelta !== 'number') throw invalidArgument('maxDelta', 'a number of seconds in (0, 1]', maxDelta);
      if (!(maxDelta > 0 && maxDelta <= 1)) {
        throw new PendulaError(Number.isNaN(maxDelta) ? 'INVALID_ARGUMENT' : 'OUT_OF_RANGE', `maxDelta must be in (0, 1] s, got ${maxDelta}`, 'maxDelta', maxDelta);
      }
    }
    const id = heap.exports.pdl_World_Create(def);
    if (!id) throw heap.lastError();
    return new World(heap, id, maxDelta);
  }

  /** Bytes of the WASM heap in use by worlds, trees, cloths and scratch (for leak checks). */
  heapBytes(): number {
    return this.heap.exports.pdl_HeapInUse();
  }

  /** @deprecated Use {@link Pendula.heapBytes}. */
  heapInUse(): number {
    if (!warnedHeapInUse) {
      warnedHeapInUse = true;
      console.warn('@pendula/core: pendula.heapInUse() is deprecated, use pendula.heapBytes()');
    }
    return this.heapBytes();
  }

  /** The module's WebAssembly memory (its buffer changes when it grows). */
  get memory(): WebAssembly.Memory {
    return this.heap.exports.memory;
  }
}
