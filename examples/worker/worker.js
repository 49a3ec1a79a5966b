// A module worker that owns the simulation: it loads @pendula/core (the bundler emits the .wasm
// and rewrites its URL, as for the page), steps the world on the page's request and posts back
// copies of the outputs. The page never touches WebAssembly.
import { loadPendula } from '@pendula/core';
import { addRope } from './rope.js';

const pendula = await loadPendula();
const world = pendula.createWorld();
const rope = addRope(world);

// Messages that arrive while the module is still loading (the await above) would find no
// handler: the page waits for 'ready' before it sends any.
self.onmessage = ({ data }) => {
  if (data.type === 'hit') rope.perturb(data.joint, data.push, { duration: data.duration });
  if (data.type === 'step') {
    world.step(data.dt);
    // Copies: the views are the worker's WASM memory. Transferring their buffers costs nothing.
    const tails = rope.tailPositions.slice();
    const errors = rope.errors.slice();
    self.postMessage({ type: 'pose', frame: data.frame, tails, errors, sleeping: rope.sleeping }, [tails.buffer, errors.buffer]);
  }
};
self.postMessage({ type: 'ready' });
