/**
 * `?scene=characters` (the default): two animated characters, assimp's BCN human and the irrlicht
 * ninja, each with a PendulumRig in one shared world. Click a body to hit it: the red arrow is the
 * hit, the green bars are the pendulums' response and the grey-blue lines the animation's target
 * directions (the paper's figure 1).
 */
import type { JointParams, World } from '@pendula/core';
import { PendulumRig, PendulumRigHelper, type PendulumRigOptions } from '@pendula/three';
import {
  AnimationMixer, AnimationUtils, Box3, Group, Vector3,
  type AnimationAction, type AnimationClip, type Bone, type Intersection, type Object3D, type Raycaster, type Scene,
  type SkinnedMesh,
} from 'three';
import { GLTFLoader, type GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { clone } from 'three/examples/jsm/utils/SkeletonUtils.js';
import type { SceneDef, SceneInstance } from '../app.js';
import { SkinnedTarget } from '../targets.js';
import { maxError } from '../ui/stats.js';
import { status } from '../ui/status.js';

const BCN_URL = new URL('../../../assets/bcn/BCN_Epileptic.glb', import.meta.url).href;
const NINJA_URL = new URL('../../../assets/ninja/ninja.glb', import.meta.url).href;
const NINJA_CLIPS_URL = new URL('../../../assets/ninja/clips.json', import.meta.url).href;

const FACE = /Eye|Lid|Brow|Cheek|Mouth|Lip|Jaw/; // BCN face bones: pinned, they ride on the head
const NINJA_SCALE = 0.19; // the ninja is ~9.6 units tall: ~1.8 m
const SPACING = 0.75; // m from the centre to each character
const BAR_COLOR = 0x33dd66; // the response (green)
const TARGET_COLOR = 0x7da2e8; // the animation's target directions (grey-blue)
const HIT_SCALE = 2; // hit arrow length per metre of strength
// Bones whose surface points are `status.targets` (bone, the child it ends at).
const TARGETS: Record<string, readonly [who: 'ninja' | 'bcn', bone: string, end?: string]> = {
  'ninja.arm': ['ninja', 'Joint15', 'Joint16'],
  'ninja.chest': ['ninja', 'Joint4', 'Joint5'],
  'bcn.chest': ['bcn', 'B_Spine3', 'B_Spine4'],
  'bcn.head': ['bcn', 'B_Neck'],  // (the Head mesh: skinned to the same bones under its own Skeleton)
  'bcn.thigh': ['bcn', 'B_Hip_Left', 'B_Knee_Left'],  // (the Legs mesh)
};

/** A range of the ninja's single 25 fps clip (1-based, inclusive frames), from clips.json. */
interface ClipRange { name: string; start: number; end: number; fps: number }

interface Character {
  readonly holder: Group;
  readonly meshes: SkinnedMesh[]; // every SkinnedMesh of the model (they share one skeleton)
  readonly mixer: AnimationMixer;
  readonly rig: PendulumRig;
  readonly helper: PendulumRigHelper;
  action: AnimationAction;
}

/**
 * Puts a copy of a model in the scene, scaled by `scale`, turned by `turn` about +Y to face the
 * camera, its root bone above (x, 0) and its feet on the ground, and rigs it. The rig is built
 * in the rest pose at the final scale, on the model's first SkinnedMesh: the others share its
 * skeleton, so `rig.hit` accepts their intersections too.
 */
function addCharacter(
  scene: Scene, world: World, gltf: GLTF, placement: { x: number; scale: number; turn: number }, clip: AnimationClip, params: JointParams,
  options: PendulumRigOptions,
): Character {
  const { x, scale, turn } = placement;
  const model = clone(gltf.scene); // a fresh copy in the rest pose for every (re)build
  const holder = new Group();
  holder.add(model);
  holder.scale.setScalar(scale);
  holder.rotation.y = turn;
  scene.add(holder);
  const meshes: SkinnedMesh[] = [];
  model.traverse((o) => {
    if (!(o as SkinnedMesh).isSkinnedMesh) return;
    meshes.push(o as SkinnedMesh);
    o.castShadow = true;
    o.frustumCulled = false; // three culls a skinned mesh by its bind-pose bounds
  });
  holder.updateMatrixWorld(true);
  const bones = meshes[0]!.skeleton.bones;
  const hips = new Vector3().setFromMatrixPosition(bones.find((b) => !bones.includes(b.parent as Bone))!.matrixWorld);
  holder.position.set(x - hips.x, -new Box3().setFromObject(holder, true).min.y, -hips.z);
  holder.updateMatrixWorld(true);
  const rig = new PendulumRig(world, meshes[0]!, { defaults: params, ...options });
  const helper = new PendulumRigHelper(rig, { barColor: BAR_COLOR, targetColor: TARGET_COLOR, hitScale: HIT_SCALE });
  scene.add(helper); // world space: not under the holder
  const mixer = new AnimationMixer(model);
  return { holder, meshes, mixer, rig, helper, action: mixer.clipAction(clip).play() };
}

const characters: SceneDef = {
  name: 'characters',
  title: 'characters',
  hint: "Click a body to hit it (drag to orbit). Red: the hit; green: the pendulums' response; grey-blue: the animation's targets.",
  controls: ['settlingTime', 'dampingRatio', 'inertia', 'targetSpace', 'integrator', 'settling', 'hitStrength', 'hitDuration', 'helpers', 'timeScale'],
  defaults: { settlingTime: 0.6, dampingRatio: 0.35, hitStrength: 0.25 },
  stage: { camera: [0, 1.5, 4.8], target: [0, 1, 0] },

  async setup(ctx) {
    const stage = ctx.stage!;
    const loader = new GLTFLoader();
    const [bcnGltf, ninjaGltf, ranges] = await Promise.all([
      loader.loadAsync(BCN_URL),
      loader.loadAsync(NINJA_URL),
      fetch(NINJA_CLIPS_URL).then((r) => r.json() as Promise<ClipRange[]>),
    ]);
    // The ninja's one 12 s clip, split into its named ranges (frame f is at f / fps s).
    const ninjaClips = new Map<string, AnimationClip>();
    for (const r of ranges) ninjaClips.set(r.name, AnimationUtils.subclip(ninjaGltf.animations[0]!, r.name, r.start, r.end + 1, r.fps));
    const choice = { clip: ranges.find((r) => r.name.startsWith('Idle'))?.name ?? ranges[0]!.name };
    let current: { ninja: Character } | null = null;
    // Labels without clips.json's parenthesised remarks (the panel is narrow).
    const labels = Object.fromEntries([...ninjaClips.keys()].map((name) => [name.replace(/\s*\(.*\)\s*$/, ''), name]));
    ctx.gui.add(choice, 'clip', labels).name('ninja clip').onChange(() => {
      if (!current) return;
      current.ninja.action.stop();
      current.ninja.action = current.ninja.mixer.clipAction(ninjaClips.get(choice.clip)!).play();
    });

    // Hits: a click (not a drag) on a body pushes the bones skinning the point along the ray.
    let hitTarget: ((ray: Raycaster) => void) | null = null;
    stage.onClick((ray) => hitTarget?.(ray));

    return (world): SceneInstance => {
      const params: JointParams = { settlingTime: ctx.tuning.settlingTime, dampingRatio: ctx.tuning.dampingRatio };
      const bcn = addCharacter(stage.scene, world, bcnGltf, { x: -SPACING, scale: 1, turn: 0 }, bcnGltf.animations[0]!, params, {
        bones: (b) => (FACE.test(b.name) ? { kinematic: true, targetSpace: 'parent' } : undefined),
      });
      // The ninja's head and arms hang from nodes that skin nothing (plain Object3Ds): the rig keeps
      // them in the chain, so the whole body is one tree.
      const ninja = addCharacter(
        stage.scene, world, ninjaGltf, { x: SPACING, scale: NINJA_SCALE, turn: Math.PI }, ninjaClips.get(choice.clip)!, params, {},
      );
      const both = [bcn, ninja];
      current = { ninja };

      hitTarget = (ray) => {
        let best: { c: Character; at: Intersection } | null = null;
        // rig.raycast: every mesh skinned by the rig's skeleton, on its animated surface
        for (const c of both) for (const at of c.rig.raycast(ray)) if (!best || at.distance < best.at.distance) best = { c, at };
        if (!best) return;
        best.c.rig.hit(best.at, ray.ray.direction, ctx.tuning.hitStrength, { duration: ctx.tuning.hitDuration });
        ctx.hit();
      };

      const byName = { ninja, bcn };
      const targets: Record<string, (out: Vector3) => boolean> = {};
      for (const [name, [who, bone, end]] of Object.entries(TARGETS)) {
        const c = byName[who];
        const find = (n: string): Object3D => c.rig.bones.find((b) => b.name === n)!;
        const target = new SkinnedTarget(c.meshes, find(bone), end === undefined ? undefined : find(end));
        targets[name] = (out) => target.locate(stage.camera, out);
      }

      return {
        trees: [...bcn.rig.trees, ...ninja.rig.trees],
        targets,
        animate(dt) {
          for (const c of both) c.mixer.update(dt);
        },
        step(dt) {
          for (const c of both) c.rig.capture();
          world.step(dt); // once for both
          for (const c of both) c.rig.apply();
        },
        draw() {
          for (const c of both) c.helper.update();
        },
        updateStatus() {
          status.deviation = { ninja: maxError(ninja.rig.trees), bcn: maxError(bcn.rig.trees) };
        },
        setHelpers(visible) {
          for (const c of both) c.helper.visible = visible;
        },
        dispose() {
          hitTarget = null;
          current = null;
          for (const c of both) {
            c.mixer.stopAllAction();
            stage.scene.remove(c.holder, c.helper);
            c.helper.dispose();
            c.rig.dispose();
          }
        },
      };
    };
  },
};

export default characters;
