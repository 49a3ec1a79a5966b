/**
 * `?scene=mocap`: the CMU clip 01_01 (BVH, no mesh) on a capsule body made by createCapsuleBody,
 * playing; click the body to hit it while it moves (the paper's figure 6). The camera follows
 * the hips. A ponytail (a rig of its own, inertia 1: it trails the head) hangs from the back of
 * the head; with "body colliders" on (createBodyColliders: capsules fitted to the body's skin) it
 * stays out of the body, off it swings through it (`?colliders=0` starts with it off).
 */
import { PendulumRig, PendulumRigHelper, createBodyColliders, createCapsuleBody } from '@pendula/three';
import {
  AnimationMixer, Bone, CapsuleGeometry, Group, Mesh, MeshStandardMaterial, Quaternion, Skeleton, Vector3, type Object3D, type Raycaster,
} from 'three';
import { status } from '../ui/status.js';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { tip } from '../ui/tuning.js';
import type { SceneDef, SceneInstance } from '../app.js';
import { hitBodies } from '../hits.js';
import { SkinnedTarget } from '../targets.js';

const BVH_URL = new URL('../../../assets/cmu/01_01.bvh', import.meta.url).href;
const SCALE = 1.8 / 25; // BVH units: the body is ~25 units tall; ~1.8 m
const FOLLOW = 2.5; // 1/s: how fast the camera catches up with the hips
const PONYTAIL = 8, PONYTAIL_RADIUS = 0.35; // bones; BVH units
// Capsule radii (BVH units) of the short trunk and head bones: 18% of their length is a thin stick.
const RADIUS: Record<string, number> = {
  LowerBack: 1.5, Spine: 1.7, Neck: 0.6, Neck1: 0.6, Head: 1.1, LHipJoint: 1.1, RHipJoint: 1.1, LeftShoulder: 0.7, RightShoulder: 0.7,
};

/** A copy of a skeleton's bones (names, rest transforms, hierarchy), unparented. */
function copySkeleton(skeleton: Skeleton): Skeleton {
  const root = skeleton.bones[0]!.clone(); // recursive: the whole hierarchy
  const bones: Bone[] = [];
  root.traverse((o) => { if ((o as Bone).isBone) bones.push(o as Bone); });
  return new Skeleton(bones);
}

const mocap: SceneDef = {
  name: 'mocap',
  title: 'mocap',
  hint: 'CMU 01_01 on a capsule body with a ponytail. Click the body to hit it while it plays, or drag across it to swipe it; "body colliders" keeps the ponytail out of it (drag to orbit).',
  legend: "green: their response, grey-blue: the animation's targets, magenta: the ponytail's contacts with the body (along each normal), red: the hit",
  controls: ['settlingTime', 'dampingRatio', 'inertia', 'targetSpace', 'integrator', 'settling', 'hitStrength', 'hitDuration', 'hitDirection', 'helpers', 'timeScale'],
  defaults: { settlingTime: 0.6, dampingRatio: 0.35, hitStrength: 0.3 },
  stage: { camera: [0, 1.3, 5.2], target: [0, 1.05, 0] },

  async setup(ctx) {
    const stage = ctx.stage!;
    const bvh = new BVHLoader().parse(await fetch(BVH_URL).then((r) => r.text()));
    let rigs: PendulumRig[] = [];
    hitBodies(ctx, () => rigs);  // clicks and swipes
    const options = { colliders: new URLSearchParams(location.search).get('colliders') !== '0' };
    let collide: (() => void) | null = null;
    tip(ctx.gui.add(options, 'colliders').name('body colliders'), "capsule colliders on the body's bones: the ponytail's pendulums slide around them instead of swinging through").onChange(() => collide?.());

    return (world): SceneInstance => {
      const skeleton = copySkeleton(bvh.skeleton); // a fresh body in the rest pose for every (re)build
      const body = createCapsuleBody(skeleton, { radius: (bone, length) => RADIUS[bone.name] ?? 0.18 * length });
      body.castShadow = true;
      body.frustumCulled = false;
      // The ponytail: bones from the back of the head, added after the body's capsules (so the body
      // draws none to it), drawn by capsules of their own.
      const head = skeleton.getBoneByName('Head')!;
      const tail: Bone[] = [];
      let parent: Object3D = head;
      for (let i = 0; i < PONYTAIL; i++) {
        const b = new Bone();
        b.name = `ponytail${i}`;
        if (i === 0) b.position.set(0, 1.3, -1.05); else b.position.set(0, -1.0, -0.12);
        parent.add(b);
        tail.push(b);
        parent = b;
      }
      // Drawn by a capsule on each bone (a child of the bone: it follows it), along its child.
      const hairGeometry = new CapsuleGeometry(PONYTAIL_RADIUS, 1.0 - PONYTAIL_RADIUS, 4, 8);
      const hairMaterial = new MeshStandardMaterial({ color: 0x6b4a2b, roughness: 0.7 });
      tail.forEach((b, i) => {
        const m = new Mesh(hairGeometry, hairMaterial);
        const next = tail[i + 1]?.position ?? new Vector3(0, -1.0, -0.12);
        m.position.copy(next).multiplyScalar(0.5);
        m.quaternion.setFromUnitVectors(new Vector3(0, 1, 0), next.clone().normalize());
        m.castShadow = true;
        b.add(m);
      });
      const holder = new Group();
      holder.scale.setScalar(SCALE);
      holder.rotation.y = -Math.PI / 2; // the clip jumps along +z: across the screen
      holder.add(body);
      stage.scene.add(holder);
      holder.updateMatrixWorld(true);
      const rig = new PendulumRig(world, body, { defaults: { settlingTime: ctx.tuning.settlingTime, dampingRatio: ctx.tuning.dampingRatio } });
      const bodyColliders = createBodyColliders(rig);  // group 1, the body itself excluded
      // The ponytail's own rig (not tuned by the panel): it trails the head and meets the body.
      const r = PONYTAIL_RADIUS * SCALE;
      const ponytail = new PendulumRig(world, tail[0]!, {
        rootKinematic: false, pinShorterThan: 0,
        defaults: { settlingTime: 0.9, dampingRatio: 0.3, inertia: 1, collisionRadius: r },
      });
      collide = (): void => {
        for (const t of ponytail.trees) for (let j = 0; j < t.jointCount; j++) t.setJointParams(j, { collisionMask: options.colliders ? 1 << 1 : 0 });
      };
      collide();
      // Ponytail mass points inside a body capsule now (the page's own check: 0 with the colliders).
      const _m = new Vector3(), _q = new Quaternion(), _t = new Quaternion(), _s = new Vector3();
      const a0 = new Vector3(), seg = new Vector3(), p = new Vector3(), d = new Vector3(), centre = new Vector3();
      const penetrations = (): number => {
        let n = 0;
        for (const c of bodyColliders) {
          c.bone.matrixWorld.decompose(_m, _q, _s);
          const scale = Math.abs(_s.x);
          _q.multiply(_t.set(c.rotation[0]!, c.rotation[1]!, c.rotation[2]!, c.rotation[3]!));
          centre.set(c.position[0]!, c.position[1]!, c.position[2]!).applyMatrix4(c.bone.matrixWorld);
          d.set(0, c.halfLength * scale, 0).applyQuaternion(_q);
          a0.copy(centre).sub(d);
          seg.copy(d).multiplyScalar(2);  // a0 to a1
          const len2 = seg.lengthSq(), R = c.radius * scale;
          for (const t of ponytail.trees) {
            for (let j = 0; j < t.jointCount; j++) {
              p.fromArray(t.tailPositions, 3 * j);
              const u = len2 > 0 ? Math.min(1, Math.max(0, d.copy(p).sub(a0).dot(seg) / len2)) : 0;
              if (p.distanceTo(d.copy(a0).addScaledVector(seg, u)) < R + r - 0.002) n++;
            }
          }
        }
        return n;
      };
      const helper = new PendulumRigHelper(rig, { barColor: 0x33dd66, targetColor: 0x7da2e8, hitScale: 2 });
      // The ponytail's own: its contacts with the body show as magenta ticks along their normals.
      const tailHelper = new PendulumRigHelper(ponytail, { barColor: 0x33dd66, targetColor: 0x7da2e8, contactLength: 0.12 });
      stage.scene.add(helper, tailHelper);
      // Ponytail joints the body pushed out during the last step (its trees' contacts view).
      const touching = (): number => {
        let n = 0;
        for (const t of ponytail.trees) {
          const c = t.contacts;
          for (let j = 0; j < t.jointCount; j++) if (c[3 * j] !== 0 || c[3 * j + 1] !== 0 || c[3 * j + 2] !== 0) n++;
        }
        return n;
      };
      const mixer = new AnimationMixer(body);
      mixer.clipAction(bvh.clip).play();
      mixer.update(0);
      // The clip's hips start away from the origin: bring them over it.
      const hips = skeleton.getBoneByName('Hips')!;
      hips.updateWorldMatrix(true, false);
      const start = new Vector3().setFromMatrixPosition(hips.matrixWorld);
      holder.position.set(-start.x, 0, -start.z);

      rigs = [rig];
      const chest = new SkinnedTarget([body], skeleton.getBoneByName('Spine')!, skeleton.getBoneByName('Spine1')!);
      const followed = new Vector3(), offset = new Vector3();

      return {
        trees: rig.trees,
        targets: { 'body.chest': (out) => chest.locate(stage.camera, out) },
        animate(dt) {
          mixer.update(dt);
        },
        step(dt) {
          // Both rigs in one world: capture both, one step, apply both.
          rig.capture();
          ponytail.capture();
          world.step(dt);
          rig.apply();
          ponytail.apply();
        },
        updateStatus() {
          status.contacts = touching();
          status.penetrations = penetrations();
        },
        draw(dt) {
          if (helper.visible) { helper.update(); tailHelper.update(); }
          followed.setFromMatrixPosition(hips.matrixWorld);
          offset.set(followed.x - stage.controls.target.x, 0, followed.z - stage.controls.target.z);
          stage.pan(offset.multiplyScalar(Math.min(1, FOLLOW * dt)));
        },
        setHelpers(visible) {
          helper.visible = tailHelper.visible = visible;
        },
        dispose() {
          rigs = [];
          mixer.stopAllAction();
          collide = null;
          stage.scene.remove(holder, helper, tailHelper);
          helper.dispose();
          tailHelper.dispose();
          rig.dispose();
          ponytail.dispose();
          body.geometry.dispose();
          hairGeometry.dispose();
          hairMaterial.dispose();
        },
      };
    };
  },
};

export default mocap;
