/**
 * The stats line: pendulums simulated, pendulums in awake trees, the step time (capture +
 * world.step + apply/update, measured with performance.now(); rendering excluded) and the frame
 * rate.
 */
import type { Tree } from '@pendula/core';

const MEDIAN_WINDOW = 60; // frames in the moving median (fine clock)
const CAPACITY = 2400; // frames kept for the mean (coarse clock): 40 s at 60 fps
const TICKS = 20; // clock ticks a coarse mean must span to be shown as a figure (±1/√20 ≈ 22%)
const FINE = 10; // µs: a clock this fine times one frame's step well enough for a median
const REFRESH = 250; // ms between updates of the text

/**
 * The resolution of `performance.now()`, µs: the smallest step between two different readings,
 * over a few tries (at most ~30 ms of spinning). Browsers coarsen the clock unless the page is
 * cross-origin isolated: Chromium to 100 µs (5 µs isolated), Firefox and Safari to 1 ms or more.
 */
export function clockResolution(): number {
  let best = Infinity;
  const give = performance.now() + 30, stop = Date.now() + 250; // Date.now(): in case the clock never moves
  for (let i = 0; i < 8; i++) {
    const t0 = performance.now();
    let t1 = t0;
    while (t1 === t0 && Date.now() < stop) t1 = performance.now();
    if (t1 > t0) best = Math.min(best, t1 - t0);
    if (t1 > give || Date.now() >= stop) break;
  }
  return Number.isFinite(best) ? best * 1000 : 250_000;
}

/**
 * The step time per frame, µs. With a fine clock ({@link FINE} µs or better) it is the median
 * of the last 60 frames. With a coarse one most frames read 0 and a few read one tick, so a
 * median says nothing; frames start at random points of a tick, so the mean of many is still
 * the true mean: it averages the smallest number of recent frames (at least 60, at most
 * {@link CAPACITY}) whose times add up to {@link TICKS} ticks of the clock.
 */
export class StepTimer {
  private readonly samples = new Float64Array(CAPACITY); // µs, a ring
  private readonly sorted = new Float64Array(MEDIAN_WINDOW);
  private count = 0;
  private head = 0;
  /** µs between the clock's ticks (measured at construction). */
  readonly resolution = clockResolution();
  /** Whether the clock is fine enough for a per-frame median (see {@link FINE}). */
  readonly fineClock = this.resolution <= FINE;
  /** µs per frame: the median, or the mean with a coarse clock; 0 before any sample. */
  value = 0;
  /** How many frames {@link value} is over. */
  frames = 0;
  /** Coarse clock: how many clock ticks the frames of {@link value} add up to (the mean's precision: ±1/√ticks). */
  ticks = 0;

  /** Adds one frame's time, ms, and updates {@link value}. */
  add(ms: number): void {
    this.samples[this.head] = ms * 1000;
    this.head = (this.head + 1) % CAPACITY;
    this.count = Math.min(this.count + 1, CAPACITY);
    if (this.fineClock) this.median();
    else this.mean();
  }

  private median(): void {
    const n = Math.min(this.count, MEDIAN_WINDOW);
    for (let i = 0; i < n; i++) this.sorted[i] = this.samples[(this.head - 1 - i + CAPACITY) % CAPACITY]!;
    const window = this.sorted.subarray(0, n).sort();
    this.value = n % 2 ? window[(n - 1) / 2]! : (window[n / 2 - 1]! + window[n / 2]!) / 2;
    this.frames = n;
  }

  private mean(): void {
    const enough = TICKS * this.resolution;
    let sum = 0, n = 0;
    while (n < this.count && (n < MEDIAN_WINDOW || sum < enough)) sum += this.samples[(this.head - 1 - n++ + CAPACITY) % CAPACITY]!;
    this.value = sum / n;
    this.frames = n;
    this.ticks = sum / this.resolution;
  }
}

/** The stats line's step figure (see {@link StepTimer}). */
export function describeStep(t: StepTimer): string {
  const what = 'capture + step + apply';
  if (t.frames === 0) return 'step: no frame yet';
  if (t.fineClock) return `step ${t.value.toFixed(0)} µs (${what}, median of ${t.frames} frames)`;
  const clock = `the clock ticks in ${t.resolution.toFixed(0)} µs: coarse, the page is not cross-origin isolated`;
  // No tick in n frames: the true mean is most likely below 3 ticks over n (a Poisson bound).
  if (t.ticks === 0) return `step < ${((3 * t.resolution) / t.frames).toFixed(0)} µs (no tick in ${t.frames} frames; ${clock})`;
  const rough = t.ticks < TICKS ? `, rough: ${t.ticks.toFixed(0)} ticks` : '';
  return `step ≈${t.value.toFixed(0)} µs (${what}, mean of ${t.frames} frames${rough}; ${clock})`;
}

/** Pendulums in the trees that are awake (`!tree.sleeping`). */
export function activeJoints(trees: readonly Tree[]): number {
  let n = 0;
  for (const tree of trees) if (!tree.sleeping) n += tree.jointCount;
  return n;
}

/** The largest |swing error| (rad) over the trees' pendulums now. */
export function maxError(trees: readonly Tree[]): number {
  let max = 0;
  for (const tree of trees) {
    const e = tree.errors;
    for (let k = 0; k < e.length; k += 2) {
      const m = Math.sqrt(e[k]! * e[k]! + e[k + 1]! * e[k + 1]!);
      if (m > max) max = m;
    }
  }
  return max;
}

/** Writes the stats line into `element` a few times a second. */
export class StatsLine {
  private frames = 0;
  private since = performance.now();
  private fps = 0;

  /** Appended to the line (the rendering quality, when lowered). */
  suffix = '';

  constructor(private readonly element: HTMLElement) {}

  /** Called once per rendered frame; `fixedStep` (s, or null) and `simTime` (s): the `?fixedStep` mode. */
  update(now: number, joints: number, active: number, timer: StepTimer, fixedStep: number | null = null, simTime = 0): void {
    this.frames++;
    if (now - this.since < REFRESH) return;
    this.fps = (1000 * this.frames) / (now - this.since);
    this.frames = 0;
    this.since = now;
    const fixed = fixedStep === null ? '' : ` · fixed step ${+(fixedStep * 1000).toFixed(2)} ms per frame (${simTime.toFixed(1)} s simulated)`;
    this.element.textContent = `joints ${joints} · active ${active} · ${describeStep(timer)} · ${this.fps.toFixed(0)} fps${fixed}${this.suffix}`;
  }
}
