/**
 * Named points on a skinned surface, for `window.__pendula.targets`: a click there must hit the
 * body, so a target is a point of the skinned (animated) surface, not a bone inside it.
 */
import {
  Vector3, type Bone, type BufferAttribute, type Camera, type InterleavedBufferAttribute, type Object3D, type SkinnedMesh,
} from 'three';

const MAX_CANDIDATES = 96;
const _a = new Vector3(), _b = new Vector3(), _c = new Vector3();

type Attribute = BufferAttribute | InterleavedBufferAttribute;

/** A triangle of a mesh, by its three vertex indices. */
interface Face { mesh: SkinnedMesh; a: number; b: number; c: number }

/**
 * A point on the surface of `meshes` over the middle of `bone`: among the triangles whose centre
 * `bone` skins with a weight of at least 1/2 (the mean of its vertices' weights) and whose centre lies over the middle part of the bone
 * (between `along[0]` and `along[1]` of the way from the bone to `end`), the centre nearest the
 * camera now, which is on the side facing it. Triangle centres, not vertices: a low-poly limb
 * has vertices only in rings at its joints.
 */
export class SkinnedTarget {
  private readonly candidates: Face[] = [];

  /**
   * Picks the candidate triangles in the current pose (the rest pose).
   * @param end where the bone ends (its child); omitted: every triangle of the bone counts
   */
  constructor(meshes: readonly SkinnedMesh[], bone: Bone | Object3D, end?: Object3D, along: [number, number] = [0.3, 0.7]) {
    const origin = new Vector3().setFromMatrixPosition(bone.matrixWorld);
    const axis = end ? new Vector3().setFromMatrixPosition(end.matrixWorld).sub(origin) : null;
    const all: Face[] = [];
    for (const mesh of meshes) {
      const k = mesh.skeleton.bones.indexOf(bone as Bone);
      if (k < 0) continue;
      const skinIndex = mesh.geometry.getAttribute('skinIndex'), skinWeight = mesh.geometry.getAttribute('skinWeight');
      const index = mesh.geometry.getIndex();
      const count = index ? index.count : mesh.geometry.getAttribute('position').count;
      for (let i = 0; i + 2 < count; i += 3) {
        const face = { mesh, a: index ? index.getX(i) : i, b: index ? index.getX(i + 1) : i + 1, c: index ? index.getX(i + 2) : i + 2 };
        if (weightOf(k, skinIndex, skinWeight, face.a) + weightOf(k, skinIndex, skinWeight, face.b) + weightOf(k, skinIndex, skinWeight, face.c) < 1.5) continue;
        if (axis) {
          const t = centre(face, _a).sub(origin).dot(axis) / axis.lengthSq();
          if (t < along[0] || t > along[1]) continue;
        }
        all.push(face);
      }
    }
    const step = Math.max(1, all.length / MAX_CANDIDATES);
    for (let i = 0; i < all.length; i += step) this.candidates.push(all[Math.floor(i)]!);
  }

  /** Writes the candidate centre nearest the camera now into `out` (world); false if there is none. */
  locate(camera: Camera, out: Vector3): boolean {
    let best = Infinity;
    for (const face of this.candidates) {
      const d = centre(face, _a).distanceToSquared(camera.position);
      if (d < best) { best = d; out.copy(_a); }
    }
    return best < Infinity;
  }
}

/** The skin weight of bone `k` (a skeleton index) on vertex `v`. */
function weightOf(k: number, index: Attribute, weight: Attribute, v: number): number {
  let w = 0;
  for (let c = 0; c < index.itemSize; c++) if (index.getComponent(v, c) === k) w += weight.getComponent(v, c);
  return w;
}

/** The centre of a triangle on the skinned (animated) surface, world space. */
function centre(face: Face, out: Vector3): Vector3 {
  const { mesh } = face;
  mesh.getVertexPosition(face.a, out);
  out.add(mesh.getVertexPosition(face.b, _b)).add(mesh.getVertexPosition(face.c, _c)).divideScalar(3);
  return out.applyMatrix4(mesh.matrixWorld);
}
