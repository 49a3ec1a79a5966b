// Shared by the VRM suites: Godette (assets/vrm, a VRM 0.x avatar) loaded in Node with three's
// GLTFLoader (no textures) and three-vrm's VRMLoaderPlugin, a procedural motion that is a function
// of time only (so any frame rate samples the same motion), and the tips of its spring chains.
import { readFileSync } from 'node:fs';
import { Object3D, Vector3 } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import type { GLTF } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin } from '@pixiv/three-vrm';
import type { VRM } from '@pixiv/three-vrm';

export const GODETTE = new URL('../../assets/vrm/Godette_vrm_v4.vrm', import.meta.url);

export function fileBytes(url: URL): ArrayBuffer {
  const b = readFileSync(url);
  return b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength) as ArrayBuffer;
}

/** Parses a .vrm/.glb; with `vrm`, through three-vrm's plugin (gltf.userData.vrm). */
export async function loadGLTF(bytes: ArrayBuffer, vrm: boolean): Promise<GLTF> {
  const loader = new GLTFLoader();
  loader.register(() => ({ name: 'headless-no-textures', loadTexture: () => Promise.resolve(null) }) as never);
  if (vrm) loader.register((parser) => new VRMLoaderPlugin(parser));
  const warn = console.warn;
  console.warn = () => {};  // (MToon's missing textures, 0.x look-at curves)
  try {
    return await loader.parseAsync(bytes, '');
  } finally {
    console.warn = warn;
  }
}

const ramp = (t: number): number => (t <= 0 ? 0 : t >= 0.4 ? 1 : (t / 0.4) ** 2 * (3 - 2 * t / 0.4));

/**
 * A lively idle with a side step: the hips sway and bob, the spine and neck bend and the head
 * turns, all smooth functions of t (s), faded in over 0.4 s from the rest pose.
 */
export function pose(vrm: VRM, t: number): void {
  const k = ramp(t);
  const h = vrm.humanoid;
  const hips = h.getNormalizedBoneNode('hips')!;
  const spine = h.getNormalizedBoneNode('spine')!;
  const neck = h.getNormalizedBoneNode('neck')!;
  const head = h.getNormalizedBoneNode('head')!;
  hips.position.copy(hipsRest(vrm)).add(new Vector3(0.12 * Math.sin(2 * Math.PI * 0.9 * t) * k, 0.04 * Math.sin(2 * Math.PI * 1.8 * t) * k, 0));
  hips.rotation.set(0, 0.5 * Math.sin(2 * Math.PI * 0.45 * t) * k, 0.1 * Math.sin(2 * Math.PI * 0.9 * t) * k);
  spine.rotation.set(0.2 * Math.sin(2 * Math.PI * 0.7 * t) * k, 0, 0.15 * Math.sin(2 * Math.PI * 0.9 * t + 1) * k);
  neck.rotation.set(0.1 * Math.sin(2 * Math.PI * 1.1 * t) * k, 0, 0);
  head.rotation.set(0.25 * Math.sin(2 * Math.PI * 1.3 * t + 0.5) * k, 0.6 * Math.sin(2 * Math.PI * 0.8 * t) * k, 0.2 * Math.sin(2 * Math.PI * 1.6 * t) * k);
}

const rests = new WeakMap<VRM, Vector3>();
function hipsRest(vrm: VRM): Vector3 {
  const r = rests.get(vrm) ?? vrm.humanoid.getNormalizedBoneNode('hips')!.position.clone();
  rests.set(vrm, r);
  return r;
}

/** A spring chain: its first bone and its last bone with that bone's tail (in its frame). */
export interface Chain {
  name: string;
  root: Object3D;
  last: Object3D;
  tail: Vector3;
}

/** Godette's 8 chains (0.x: a root bone and its _End), from three-vrm's joints. */
export function chains(vrm: VRM): Chain[] {
  const joints = [...vrm.springBoneManager!.joints];
  const out: Chain[] = [];
  for (const j of joints) {
    if (joints.some((o) => o.bone === j.bone.parent)) continue;  // not a chain's first bone
    let last = j;
    for (;;) {
      const next = joints.find((o) => o.bone.parent === last.bone);
      if (!next) break;
      last = next;
    }
    out.push({ name: j.bone.name, root: j.bone, last: last.bone, tail: last.child ? last.child.position.clone() : last.initialLocalChildPosition.clone() });
  }
  return out;
}

/** The direction from a chain's root to its tip, world space (after the bones' matrices are current). */
export function tipDirection(c: Chain, out = new Vector3()): Vector3 {
  const root = new Vector3().setFromMatrixPosition(c.root.matrixWorld);
  return out.copy(c.tail).applyMatrix4(c.last.matrixWorld).sub(root).normalize();
}

export const degrees = (a: Vector3, b: Vector3): number => (Math.acos(Math.min(1, Math.max(-1, a.dot(b)))) * 180) / Math.PI;
