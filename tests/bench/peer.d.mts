import type { Scene } from './scene.d.mts';
export interface PeerResult {
  engine: 'peer'; name: string; joints: number; springs: number; frames_timed: number; median_us: number; p95_us: number;
  spring_us: number; scenegraph_us: number; scenegraph_p95_us: number; spring_direct_us: number; spring_direct_p95_us: number;
}
export function runPeer(scene: Scene, options?: { seconds?: number; warmup?: number }): Promise<PeerResult | null>;
export function mapSettings(def: { settlingTime?: number; dampingRatio?: number }, length: number, dt: number, tolerance?: number): object;
