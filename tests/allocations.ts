// Allocation measurement for "no allocation per frame" tests: V8's sampling heap profiler, with
// the objects that garbage collection already freed, attributed to the stacks that allocated
// them. Exact about *where* memory was allocated, unlike heap-size deltas that GC blurs.
import { Session } from 'node:inspector/promises';

interface ProfileNode {
  callFrame: { functionName: string; url: string; lineNumber: number };
  selfSize: number;
  children: ProfileNode[];
}

export interface Allocations {
  /**
   * Sampled bytes allocated below the measured loop: by `fn` and everything it calls, ours or
   * not (V8 inlines small functions into their callers, so attributing by package would miss
   * some), except frames matching `exclude`.
   */
  bytes: number;
  /** The heaviest such stacks, innermost last, for the failure message. */
  stacks: string[];
}

/**
 * Runs fn `warmup` times, then n times under the sampling heap profiler (a sample every 32 bytes
 * on average). The warm-up runs at the same call site with the profiler session attached, so
 * that the measured calls run the code V8 has optimised (interpreted code boxes every double).
 */
export async function allocationsDuring(fn: () => void, n: number, exclude: RegExp | null = null, warmup = 5000): Promise<Allocations> {
  const session = new Session();
  session.connect();
  await session.post('HeapProfiler.enable');
  const run = (count: number): void => { for (let i = 0; i < count; i++) fn(); };
  run(warmup);
  await session.post('HeapProfiler.startSampling', {
    samplingInterval: 32, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true,
  });
  run(n);
  const { profile } = (await session.post('HeapProfiler.stopSampling')) as unknown as { profile: { head: ProfileNode } };
  session.disconnect();
  const found: [number, string][] = [];
  const walk = (node: ProfileNode, path: string[], inside: boolean): void => {
    const frame = `${node.callFrame.functionName || '(anonymous)'} ${node.callFrame.url.replace(/^.*\/(packages|node_modules|tests)\//, '$1/')}:${node.callFrame.lineNumber + 1}`;
    if (inside && exclude?.test(node.callFrame.url)) return;
    const here = [...path, frame];
    const below = inside || node.callFrame.functionName === 'run';  // the loop in this file
    if (below && node.selfSize > 0) found.push([node.selfSize, here.slice(-5).join(' > ')]);
    for (const c of node.children) walk(c, here, below);
  };
  walk(profile.head, [], false);
  found.sort((a, b) => b[0] - a[0]);
  return { bytes: found.reduce((s, [b]) => s + b, 0), stacks: found.slice(0, 5).map(([b, s]) => `${b} B: ${s}`) };
}
