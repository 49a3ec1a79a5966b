// A VRM 1.0 test file made here (no tool needed): a glTF JSON with no meshes or buffers, a strand
// of `n` bones hanging from a root node, a ball node carrying colliders, and VRMC_springBone (+
// VRMC_springBone_extended_collider) describing them. GLTFLoader parses it from its text; three-vrm's
// VRMSpringBoneLoaderPlugin reads the same JSON, so both engines see one avatar.
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import type { GLTF } from 'three/addons/loaders/GLTFLoader.js';
import * as springbone from '@pixiv/three-vrm-springbone';

// (Its .d.ts re-exports without file extensions, which NodeNext resolution does not follow.)
const { VRMSpringBoneLoaderPlugin } = springbone as unknown as { VRMSpringBoneLoaderPlugin: new (parser: unknown) => never };

export interface StrandOptions {
  n?: number;              // simulated joints (the file lists n + 1: the last is the tail)
  segment?: number;        // m
  stiffness?: number;
  dragForce?: number;
  gravityPower?: number;
  gravityDir?: number[];
  hitRadius?: number;
  horizontal?: boolean;    // the strand points along +X instead of hanging along -Y
  center?: boolean;        // the spring's center is the root node (its tails move in its space)
}

export function strandJSON(o: StrandOptions = {}): Record<string, any> {
  const n = o.n ?? 3, seg = o.segment ?? 0.1;
  const nodes: Record<string, any>[] = [{ name: 'root', children: [1], translation: [0, 1.5, 0] }];
  for (let i = 0; i <= n; i++) {
    nodes.push({ name: i === n ? 'strand_end' : `strand${i}`, translation: i === 0 ? [0, 0, 0] : o.horizontal ? [seg, 0, 0] : [0, -seg, 0], ...(i < n ? { children: [i + 2] } : {}) });
  }
  const ball = nodes.length;
  nodes.push({ name: 'ball', translation: [0.4, 1.2, 0] });
  const joint = (i: number) => ({
    node: i + 1, stiffness: o.stiffness ?? 1, dragForce: o.dragForce ?? 0.4, gravityPower: o.gravityPower ?? 0,
    gravityDir: o.gravityDir ?? [0, -1, 0], hitRadius: o.hitRadius ?? 0.01,
  });
  return {
    asset: { version: '2.0' },
    scene: 0,
    scenes: [{ nodes: [0, ball] }],
    nodes,
    extensionsUsed: ['VRMC_springBone', 'VRMC_springBone_extended_collider'],
    extensions: {
      VRMC_springBone: {
        specVersion: '1.0',
        colliders: [
          { node: ball, shape: { sphere: { offset: [0, 0, 0], radius: 0.05 } } },
          { node: ball, shape: { capsule: { offset: [0, 0, 0], radius: 0.02, tail: [0, 0.1, 0] } } },
          { node: ball, shape: { sphere: { offset: [0, 0, 0], radius: 0.5 } },
            extensions: { VRMC_springBone_extended_collider: { specVersion: '1.0', shape: { plane: { offset: [0, -1, 0], normal: [0, 1, 0] } } } } },
        ],
        colliderGroups: [{ name: 'ball', colliders: [0, 1] }, { name: 'floor', colliders: [2] }],
        springs: [{ name: 'strand', joints: Array.from({ length: n + 1 }, (_, i) => joint(i)), colliderGroups: [0, 1], ...(o.center ? { center: 0 } : {}) }],
      },
    },
  };
}

/** Parses glTF JSON; with `springs`, three-vrm's spring-bone plugin runs too (gltf.userData.vrmSpringBoneManager). */
export async function parseJSON(json: object, springs: boolean): Promise<GLTF> {
  const loader = new GLTFLoader();
  if (springs) loader.register((parser) => new VRMSpringBoneLoaderPlugin(parser));
  const warn = console.warn;
  console.warn = () => {};
  try {
    return await loader.parseAsync(JSON.stringify(json), '');
  } finally {
    console.warn = warn;
  }
}
