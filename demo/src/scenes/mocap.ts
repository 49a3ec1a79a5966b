/**
 * `?scene=mocap`: the CMU clip 01_01 (BVH, no mesh) on a capsule body made by createCapsuleBody,
 * playing; click the body to hit it while it moves (the paper's figure 6). The camera follows
 * the hips.
 */
import { PendulumRig, PendulumRigHelper, createCapsuleBody } from '@pendula/three';
import { AnimationMixer, Bone, Group, Skeleton, Vector3, type Raycaster } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import type { SceneDef, SceneInstance } from '../app.js';
import { SkinnedTarget } from '../targets.js';

const BVH_URL = new URL('../../../assets/cmu/01_01.bvh', import.meta.url).href;
const SCALE = 1.8 / 25; // BVH units: the body is ~25 units tall; ~1.8 m
const FOLLOW = 2.5; // 1/s: how fast the camera catches up with the hips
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
  hint: 'CMU 01_01 on a capsule body. Click the body to hit it while it plays (drag to orbit; the camera follows it).',
  controls: ['settlingTime', 'dampingRatio', 'inertia', 'targetSpace', 'integrator', 'settling', 'hitStrength', 'hitDuration', 'helpers', 'timeScale'],
  defaults: { settlingTime: 0.6, dampingRatio: 0.35, hitStrength: 0.3 },
  stage: { camera: [0, 1.3, 5.2], target: [0, 1.05, 0] },

  async setup(ctx) {
    const stage = ctx.stage!;
    const bvh = new BVHLoader().parse(await fetch(BVH_URL).then((r) => r.text()));
    let hit: ((ray: Raycaster) => void) | null = null;
    stage.onClick((ray) => hit?.(ray));

    return (world): SceneInstance => {
      const skeleton = copySkeleton(bvh.skeleton); // a fresh body in the rest pose for every (re)build
      const body = createCapsuleBody(skeleton, { radius: (bone, length) => RADIUS[bone.name] ?? 0.18 * length });
      body.castShadow = true;
      body.frustumCulled = false;
      const holder = new Group();
      holder.scale.setScalar(SCALE);
      holder.rotation.y = -Math.PI / 2; // the clip jumps along +z: across the screen
      holder.add(body);
      stage.scene.add(holder);
      holder.updateMatrixWorld(true);
      const rig = new PendulumRig(world, body, { defaults: { settlingTime: ctx.tuning.settlingTime, dampingRatio: ctx.tuning.dampingRatio } });
      const helper = new PendulumRigHelper(rig, { barColor: 0x33dd66, targetColor: 0x7da2e8, hitScale: 2 });
      stage.scene.add(helper);
      const mixer = new AnimationMixer(body);
      mixer.clipAction(bvh.clip).play();
      mixer.update(0);
      // The clip's hips start away from the origin: bring them over it.
      const hips = skeleton.getBoneByName('Hips')!;
      hips.updateWorldMatrix(true, false);
      const start = new Vector3().setFromMatrixPosition(hips.matrixWorld);
      holder.position.set(-start.x, 0, -start.z);

      hit = (ray) => {
        const [at] = rig.raycast(ray);
        if (!at) return;
        rig.hit(at, ray.ray.direction, ctx.tuning.hitStrength, { duration: ctx.tuning.hitDuration });
        ctx.hit();
      };
      const chest = new SkinnedTarget([body], skeleton.getBoneByName('Spine')!, skeleton.getBoneByName('Spine1')!);
      const followed = new Vector3(), offset = new Vector3();

      return {
        trees: rig.trees,
        targets: { 'body.chest': (out) => chest.locate(stage.camera, out) },
        animate(dt) {
          mixer.update(dt);
        },
        step(dt) {
          rig.update(dt); // capture, world.step, apply
        },
        draw(dt) {
          helper.update();
          followed.setFromMatrixPosition(hips.matrixWorld);
          offset.set(followed.x - stage.controls.target.x, 0, followed.z - stage.controls.target.z);
          stage.pan(offset.multiplyScalar(Math.min(1, FOLLOW * dt)));
        },
        setHelpers(visible) {
          helper.visible = visible;
        },
        dispose() {
          hit = null;
          mixer.stopAllAction();
          stage.scene.remove(holder, helper);
          helper.dispose();
          rig.dispose();
          body.geometry.dispose();
        },
      };
    };
  },
};

export default mocap;
