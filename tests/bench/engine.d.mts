import type { Scene } from './scene.d.mts';
/** A scene of scenes.mjs, or bcn-54 (adapter.mjs). */
export function sceneByName(name: string): Promise<Scene>;
