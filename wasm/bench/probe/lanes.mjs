// Runs the probe of lanes.cc in Node: node wasm/bench/probe/lanes.mjs <lanes.wasm> (see lanes.cc).
import { readFileSync } from 'node:fs';

const { instance } = await WebAssembly.instantiate(readFileSync(process.argv[2]), {
  env: { emscripten_notify_memory_growth() {} }, wasi_snapshot_preview1: { proc_exit() {} },
});
const e = instance.exports;
e.init();
for (let k = 0; k < 2; k++) {
  for (const [name, f] of [['one at a time', e.scalar], ['four at a time', e.lanes]]) {
    f(50);
    const t0 = performance.now();
    const s = f(500);
    console.log(`${name.padEnd(15)} ${(((performance.now() - t0) * 1e6) / (500 * 4096)).toFixed(2)} ns/joint (sum ${s.toFixed(3)})`);
  }
}
