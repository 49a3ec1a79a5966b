import {
  Bone, BufferAttribute, BufferGeometry, CapsuleGeometry, Material, Matrix4, MeshStandardMaterial, Quaternion, Skeleton, SkinnedMesh, Vector3,
} from 'three';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import { checkOptionsObject, numberOption, optionError } from './validate.js';
import { PendulaError } from '@pendula/core';

/** Options of {@link createCapsuleBody}. */
export interface CapsuleBodyOptions {
  /** Radius of a bone's capsule as a fraction of its length, or a function of the bone. @default 0.18 */
  radius?: number | ((bone: Bone, length: number) => number);
  /** @default a grey MeshStandardMaterial */
  material?: Material;
}

/**
 * A body for a skeleton that has no mesh (a BVH clip, say): one capsule from each bone to each
 * of its children, skinned rigidly to the bone, merged into one `SkinnedMesh` bound to the
 * skeleton in its current pose. The skeleton's root bone becomes a child of the mesh.
 */
export function createCapsuleBody(skeleton: Skeleton, options: CapsuleBodyOptions = {}): SkinnedMesh {
  const P = 'createCapsuleBody: ';
  if (skeleton === null || typeof skeleton !== 'object' || !Array.isArray((skeleton as Skeleton).bones)) {
    throw optionError(P, 'skeleton', 'a three.js Skeleton', skeleton);
  }
  checkOptionsObject(options, ['radius', 'material'], P);
  if (typeof options.radius !== 'function') numberOption(options.radius, 0.18, P, 'radius', { min: 0, max: 1e3, above: true });
  if (options.material !== undefined && !(options.material as { isMaterial?: boolean } | null)?.isMaterial) {
    throw optionError(P, 'material', 'a three.js Material', options.material);
  }
  const bones = skeleton.bones;
  const root = bones.find((b) => !bones.includes(b.parent as Bone));
  if (!root) throw new PendulaError('INVALID_STRUCTURE', 'createCapsuleBody: the skeleton has no root bone (a cycle?)', 'skeleton');
  root.updateWorldMatrix(true, true);
  const up = new Vector3(0, 1, 0), a = new Vector3(), b = new Vector3(), d = new Vector3();
  const parts: BufferGeometry[] = [];
  bones.forEach((bone, index) => {
    for (const child of bone.children) {
      if (!(child as Bone).isBone) continue;
      a.setFromMatrixPosition(bone.matrixWorld);
      b.setFromMatrixPosition(child.matrixWorld);
      const length = d.subVectors(b, a).length();
      if (length < 1e-6) continue;
      const r = typeof options.radius === 'function' ? options.radius(bone, length) : (options.radius ?? 0.18) * length;
      const capsule = new CapsuleGeometry(r, Math.max(length - 2 * r, 1e-3), 4, 10);
      capsule.applyMatrix4(new Matrix4().compose(
        a.clone().add(b).multiplyScalar(0.5), new Quaternion().setFromUnitVectors(up, d.normalize()), new Vector3(1, 1, 1),
      ));
      const count = capsule.getAttribute('position').count;
      const skinIndex = new Uint16Array(4 * count), skinWeight = new Float32Array(4 * count);
      for (let v = 0; v < count; v++) { skinIndex[4 * v] = index; skinWeight[4 * v] = 1; }
      capsule.setAttribute('skinIndex', new BufferAttribute(skinIndex, 4));
      capsule.setAttribute('skinWeight', new BufferAttribute(skinWeight, 4));
      parts.push(capsule.index ? capsule.toNonIndexed() : capsule);
    }
  });
  if (parts.length === 0) throw new PendulaError('INVALID_STRUCTURE', 'createCapsuleBody: no bone has a child to draw a capsule to', 'skeleton');
  const geometry = mergeGeometries(parts);
  for (const p of parts) p.dispose();
  const mesh = new SkinnedMesh(geometry, options.material ?? new MeshStandardMaterial({ color: 0xb0b4bc, roughness: 0.6 }));
  mesh.name = 'CapsuleBody';
  mesh.add(root);
  mesh.updateMatrixWorld(true);
  skeleton.calculateInverses();
  mesh.bind(skeleton, mesh.matrixWorld);
  return mesh;
}
