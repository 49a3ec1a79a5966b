// PendulumRig on real characters: assimp's BCN_Epileptic (54 joints, metres) playing its clip,
// and the CMU 01_01 mocap clip on a capsule body.
import { describe, expect, it } from 'vitest';
import {
  AnimationMixer, Group, Quaternion, Raycaster, SkinnedMesh, Vector3, type Bone, type Object3D,
} from 'three';
import { createCapsuleBody, PendulumRig } from '@pendula/three';
import { pendula } from '../core/helpers.js';
import { loadBvh, loadGltf } from './assets.js';

async function bcn(): Promise<{ scene: Group; mesh: SkinnedMesh; mixer: AnimationMixer; bone: (name: string) => Bone }> {
  const gltf = await loadGltf('bcn/BCN_Epileptic.glb');
  const scene = gltf.scene;
  let mesh: SkinnedMesh | undefined;
  scene.traverse((o: Object3D) => { if (!mesh && (o as SkinnedMesh).isSkinnedMesh) mesh = o as SkinnedMesh; });
  const mixer = new AnimationMixer(scene);
  mixer.clipAction(gltf.animations[0]!).play();
  scene.updateMatrixWorld(true);
  const bone = (name: string): Bone => mesh!.skeleton.getBoneByName(name)!;
  return { scene, mesh: mesh!, mixer, bone };
}

const sameQuaternion = (a: Quaternion, b: Quaternion): boolean =>
  Object.is(a.x, b.x) && Object.is(a.y, b.y) && Object.is(a.z, b.z) && Object.is(a.w, b.w);

describe('BCN_Epileptic (54 joints)', () => {
  it('maps every bone to a pendulum and, with no hit, plays the clip exactly for 1,000 frames', async () => {
    const w = (await pendula()).createWorld();
    const a = await bcn(), b = await bcn();
    const rig = new PendulumRig(w, a.mesh, { defaults: { dampingRatio: 0.4 } });
    expect(rig.bones).toHaveLength(54);
    const twin = a.mesh.skeleton.bones.map((x) => b.bone(x.name));
    for (let f = 0; f < 1000; f++) {
      a.mixer.update(1 / 60);
      b.mixer.update(1 / 60);
      rig.update(1 / 60);
      a.mesh.skeleton.bones.forEach((x, i) => {
        if (!sameQuaternion(x.quaternion, twin[i]!.quaternion)) throw new Error(`frame ${f}, ${x.name} differs from the animation`);
      });
    }
    w.dispose();
  });

  it('a hit on the left forearm resolves to it, deviates it, its ancestors and children, and everything returns', async () => {
    const w = (await pendula()).createWorld();
    const a = await bcn(), b = await bcn();
    const ts = 0.4;
    const rig = new PendulumRig(w, a.mesh, { defaults: { settlingTime: ts, dampingRatio: 0.5 } });
    for (let f = 0; f < 30; f++) { a.mixer.update(1 / 60); b.mixer.update(1 / 60); rig.update(1 / 60); }
    // Aim at the skinned vertex most bound to the forearm, from in front of the body.
    const forearm = a.bone('B_ForeArm_Left');
    const k = a.mesh.skeleton.bones.indexOf(forearm);
    const skinIndex = a.mesh.geometry.getAttribute('skinIndex'), skinWeight = a.mesh.geometry.getAttribute('skinWeight');
    let best = -1, bestW = 0;
    for (let v = 0; v < skinIndex.count; v++) {
      for (let c = 0; c < 4; c++) if (skinIndex.getComponent(v, c) === k && skinWeight.getComponent(v, c) > bestW) { bestW = skinWeight.getComponent(v, c); best = v; }
    }
    const target = a.mesh.getVertexPosition(best, new Vector3()).applyMatrix4(a.mesh.matrixWorld);
    const center = new Vector3().setFromMatrixPosition(forearm.matrixWorld);
    const from = target.clone().add(target.clone().sub(center).normalize().multiplyScalar(1));
    const hits = rig.raycast(new Raycaster(from, target.clone().sub(from).normalize()));
    expect(hits.length).toBeGreaterThan(0);
    const { bones, weights } = rig.skinningAt(hits[0]!);
    const top = bones[weights.indexOf(Math.max(...weights))]!;
    expect(['B_ForeArm_Left', 'B_Hand_Left', 'B_UpperArm_Left']).toContain(top.name);
    expect(bones.map((x) => x.name)).toContain('B_ForeArm_Left');
    rig.hit(hits[0]!, new Vector3(0, 0, -1), 0.15);

    // Deviation from the animation (angle to the twin's bone), per bone, over 4 s.
    const twin = a.mesh.skeleton.bones.map((x) => b.bone(x.name));
    const names = a.mesh.skeleton.bones.map((x) => x.name);
    const peak = new Array<number>(54).fill(0), lastOut = new Array<number>(54).fill(0);
    const history: number[][] = [];
    for (let f = 0; f < 240; f++) {
      a.mixer.update(1 / 60); b.mixer.update(1 / 60); rig.update(1 / 60);
      history.push(a.mesh.skeleton.bones.map((x, i) => x.quaternion.angleTo(twin[i]!.quaternion)));
    }
    const overall = Math.max(...history.flat());
    history.forEach((row, f) => row.forEach((d, i) => { peak[i] = Math.max(peak[i]!, d); if (d > 0.05 * overall) lastOut[i] = (f + 1) / 60; }));
    const dev = (name: string): number => peak[names.indexOf(name)]!;
    expect(dev('B_ForeArm_Left')).toBeGreaterThan(0.05);
    expect(dev('B_UpperArm_Left')).toBeGreaterThan(1e-3);   // son pursuit: its father
    expect(dev('B_Hand_Left')).toBeGreaterThan(1e-3);       // father pursuit: its son
    // The other arm moves only through the spine they share (son, then father pursuit): less.
    expect(dev('B_UpperArm_Right')).toBeLessThan(0.5 * dev('B_ForeArm_Left'));
    const returned = Math.max(...lastOut);
    console.log(`BCN forearm hit: peak ${overall.toFixed(3)} rad, every bone back within 5% at ${returned.toFixed(2)} s (settling time ${ts} s)`);
    expect(returned).toBeGreaterThan(0);
    expect(returned).toBeLessThan(4 * ts);
    expect(rig.trees[0]!.sleeping).toBe(true);
    a.mesh.skeleton.bones.forEach((x, i) => expect(sameQuaternion(x.quaternion, twin[i]!.quaternion), x.name).toBe(true));
    w.dispose();
  });

  it('reacts the same when the model is scaled by 0.01 or 100 (and hit 0.01 or 100 times as far)', async () => {
    const reaction = async (s: number): Promise<number[]> => {
      const w = (await pendula()).createWorld({ sleep: false });
      const { scene, mesh, bone } = await bcn();
      const holder = new Group();
      holder.scale.setScalar(s);
      holder.position.set(3 * s, 0, 1 * s);
      holder.add(scene);
      holder.updateMatrixWorld(true);
      const rig = new PendulumRig(w, mesh);
      rig.hitBone(bone('B_ForeArm_Left'), new Vector3(0, 0.1 * s, -0.1 * s));
      const out: number[] = [];
      for (let f = 0; f < 60; f++) {
        rig.update(1 / 60);
        const e = rig.trees[0]!.errors;
        for (let j = 0; j < e.length; j += 2) out.push(Math.hypot(e[j]!, e[j + 1]!));
      }
      w.dispose();
      return out;
    };
    const one = await reaction(1), small = await reaction(0.01), big = await reaction(100);
    expect(Math.max(...one)).toBeGreaterThan(0.05);
    const worst = (x: number[]): number => Math.max(...x.map((v, k) => Math.abs(v - one[k]!)));
    expect(worst(small)).toBeLessThan(1e-4);
    expect(worst(big)).toBeLessThan(1e-4);
  });
});

describe('CMU 01_01 on a capsule body', () => {
  it('builds a skinned capsule body, plays the clip exactly, and reacts to a hit', async () => {
    const w = (await pendula()).createWorld();
    const a = loadBvh('cmu/01_01.bvh'), b = loadBvh('cmu/01_01.bvh');
    const body = createCapsuleBody(a.skeleton);
    expect(body.isSkinnedMesh).toBe(true);
    expect(body.geometry.getAttribute('skinIndex').count).toBe(body.geometry.getAttribute('position').count);
    const mixA = new AnimationMixer(a.skeleton.bones[0]!), mixB = new AnimationMixer(b.skeleton.bones[0]!);
    mixA.clipAction(a.clip).play();
    mixB.clipAction(b.clip).play();
    const rig = new PendulumRig(w, body, { defaults: { settlingTime: 0.5, dampingRatio: 0.4 } });
    expect(rig.bones.length).toBe(a.skeleton.bones.length);
    for (let f = 0; f < 1000; f++) {
      mixA.update(1 / 60); mixB.update(1 / 60); rig.update(1 / 60);
      a.skeleton.bones.forEach((x, i) => {
        if (!sameQuaternion(x.quaternion, b.skeleton.bones[i]!.quaternion)) throw new Error(`frame ${f}, ${x.name} differs`);
      });
    }
    const arm = a.skeleton.getBoneByName('LeftForeArm')!;
    rig.hitBone(arm, new Vector3(0, 0, -3));  // BVH units (the body is ~25 units tall)
    let peak = 0;
    for (let f = 0; f < 30; f++) {
      mixA.update(1 / 60); mixB.update(1 / 60); rig.update(1 / 60);
      peak = Math.max(peak, arm.quaternion.angleTo(b.skeleton.getBoneByName('LeftForeArm')!.quaternion));
    }
    expect(peak).toBeGreaterThan(0.05);
    w.dispose();
  });
});
