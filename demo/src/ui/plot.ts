/**
 * The plot in the bottom right corner, a 2D canvas over the scene. Top: the unit step response
 * x(t) of one pendulum with the current settling time and damping ratio (the paper's figure 3a),
 * with the ±5% band and a mark at Ts. Bottom: the error trace of the last hit, the largest
 * |swing error| over the scene's pendulums against the time since the hit, divided by its peak.
 */

const TOLERANCE = 0.05;
const CAPACITY = 4096; // trace samples (28 s at 144 fps)
const SPAN = 3; // the time axis covers 3 Ts, or the trace when it lasts longer
const LONGEST = 12; // Ts: the trace stops after this long, settled or not
const HOLD = 0.5; // s inside the band before the trace counts as settled (and stops)
const COLORS = { axis: '#5a606b', band: 'rgba(120, 200, 140, 0.16)', step: '#ffb84d', trace: '#5aa9ff', mark: '#e6e6e6', text: '#b8bcc4' };

/**
 * The unit step response of x'' + 2ζω0 x' + ω0² x = ω0² from rest: the closed form of the damped
 * oscillator for ζ < 1 (underdamped), ζ = 1 (critical) and ζ > 1 (overdamped).
 * @param t time since the step, s
 * @param w0 natural frequency, rad/s (`pendula.gains(Ts, ζ).w0`)
 * @param zeta damping ratio ζ
 */
export function stepResponse(t: number, w0: number, zeta: number): number {
  if (t <= 0) return 0;
  if (Math.abs(zeta - 1) < 1e-9) return 1 - Math.exp(-w0 * t) * (1 + w0 * t);
  if (zeta < 1) {
    const wd = w0 * Math.sqrt(1 - zeta * zeta);
    return 1 - Math.exp(-zeta * w0 * t) * (Math.cos(wd * t) + (zeta / Math.sqrt(1 - zeta * zeta)) * Math.sin(wd * t));
  }
  const r = Math.sqrt(zeta * zeta - 1), s1 = -w0 * (zeta - r), s2 = -w0 * (zeta + r);
  return 1 - (s2 * Math.exp(s1 * t) - s1 * Math.exp(s2 * t)) / (s2 - s1);
}

/** The plot: call {@link Plot.setResponse} when Ts or ζ change, {@link Plot.hit} and {@link Plot.sample} as the scene runs. */
export class Plot {
  private readonly ctx: CanvasRenderingContext2D;
  private settlingTime = 1;
  private zeta = 1;
  private w0 = 1;
  private mode = '';
  private readonly times = new Float64Array(CAPACITY);
  private readonly values = new Float64Array(CAPACITY);
  private count = 0;
  private hitAt = Number.NaN; // simulated time of the last hit
  private peak = 0;
  private lastOut = 0; // last time since the hit when the trace was outside the band

  constructor(private readonly canvas: HTMLCanvasElement) {
    this.ctx = canvas.getContext('2d')!;
  }

  /** The response to draw: settling time (s), damping ratio, its w0 (rad/s) and the settling mode's name. */
  setResponse(settlingTime: number, zeta: number, w0: number, mode: string): void {
    Object.assign(this, { settlingTime, zeta, w0, mode });
  }

  /** A hit at simulated time `time` (s): starts a new trace. */
  hit(time: number): void {
    this.hitAt = time;
    this.count = 0;
    this.peak = 0;
    this.lastOut = 0;
  }

  /** The largest |swing error| (rad) of the scene at simulated time `time` (s). */
  sample(time: number, maxError: number): void {
    const since = time - this.hitAt;
    if (!(since >= 0) || this.settled() || since > LONGEST * this.settlingTime || this.count === CAPACITY) return;
    this.times[this.count] = since;
    this.values[this.count++] = maxError;
    this.peak = Math.max(this.peak, maxError);
    if (maxError > TOLERANCE * this.peak) this.lastOut = since;
  }

  /** The trace has stayed inside the band for HOLD s. */
  private settled(): boolean {
    return this.count > 0 && this.times[this.count - 1]! - this.lastOut > HOLD;
  }

  /** Redraws the plot (sized to the canvas's CSS box). */
  draw(): void {
    const { canvas, ctx } = this;
    const dpr = window.devicePixelRatio || 1, w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    ctx.font = '12px system-ui, sans-serif';
    const traceEnd = this.count > 0 ? this.times[this.count - 1]! : 0;
    const left = 34, right = w - 10, T = Math.max(SPAN * this.settlingTime, traceEnd), kx = (right - left) / T;
    const x = (t: number): number => left + t * kx;
    const mid = (h - 8) / 2;

    // Top: the step response, y from 0 to 1.6.
    const top = { y0: 22, y1: mid - 6, max: 1.6 };
    const ys = (v: number): number => top.y1 - (Math.min(v, top.max) / top.max) * (top.y1 - top.y0);
    this.frame(left, right, top.y0, top.y1, ys(1 + TOLERANCE), ys(1 - TOLERANCE), x(this.settlingTime));
    this.label(`step response x(t): Ts = ${this.settlingTime.toFixed(2)} s, ζ = ${this.zeta.toFixed(2)} (${this.mode})`, left - 28, 14);
    this.tick('1', ys(1));
    this.tick('0', ys(0));
    ctx.strokeStyle = COLORS.step;
    ctx.lineWidth = 1.6;
    ctx.beginPath();
    for (let i = 0; i <= 240; i++) {
      const t = (i / 240) * T, px = x(t), py = ys(stepResponse(t, this.w0, this.zeta));
      if (i === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    }
    ctx.stroke();

    // Bottom: the last hit's error trace, y from 0 to 1.1 (of its peak).
    const bottom = { y0: mid + 24, y1: h - 22, max: 1.1 };
    const yb = (v: number): number => bottom.y1 - (Math.min(v, bottom.max) / bottom.max) * (bottom.y1 - bottom.y0);
    this.frame(left, right, bottom.y0, bottom.y1, yb(TOLERANCE), yb(0), x(this.settlingTime));
    const settled = this.settled() ? `, inside 5% after ${this.lastOut.toFixed(2)} s` : '';
    this.label(Number.isNaN(this.hitAt) ? 'last hit: click the scene to hit it' : `last hit: max |error| / peak (${this.peak.toFixed(3)} rad)${settled}`, left - 28, mid + 16);
    this.tick('1', yb(1));
    this.tick('0', yb(0));
    ctx.strokeStyle = COLORS.trace;
    ctx.beginPath();
    const inv = this.peak > 0 ? 1 / this.peak : 0;
    for (let i = 0; i < this.count; i++) {
      const px = x(this.times[i]!), py = yb(this.values[i]! * inv);
      if (i === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    }
    ctx.stroke();
    this.label(`0`, left - 3, h - 8);
    this.label(`Ts`, x(this.settlingTime) - 7, h - 8);
    this.label(`${T.toFixed(1)} s`, right - 30, h - 8);
  }

  /** Axes box, the tolerance band between yBand0 and yBand1, and the dashed mark at Ts. */
  private frame(left: number, right: number, y0: number, y1: number, yBand0: number, yBand1: number, xTs: number): void {
    const ctx = this.ctx;
    ctx.fillStyle = COLORS.band;
    ctx.fillRect(left, yBand0, right - left, yBand1 - yBand0);
    ctx.strokeStyle = COLORS.axis;
    ctx.lineWidth = 1;
    ctx.strokeRect(left, y0, right - left, y1 - y0);
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = COLORS.mark;
    ctx.beginPath();
    ctx.moveTo(xTs, y0);
    ctx.lineTo(xTs, y1);
    ctx.stroke();
    ctx.setLineDash([]);
  }

  private label(text: string, x: number, y: number): void {
    this.ctx.fillStyle = COLORS.text;
    this.ctx.textAlign = 'left';
    this.ctx.fillText(text, x, y);
  }

  private tick(text: string, y: number): void {
    this.ctx.fillStyle = COLORS.text;
    this.ctx.textAlign = 'right';
    this.ctx.fillText(text, 28, y + 4);
  }
}
