// The statistics of SCENES.md's timing rule, shared by the JavaScript engines (the native one,
// wasm/bench/bench.cc, picks the same indices): the median and the 95th percentile of a batch's
// per-frame times, sorted, at floor(n / 2) and floor(0.95 n).
export function medianP95(samples) {
  const s = samples.slice().sort((a, b) => a - b);
  return { median: s[Math.floor(s.length / 2)], p95: s[Math.min(s.length - 1, Math.floor(s.length * 0.95))] };
}
