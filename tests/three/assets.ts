// Loads the committed assets (assets/, see assets/LICENSES.md) with three's own loaders, in Node.
import { readFileSync } from 'node:fs';
import type { AnimationClip, Group, Skeleton } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const root = new URL('../../assets/', import.meta.url);

export async function loadGltf(path: string): Promise<{ scene: Group; animations: AnimationClip[] }> {
  const bytes = readFileSync(new URL(path, root));
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
}

export function loadBvh(path: string): { skeleton: Skeleton; clip: AnimationClip } {
  return new BVHLoader().parse(readFileSync(new URL(path, root), 'utf8'));
}
