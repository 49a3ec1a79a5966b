// The page: starts the worker, hits the rope once, then asks for one fixed 1/60 s step per
// animation frame and draws each pose it gets back. Click to hit the rope again.
import { FIRST_HIT } from './rope.js';

const canvas = document.querySelector('canvas');
const ctx = canvas.getContext('2d');
const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });

// What the page last received, for a look in the console (and for the e2e test).
const state = (window.pendulaWorker = { ready: false, frame: 0, tails: null, errors: null, sleeping: false, error: null });
worker.onerror = (e) => { state.error = e.message ?? 'worker error'; };

let sent = 0;
function requestStep() {
  worker.postMessage({ type: 'step', dt: 1 / 60, frame: ++sent });
}

worker.onmessage = ({ data }) => {
  if (data.type === 'ready') {
    state.ready = true;
    worker.postMessage({ type: 'hit', ...FIRST_HIT });
    requestStep();
    return;
  }
  Object.assign(state, { frame: data.frame, tails: data.tails, errors: data.errors, sleeping: data.sleeping });
  draw(data.tails);
  requestAnimationFrame(requestStep);  // one step in flight at a time: the worker never queues up
};

canvas.addEventListener('pointerdown', () => worker.postMessage({ type: 'hit', joint: 7, push: [-0.3, 0, 0], duration: 0.05 }));

/** The rope from its anchor (2 m up) through each mass point, 100 px per metre. */
function draw(tails) {
  const x = (v) => canvas.width / 2 + 100 * v, y = (v) => canvas.height - 20 - 100 * v;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.beginPath();
  ctx.moveTo(x(0), y(2));
  for (let i = 0; i < tails.length; i += 3) ctx.lineTo(x(tails[i]), y(tails[i + 1]));
  ctx.stroke();
}
