// The page: a WorldPool of two workers steps eight ropes; the page sets their roots each frame,
// awaits the step and draws. Shared buffers where the page is cross-origin isolated (served with
// COOP and COEP headers), copies where not: the same calls either way.
import { loadPendula } from '@pendula/core';
import { createWorldPool } from '@pendula/core/pool';
import { FRAMES, ROPES, firstHit, ropeDef, roots } from './scene.js';

const canvas = document.querySelector('canvas');
const ctx = canvas.getContext('2d');
// What the page has done, for a look in the console (and for the e2e test).
const state = (window.pendulaPool = { ready: false, shared: null, frame: 0, tails: null, error: null });

try {
  const pendula = await loadPendula();
  const pool = await createWorldPool(pendula, { workers: 2 });
  state.shared = pool.shared;
  document.querySelector('#mode').textContent = pool.shared ? 'Shared buffers (cross-origin isolated).' : 'Copies (not cross-origin isolated).';
  const ropes = Array.from({ length: ROPES }, (_, k) => pool.addTree(ropeDef(k)));
  ropes.forEach((r, k) => { const h = firstHit(k); r.perturb(h.joint, h.push, { duration: h.duration }); });
  canvas.addEventListener('pointerdown', () => ropes.forEach((r) => r.perturb(7, [-0.3, 0, 0], { duration: 0.05 })));
  state.ready = true;
  const transforms = new Float64Array(7 * ROPES);
  const frame = async () => {
    try {
      pool.setRootTransforms(ropes, roots(state.frame, transforms));
      await pool.step(1 / 60);
      state.frame++;
      if (state.frame === FRAMES) state.tails = ropes.map((r) => Array.from(r.tailPositions));
      draw(ropes);
      requestAnimationFrame(frame);
    } catch (e) {
      state.error = String(e?.message ?? e);
    }
  };
  requestAnimationFrame(frame);
} catch (e) {
  state.error = String(e?.message ?? e);
}

/** Each rope from its anchor through each mass point, 60 px per metre. */
function draw(ropes) {
  const x = (v) => canvas.width / 2 + 60 * v, y = (v) => canvas.height - 20 - 100 * v;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  for (const r of ropes) {
    const j = r.jointPositions, t = r.tailPositions;
    ctx.beginPath();
    ctx.moveTo(x(j[0]), y(j[1]));
    for (let i = 0; i < t.length; i += 3) ctx.lineTo(x(t[i]), y(t[i + 1]));
    ctx.stroke();
  }
}
