/**
 * The stats line: pendulums simulated, pendulums in awake trees, the step time (a moving median
 * over the last 60 frames of capture + world.step + apply/update, measured with
 * performance.now(); rendering excluded) and the frame rate.
 */
import type { Tree } from '@pendula/core';

const WINDOW = 60; // frames in the moving median
const REFRESH = 250; // ms between updates of the text

/**
 * A moving median of the last 60 samples. Browsers coarsen performance.now() to 100 µs unless the
 * page is cross-origin isolated (the demo's vite config sends the headers for that: 5 µs); with
 * a coarse clock the median of per-frame times is 0 or 100 µs, so {@link StepTimer.value} falls
 * back to the mean, which the clock's jitter keeps close to the true time.
 */
export class StepTimer {
  private readonly samples = new Float64Array(WINDOW);
  private readonly sorted = new Float64Array(WINDOW);
  private count = 0;
  private head = 0;
  /** True when the clock is fine enough for a median (`crossOriginIsolated`). */
  readonly fineClock = globalThis.crossOriginIsolated === true;

  /** Adds one frame's time, ms. */
  add(ms: number): void {
    this.samples[this.head] = ms * 1000;
    this.head = (this.head + 1) % WINDOW;
    this.count = Math.min(this.count + 1, WINDOW);
  }

  /** µs per frame: the median of the window (the mean with a coarse clock); 0 before any sample. */
  get value(): number {
    const n = this.count;
    if (n === 0) return 0;
    const window = this.sorted.subarray(0, n);
    window.set(this.samples.subarray(0, n));
    if (!this.fineClock) return window.reduce((a, b) => a + b, 0) / n;
    window.sort();
    return n % 2 ? window[(n - 1) / 2]! : (window[n / 2 - 1]! + window[n / 2]!) / 2;
  }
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

  constructor(private readonly element: HTMLElement) {}

  /** Called once per rendered frame. */
  update(now: number, joints: number, active: number, stepMicros: number, fineClock: boolean): void {
    this.frames++;
    if (now - this.since < REFRESH) return;
    this.fps = (1000 * this.frames) / (now - this.since);
    this.frames = 0;
    this.since = now;
    const step = fineClock
      ? `step ${stepMicros.toFixed(0)} µs (capture + step + apply, median of 60 frames)`
      : `step ≈${stepMicros.toFixed(0)} µs (mean of 60 frames: a 100 µs clock, the page is not cross-origin isolated)`;
    this.element.textContent = `joints ${joints} · active ${active} · ${step} · ${this.fps.toFixed(0)} fps`;
  }
}
