import { Matrix4, Quaternion, Vector3, type Object3D, type SkinnedMesh } from 'three';
import type { PendulumRig, RigCollider } from './rig.js';
import { checkFunction, checkOptionsObject, numberOption, optionError } from './validate.js';

/** Options of {@link createBodyColliders}. */
export interface BodyCollidersOptions {
  /** The colliders' group, in [0, 31]. @default 1 */
  group?: number;
  /**
   * Which bones get a capsule (of those that skin enough vertices). @default every bone whose
   * dominant-weight vertices number at least `minVertices`
   */
  include?: (bone: Object3D) => boolean;
  /** Bones skinning fewer vertices (by dominant weight) get no capsule. @default 16 */
  minVertices?: number;
  /**
   * The radius as a quantile of the vertices' distances from the bone's axis, in (0, 1]: 1 wraps
   * every vertex, lower fits the flesh and leaves out outliers (a nose, a thumb). @default 0.75
   */
  quantile?: number;
}

const _inv = /*@__PURE__*/ new Matrix4();
const _v = /*@__PURE__*/ new Vector3();
const _a = /*@__PURE__*/ new Vector3();
const _d = /*@__PURE__*/ new Vector3();
const _q = /*@__PURE__*/ new Quaternion();
const _up = /*@__PURE__*/ new Vector3(0, 1, 0);

/**
 * Capsules fitted to a skinned character's limbs, torso and head, so that its hair, tails and
 * coat tails stay out of its body with no hand authoring. Each bone that skins at least
 * `minVertices` vertices (by dominant weight) gets a capsule along its axis (to its largest child,
 * or a sphere for a leaf) whose radius is a quantile of those vertices' distances from the axis,
 * riding on the bone (`rig.addCollider`). The bones that got a capsule do not collide with the
 * group (the body does not push itself, so its animation plays exactly); every other bone of the
 * rig (hair, tails: too few vertices, or left out by `include`) does. The skin is read in its current pose.
 * Returns the colliders made.
 */
export function createBodyColliders(rig: PendulumRig, options: BodyCollidersOptions = {}): RigCollider[] {
  const P = 'createBodyColliders: ';
  checkOptionsObject(options, ['group', 'include', 'minVertices', 'quantile'], P);
  const group = numberOption(options.group, 1, P, 'group', { min: 0, max: 31, integer: true });
  const minVertices = numberOption(options.minVertices, 16, P, 'minVertices', { min: 1, max: 1e9, integer: true });
  const quantile = numberOption(options.quantile, 0.75, P, 'quantile', { min: 0, max: 1, above: true });
  checkFunction(options.include, P, 'include', 'a function of the bone');
  const mesh = rig.mesh as SkinnedMesh | null;
  if (!mesh) throw optionError(P, 'rig', 'a rig of a SkinnedMesh (its skin is what is fitted)', rig);
  const geometry = mesh.geometry;
  const position = geometry.getAttribute('position'), skinIndex = geometry.getAttribute('skinIndex'), skinWeight = geometry.getAttribute('skinWeight');
  if (!position || !skinIndex || !skinWeight) throw optionError(P, 'rig', 'a rig whose mesh has position, skinIndex and skinWeight attributes', rig);
  const bones = mesh.skeleton.bones;
  // Each vertex to the bone of its largest weight.
  const owner = new Int32Array(position.count);
  const counts = new Int32Array(bones.length);
  for (let v = 0; v < position.count; v++) {
    let best = -1, bw = 0;
    for (let k = 0; k < skinIndex.itemSize; k++) {
      const w = skinWeight.getComponent(v, k);
      if (w > bw) { bw = w; best = skinIndex.getComponent(v, k); }
    }
    owner[v] = best;
    if (best >= 0) counts[best]!++;
  }
  mesh.updateWorldMatrix(true, true);
  const made: RigCollider[] = [];
  const fitted = new Set<Object3D>();
  for (let b = 0; b < bones.length; b++) {
    const bone = bones[b]!;
    if (counts[b]! < minVertices || rig.jointOf(bone) < 0) continue;
    if (options.include && !options.include(bone)) continue;
    // The axis in the bone's frame: to its child with the largest subtree (as the rig's bar), or
    // none (a leaf: a sphere about its vertices' centroid).
    let child: Object3D | null = null, most = 0;
    for (const c of bone.children) {
      if (rig.jointOf(c) < 0) continue;
      let n = 0;
      c.traverse(() => { n++; });
      if (n > most) { most = n; child = c; }
    }
    _inv.copy(bone.matrixWorld).invert().multiply(mesh.matrixWorld);  // mesh -> bone frame (and units)
    const end = child ? child.position : null;
    const len2 = end ? end.lengthSq() : 0;
    const distances: number[] = [];
    const centroid = new Vector3();
    for (let v = 0; v < position.count; v++) {
      if (owner[v] !== b) continue;
      mesh.getVertexPosition(v, _v).applyMatrix4(_inv);  // skinned: in whatever pose it is
      centroid.add(_v);
      if (end && len2 > 0) {
        const t = Math.min(1, Math.max(0, _v.dot(end) / len2));
        distances.push(_v.distanceTo(_a.copy(end).multiplyScalar(t)));
      }
    }
    centroid.multiplyScalar(1 / counts[b]!);
    if (!end || len2 === 0) {
      for (let v = 0; v < position.count; v++) {
        if (owner[v] !== b) continue;
        distances.push(mesh.getVertexPosition(v, _v).applyMatrix4(_inv).distanceTo(centroid));
      }
    }
    distances.sort((x, y) => x - y);
    const radius = distances[Math.min(distances.length - 1, Math.floor(quantile * (distances.length - 1)))]!;
    if (!(radius > 0)) continue;
    if (end && len2 > 0) {
      _d.copy(end).normalize();
      _q.setFromUnitVectors(_up, _d);
      rig.addCollider(bone, {
        shape: 'capsule', radius, halfLength: Math.sqrt(len2) / 2,
        position: [end.x / 2, end.y / 2, end.z / 2], rotation: [_q.x, _q.y, _q.z, _q.w], group,
      });
    } else {
      rig.addCollider(bone, { shape: 'sphere', radius, position: [centroid.x, centroid.y, centroid.z], group });
    }
    made.push(rig.colliders[rig.colliders.length - 1]!);
    fitted.add(bone);
  }
  // The body does not collide with itself; everything else of the rig does.
  const bit = 1 << group;
  rig.bones.forEach((bone) => {
    const { tree, joint } = rig.treeJointOf(bone)!;
    const mask = tree.getJointParams(joint).collisionMask;
    tree.setJointParams(joint, { collisionMask: fitted.has(bone) ? mask & ~bit : mask | bit });
  });
  return made;
}
