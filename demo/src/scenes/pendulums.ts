/**
 * Pendula demo, `?scene=pendulums`: five independent hanging pendulums, one requested settling
 * time, five damping ratios. Push them (click or space) and watch the plot: in "exact" settling
 * mode every swing error enters the +-5% band at the same vertical mark; in "paper" mode they
 * settle at different times. Importing this module mounts the scene on the page's #view canvas
 * and #panel.
 */
import { loadPendula } from '@pendula/core';

type Pendula = Awaited<ReturnType<typeof loadPendula>>;
type World = ReturnType<Pendula['createWorld']>;
type Tree = ReturnType<World['addTree']>;
type Settling = 'exact' | 'paper';

const ZETAS = [0.2, 0.5, 0.8, 1, 1.5];
const COLORS = ['#ff6b6b', '#ffb84d', '#f5e663', '#5fd38d', '#5aa9ff'];
const N = ZETAS.length;
const LENGTH = 0.5; // m, anchor to mass point
const SPACING = 0.6; // m between anchors
const PUSH: [number, number, number] = [0.2, 0, 0]; // m, sideways
const TOLERANCE = 0.05; // band: +-5% of the peak
const WINDOW = 3; // s of history in the plot
const CAPACITY = 4096; // samples kept (3 s up to ~1300 fps)
const HOLD = 0.25; // s inside the band before a settling time is shown
const DASH = [5, 5];
const SOLID: number[] = [];

document.title = 'Pendula: single pendulums';
document.querySelector<HTMLDivElement>('#panel')!.innerHTML = `
  <h1>Pendula: single pendulums</h1>
  <label>settling time
    <input id="settling-time" type="range" min="0.1" max="2" step="0.05" value="0.5" />
    <output id="settling-time-value">0.50 s</output>
  </label>
  <label>settling
    <select id="settling-mode">
      <option value="exact" selected>exact</option>
      <option value="paper">paper</option>
    </select>
  </label>
  <p class="hint">Click or press space to push all five pendulums sideways.</p>
  <p id="status"></p>`;

const canvas = document.querySelector<HTMLCanvasElement>('#view')!;
const ctx = canvas.getContext('2d')!;
const timeInput = document.querySelector<HTMLInputElement>('#settling-time')!;
const timeOutput = document.querySelector<HTMLOutputElement>('#settling-time-value')!;
const modeSelect = document.querySelector<HTMLSelectElement>('#settling-mode')!;
const status = document.querySelector<HTMLParagraphElement>('#status')!;

// Simulation state and history (a ring buffer; nothing is allocated per frame).
let world: World | null = null;
const trees: Tree[] = [];
let settlingTime = Number(timeInput.value);
let simTime = 0;
let pushTime = Number.NEGATIVE_INFINITY;
let pushRequested = false;
const times = new Float64Array(CAPACITY);
const errors = new Float32Array(CAPACITY * N); // signed swing error (rad), sample-major
let head = 0;
let count = 0;
const peaks = new Float64Array(N); // max |error| since the last push
const lastOut = new Float64Array(N); // last time |error| was outside the band since the push
const zetaLabels = ZETAS.map((z) => `ζ = ${z}`);
const settleLabels = ZETAS.map(() => '');
const shownSettle = new Float64Array(N).fill(Number.NaN);

const pendula: Pendula = await loadPendula().catch((err: unknown) => {
  status.textContent = `Could not load pendula.wasm: ${String(err)}`;
  throw err;
});

function createWorld(settling: Settling): void {
  world?.dispose();
  world = pendula.createWorld({ settling, integrator: 'exact' });
  for (let i = 0; i < N; i++) {
    trees[i] = world.addTree({
      joints: [{ parent: -1, offset: [0, 0, 0], tail: [0, -LENGTH, 0], settlingTime, dampingRatio: ZETAS[i]! }],
      rootPosition: [(i - (N - 1) / 2) * SPACING, 0, 0],
    });
  }
  simTime = 0;
  pushTime = Number.NEGATIVE_INFINITY;
  head = 0;
  count = 0;
  peaks.fill(0);
  lastOut.fill(Number.NaN);
}

function push(): void {
  pushRequested = true;
}

/** Steps the world and records one sample per pendulum. */
function update(dt: number): void {
  if (pushRequested && world) {
    for (const tree of trees) tree.perturb(0, PUSH); // applied at the next step
    pushTime = simTime;
    peaks.fill(0);
    lastOut.fill(Number.NaN);
    pushRequested = false;
  }
  if (!world || dt <= 0) return;
  world.step(dt);
  simTime += dt;
  times[head] = simTime;
  for (let i = 0; i < N; i++) {
    const tree = trees[i]!;
    const e = tree.errors;
    const tail = tree.tailPositions;
    const anchor = tree.jointPositions;
    // Swing error magnitude, signed by the side the mass point is on.
    const err = Math.hypot(e[0]!, e[1]!) * (tail[0]! >= anchor[0]! ? 1 : -1);
    errors[head * N + i] = err;
    const mag = Math.abs(err);
    if (mag > peaks[i]!) peaks[i] = mag;
    if (mag > TOLERANCE * peaks[i]!) lastOut[i] = simTime;
  }
  head = (head + 1) % CAPACITY;
  if (count < CAPACITY) count++;
}

function drawPendulums(w: number, top: number, bottom: number): void {
  const scale = Math.min(w / (N * SPACING + 0.4), (bottom - top) / (LENGTH * 1.8));
  const cx = w / 2;
  const cy = top + 0.25 * (bottom - top);
  ctx.textAlign = 'center';
  for (let i = 0; i < N; i++) {
    const tree = trees[i]!;
    const a = tree.jointPositions;
    const t = tree.tailPositions;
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
    ctx.fillText(zetaLabels[i]!, ax, labelY);
    // Shown once the error has stayed inside the band for a while (zero crossings do not count).
    const settled = simTime - lastOut[i]! > HOLD ? lastOut[i]! - pushTime : Number.NaN;
    if (settled !== shownSettle[i]) {
      shownSettle[i] = settled;
      settleLabels[i] = Number.isFinite(settled) ? `inside ±5% after ${settled.toFixed(2)} s` : '';
    }
    ctx.fillStyle = '#aaa';
    ctx.fillText(settleLabels[i]!, ax, labelY + 18);
  }
}

function drawMark(t: number, color: string, t0: number, left: number, kx: number, top: number, bottom: number): void {
  if (t < t0 || t > simTime) return;
  ctx.strokeStyle = color;
  ctx.beginPath();
  ctx.moveTo(left + (t - t0) * kx, top);
  ctx.lineTo(left + (t - t0) * kx, bottom);
  ctx.stroke();
}

function drawPlot(left: number, right: number, top: number, bottom: number): void {
  const mid = (top + bottom) / 2;
  const half = (bottom - top) / 2 / 1.1; // pixels for error/peak = 1
  const t0 = simTime - WINDOW;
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
  drawMark(pushTime, '#666', t0, left, kx, top, bottom);
  drawMark(pushTime + settlingTime, '#fff', t0, left, kx, top, bottom);
  ctx.setLineDash(SOLID);
  ctx.lineWidth = 1.5;
  for (let i = 0; i < N; i++) {
    const inv = peaks[i]! > 0 ? 1 / peaks[i]! : 0;
    ctx.strokeStyle = COLORS[i]!;
    ctx.beginPath();
    let started = false;
    for (let k = 0; k < count; k++) {
      const s = (head - count + k + CAPACITY) % CAPACITY;
      const t = times[s]!;
      if (t < t0) continue;
      const x = left + (t - t0) * kx;
      const y = mid - Math.max(-1.1, Math.min(1.1, errors[s * N + i]! * inv)) * half;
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

function draw(): void {
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  ctx.fillStyle = '#14161a';
  ctx.fillRect(0, 0, w, h);
  ctx.font = '14px system-ui, sans-serif';
  drawPendulums(w, 110, h * 0.58);
  drawPlot(40, w - 40, h * 0.62, h - 24);
}

function resize(): void {
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(canvas.clientWidth * dpr);
  canvas.height = Math.round(canvas.clientHeight * dpr);
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
}

let last = performance.now();
function frame(now: number): void {
  const dt = Math.min(Math.max((now - last) / 1000, 0), 0.1);
  last = now;
  update(dt);
  draw();
  requestAnimationFrame(frame);
}

timeInput.addEventListener('input', () => {
  settlingTime = Number(timeInput.value);
  timeOutput.textContent = `${settlingTime.toFixed(2)} s`;
  for (let i = 0; i < N; i++) trees[i]!.setJointParams(0, { settlingTime, dampingRatio: ZETAS[i]! });
});
modeSelect.addEventListener('change', () => createWorld(modeSelect.value as Settling));
canvas.addEventListener('pointerdown', push);
window.addEventListener('keydown', (ev) => {
  if (ev.code !== 'Space' || ev.target instanceof HTMLSelectElement) return;
  ev.preventDefault();
  push();
});
window.addEventListener('resize', resize);

createWorld(modeSelect.value as Settling);
resize();
requestAnimationFrame(frame);
