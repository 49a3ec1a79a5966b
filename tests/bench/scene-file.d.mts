import type { Scene } from './scene.d.mts';
export function writeScene(scene: Scene): string;
export function readScene(text: string): Scene;
