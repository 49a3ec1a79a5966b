/**
 * `?scene=pendulums`: five independent hanging pendulums, one requested settling time, five
 * damping ratios. Push them (click or space) and watch the plot: in "exact" settling mode every
 * swing error enters the ±5% band at the same vertical mark; in "paper" mode they settle at
 * different times. Drawn in 2D on the #view canvas.
 */
import type { Tree } from '@pendula/core';
import type { SceneDef, SceneInstance } from '../app.js';

const ZETAS = [0.2, 0.5, 0.8, 1, 1.5];
const COLORS = ['#ff6b6b', '#ffb84d', '#f5e663', '#5fd38d', '#5aa9ff'];
const N = ZETAS.length;
const LENGTH = 0.5; // m, anchor to mass point
const SPACING = 0.6; // m between anchors
const TOLERANCE = 0.05; // band: ±5% of the peak
const WINDOW = 3; // s of history in the plot
const CAPACITY = 4096; // samples kept (3 s up to ~1300 fps)
const HOLD = 0.25; // s inside the band before a settling time is shown
const GUI_WIDTH = 320; // px on the right kept for the tuning panel
const DASH = [5, 5];
const SOLID: number[] = [];

/** The five pendulums' recent history: a ring buffer of signed swing errors (nothing allocated per frame). */
class History {
  readonly times = new Float64Array(CAPACITY);
  readonly errors = new Float32Array(CAPACITY * N); // signed swing error (rad), sample-major
  readonly peaks = new Float64Array(N); // max |error| since the last push
  readonly lastOut = new Float64Array(N).fill(Number.NaN); // last time |error| was outside the band since the push
  head = 0;
  count = 0;
  time = 0;
  pushTime = Number.NEGATIVE_INFINITY;

  push(): void {
    this.pushTime = this.time;
    this.peaks.fill(0);
    this.lastOut.fill(Number.NaN);
  }

  record(dt: number, trees: readonly Tree[]): void {
    this.time += dt;
    this.times[this.head] = this.time;
    for (let i = 0; i < N; i++) {
      const tree = trees[i]!;
      const e = tree.errors, tail = tree.tailPositions, anchor = tree.jointPositions;
      // Swing error magnitude, signed by the side the mass point is on.
      const err = Math.hypot(e[0]!, e[1]!) * (tail[0]! >= anchor[0]! ? 1 : -1);
      this.errors[this.head * N + i] = err;
      const mag = Math.abs(err);
      if (mag > this.peaks[i]!) this.peaks[i] = mag;
      if (mag > TOLERANCE * this.peaks[i]!) this.lastOut[i] = this.time;
    }
    this.head = (this.head + 1) % CAPACITY;
    if (this.count < CAPACITY) this.count++;
  }
}

/** Draws the pendulums, their ζ and settling times, and the error plot on a 2D context. */
class Drawing {
  private readonly settleLabels = ZETAS.map(() => '');
  private readonly shownSettle = new Float64Array(N).fill(Number.NaN);

  constructor(private readonly ctx: CanvasRenderingContext2D) {}

  draw(trees: readonly Tree[], h: History, settlingTime: number): void {
    const { ctx } = this;
    const canvas = ctx.canvas, dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, height = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(height * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(height * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#14161a';
    ctx.fillRect(0, 0, w, height);
    ctx.font = '14px system-ui, sans-serif';
    this.pendulums(trees, h, Math.max(200, w - GUI_WIDTH), 110, height * 0.58);
    this.plot(h, settlingTime, 40, w - 40, height * 0.62, height - 24);
  }

  private pendulums(trees: readonly Tree[], h: History, w: number, top: number, bottom: number): void {
    const { ctx } = this;
    const scale = Math.min(w / (N * SPACING + 0.4), (bottom - top) / (LENGTH * 1.8));
    const cx = w / 2, cy = top + 0.25 * (bottom - top);
    ctx.textAlign = 'center';
    for (let i = 0; i < N; i++) {
      const a = trees[i]!.jointPositions, t = trees[i]!.tailPositions;
      const ax = cx + a[0]! * scale, ay = cy - a[1]! * scale;
      const tx = cx + t[0]! * scale, ty = cy - t[1]! * scale;
      ctx.strokeStyle = '#888';
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(ax - 12, ay);
      ctx.lineTo(ax + 12, ay);
      ctx.moveTo(ax, ay);
      ctx.lineTo(tx, ty);
      ctx.stroke();
      ctx.fillStyle = COLORS[i]!;
      ctx.beginPath();
      ctx.arc(tx, ty, 10, 0, 2 * Math.PI);
      ctx.fill();
      const labelY = cy + LENGTH * scale + 34;
      ctx.fillText(`ζ = ${ZETAS[i]}`, ax, labelY);
      // Shown once the error has stayed inside the band for a while (zero crossings do not count).
      const settled = h.time - h.lastOut[i]! > HOLD ? h.lastOut[i]! - h.pushTime : Number.NaN;
      if (settled !== this.shownSettle[i]) {
        this.shownSettle[i] = settled;
        this.settleLabels[i] = Number.isFinite(settled) ? `inside ±5% after ${settled.toFixed(2)} s` : '';
      }
      ctx.fillStyle = '#aaa';
      ctx.fillText(this.settleLabels[i]!, ax, labelY + 18);
    }
  }

  private mark(t: number, color: string, t0: number, now: number, left: number, kx: number, top: number, bottom: number): void {
    if (t < t0 || t > now) return;
    const { ctx } = this;
    ctx.strokeStyle = color;
    ctx.beginPath();
    ctx.moveTo(left + (t - t0) * kx, top);
    ctx.lineTo(left + (t - t0) * kx, bottom);
    ctx.stroke();
  }

  private plot(h: History, settlingTime: number, left: number, right: number, top: number, bottom: number): void {
    const { ctx } = this;
    const mid = (top + bottom) / 2;
    const half = (bottom - top) / 2 / 1.1; // pixels for error/peak = 1
    const t0 = h.time - WINDOW;
    const kx = (right - left) / WINDOW; // pixels per second
    ctx.fillStyle = 'rgba(255,255,255,0.08)';
    ctx.fillRect(left, mid - TOLERANCE * half, right - left, 2 * TOLERANCE * half);
    ctx.strokeStyle = '#444';
    ctx.lineWidth = 1;
    ctx.strokeRect(left, top, right - left, bottom - top);
    ctx.beginPath();
    ctx.moveTo(left, mid);
    ctx.lineTo(right, mid);
    ctx.stroke();
    ctx.setLineDash(DASH);
    this.mark(h.pushTime, '#666', t0, h.time, left, kx, top, bottom);
    this.mark(h.pushTime + settlingTime, '#fff', t0, h.time, left, kx, top, bottom);
    ctx.setLineDash(SOLID);
    ctx.lineWidth = 1.5;
    for (let i = 0; i < N; i++) {
      const inv = h.peaks[i]! > 0 ? 1 / h.peaks[i]! : 0;
      ctx.strokeStyle = COLORS[i]!;
      ctx.beginPath();
      let started = false;
      for (let k = 0; k < h.count; k++) {
        const s = (h.head - h.count + k + CAPACITY) % CAPACITY;
        const t = h.times[s]!;
        if (t < t0) continue;
        const x = left + (t - t0) * kx;
        const y = mid - Math.max(-1.1, Math.min(1.1, h.errors[s * N + i]! * inv)) * half;
        if (started) ctx.lineTo(x, y);
        else ctx.moveTo(x, y);
        started = true;
      }
      ctx.stroke();
    }
    ctx.fillStyle = '#aaa';
    ctx.textAlign = 'left';
    ctx.fillText('swing error / peak, last 3 s; band ±5%; dashed: push (grey), push + settling time (white)', left, top - 8);
  }
}

const pendulums: SceneDef = {
  name: 'pendulums',
  title: 'single pendulums',
  hint: "Click or press space to push all five pendulums sideways. Exact settling: all enter the ±5% band at the white mark; switch to 'paper' to compare.",
  controls: ['settlingTime', 'integrator', 'settling', 'hitStrength', 'hitDuration', 'timeScale'],
  defaults: { settlingTime: 0.5, hitStrength: 0.2 },

  async setup(ctx) {
    const drawing = new Drawing(document.querySelector<HTMLCanvasElement>('#view')!.getContext('2d')!);
    let push: (() => void) | null = null;
    document.querySelector('#view')!.addEventListener('pointerdown', () => push?.());
    window.addEventListener('keydown', (ev) => {
      if (ev.code !== 'Space' || (ev.target as HTMLElement).closest?.('#gui')) return;
      ev.preventDefault();
      push?.();
    });

    return (world): SceneInstance => {
      const trees = ZETAS.map((dampingRatio, i) => world.addTree({
        joints: [{ parent: -1, offset: [0, 0, 0], tail: [0, -LENGTH, 0], settlingTime: ctx.tuning.settlingTime, dampingRatio }],
        rootPosition: [(i - (N - 1) / 2) * SPACING, 0, 0],
      }));
      const history = new History();
      const displacement = [0, 0, 0];
      push = () => {
        displacement[0] = ctx.tuning.hitStrength; // m, sideways
        for (const tree of trees) tree.perturb(0, displacement, { duration: ctx.tuning.hitDuration }); // from the next step
        history.push();
        ctx.hit();
      };
      return {
        trees,
        step(dt) {
          world.step(dt);
        },
        draw(dt) {
          history.record(dt, trees);
          drawing.draw(trees, history, ctx.tuning.settlingTime);
        },
        dispose() {
          push = null;
        },
      };
    };
  },
};

export default pendulums;
