// Procedural skinned meshes for the adapter suites: small, exact, no assets needed.
import {
  AnimationClip, Bone, BufferAttribute, CylinderGeometry, MeshBasicMaterial, Quaternion, QuaternionKeyframeTrack, Skeleton,
  SkinnedMesh, Vector3,
} from 'three';

/**
 * A vertical column of `segments` bones (>= 2), each `height` tall (root at the origin, bones up
 * +Y), skinned smoothly: weights blend linearly from one bone's centre to the next's.
 */
export function skinnedColumn(segments = 4, height = 0.5, radius = 0.1): { mesh: SkinnedMesh; bones: Bone[] } {
  const geometry = new CylinderGeometry(radius, radius, segments * height, 12, segments * 8, false);
  geometry.translate(0, (segments * height) / 2, 0);
  const position = geometry.getAttribute('position');
  const skinIndex = new Uint16Array(4 * position.count), skinWeight = new Float32Array(4 * position.count);
  for (let v = 0; v < position.count; v++) {
    // Piecewise linear between bone centres (at (i + 0.5) height): weights are continuous, so
    // the weight at any point of a triangle is exactly the barycentric blend of its vertices'.
    const u = Math.min(segments - 1, Math.max(0, position.getY(v) / height - 0.5));
    const i = Math.min(segments - 2, Math.floor(u));
    const f = u - i;
    skinIndex[4 * v] = i; skinWeight[4 * v] = 1 - f;
    skinIndex[4 * v + 1] = i + 1; skinWeight[4 * v + 1] = f;
  }
  geometry.setAttribute('skinIndex', new BufferAttribute(skinIndex, 4));
  geometry.setAttribute('skinWeight', new BufferAttribute(skinWeight, 4));
  const bones: Bone[] = [];
  for (let i = 0; i < segments; i++) {
    const b = new Bone();
    b.name = `bone${i}`;
    if (i > 0) { b.position.y = height; bones[i - 1]!.add(b); }
    bones.push(b);
  }
  const mesh = new SkinnedMesh(geometry, new MeshBasicMaterial());
  mesh.add(bones[0]!);
  mesh.updateMatrixWorld(true);
  mesh.bind(new Skeleton(bones));
  return { mesh, bones };
}

/** A clip that sways every bone about Z and X with its own phase, `duration` s, 30 keys/s. */
export function swayClip(bones: readonly Bone[], duration = 2, amplitude = 0.3): AnimationClip {
  const times: number[] = [];
  for (let t = 0; t <= duration * 30; t++) times.push(t / 30);
  const q = new Quaternion(), axis = new Vector3();
  const tracks = bones.map((b, i) => {
    const values: number[] = [];
    for (const t of times) {
      const a = amplitude * Math.sin((2 * Math.PI * t) / duration + i);
      axis.set(Math.sin(i), 0, Math.cos(i)).normalize();
      q.setFromAxisAngle(axis, a);
      values.push(q.x, q.y, q.z, q.w);
    }
    return new QuaternionKeyframeTrack(`${b.name}.quaternion`, times, values);
  });
  return new AnimationClip('sway', duration, tracks);
}
