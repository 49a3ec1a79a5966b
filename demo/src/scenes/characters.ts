/**
 * `?scene=characters` (the default): two animated characters, assimp's BCN human and the irrlicht
 * ninja, each with a PendulumRig in one shared world. Click a body to hit it. The helpers (off at
 * first: the H key or the panel) draw the red arrow of the hit, the green bars of the pendulums'
 * response and the grey-blue lines of the animation's target directions (the paper's figure 1).
 */
import type { JointParams, Tree, World } from '@pendula/core';
import { PendulumRig, PendulumRigHelper, type PendulumRigOptions } from '@pendula/three';
import {
  AnimationClip, AnimationMixer, AnimationUtils, Box3, DirectionalLight, Group, Quaternion, QuaternionKeyframeTrack, SpotLight,
  Vector3,
  type AnimationAction, type Bone, type Object3D, type Scene, type SkinnedMesh,
} from 'three';
import { GLTFLoader, type GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { clone } from 'three/examples/jsm/utils/SkeletonUtils.js';
import type { SceneDef, SceneInstance } from '../app.js';
import { hitBodies } from '../hits.js';
import { SkinnedTarget } from '../targets.js';
import { maxError } from '../ui/stats.js';
import { status } from '../ui/status.js';
import { tip } from '../ui/tuning.js';

const BCN_URL = new URL('../../../assets/bcn/BCN_Epileptic.glb', import.meta.url).href;
const NINJA_URL = new URL('../../../assets/ninja/ninja.glb', import.meta.url).href;
const NINJA_CLIPS_URL = new URL('../../../assets/ninja/clips.json', import.meta.url).href;

const FACE = /Eye|Lid|Brow|Cheek|Mouth|Lip|Jaw/; // BCN face bones: pinned, they ride on the head
const NINJA_SCALE = 0.19; // the ninja is ~9.6 units tall: ~1.8 m
const SPACING = 0.75; // m from the centre to each character
const BAR_COLOR = 0x33dd66; // the response (green)
const TARGET_COLOR = 0x7da2e8; // the animation's target directions (grey-blue)
const HIT_SCALE = 2; // hit arrow length per metre of strength
// Bones whose surface points are `status.targets` (bone, the child it ends at), and whose turn
// away from the animation is `status.parts`.
const TARGETS: Record<string, readonly [who: 'ninja' | 'bcn', bone: string, end?: string]> = {
  'ninja.arm': ['ninja', 'Joint15', 'Joint16'],
  'ninja.chest': ['ninja', 'Joint4', 'Joint5'],
  'ninja.head': ['ninja', 'Joint8'],  // a leaf too short to swing: pinned, the push goes to the neck
  'ninja.thigh': ['ninja', 'Joint18', 'Joint19'],
  'ninja.shin': ['ninja', 'Joint24', 'Joint25'],  // (the other leg)
  'bcn.chest': ['bcn', 'B_Spine3', 'B_Spine4'],
  'bcn.head': ['bcn', 'B_Neck'],  // (the Head mesh: skinned to the same bones under its own Skeleton)
  'bcn.thigh': ['bcn', 'B_Hip_Left', 'B_Knee_Left'],  // (the Legs mesh)
};

// The BCN file's one clip (3.3 s) throws him about ("Epileptisch"): he starts on a calm one made
// here, standing in the file's pose at STAND_AT s and breathing (BREATH: bone, degrees of lean
// about the body's left-right axis, phase in cycles), over BREATH_PERIOD s.
const STAND_AT = 0;
const BREATH_PERIOD = 4;
const BREATH: readonly [bone: string, degrees: number, phase: number][] = [
  ['B_Spine2', 1.2, 0], ['B_Spine3', 1.2, 0.05], ['B_Spine4', 1, 0.1], ['B_Neck', -1.5, 0.15],
  ['B_Clavicle_Left', 1.5, 0.1], ['B_Clavicle_Right', 1.5, 0.1], ['B_UpperArm_Left', 2, 0.3], ['B_UpperArm_Right', -2, 0.3],
];
const BCN_CLIPS = { 'stand (calm)': 'stand', 'the file\'s clip (wild)': 'file' } as const;
// A key light on the ninja (his texture is dark navy) and a rim light behind both: their outlines
// against the dark background.
const NINJA_KEY = { color: 0xfff4e8, intensity: 60, at: [SPACING - 1.6, 3, 3.4] as const, angle: Math.PI / 9 };
const RIM = { color: 0xa8c8ff, intensity: 1.6, at: [-1.5, 3.5, -4] as const };

/**
 * A calm clip for `root`'s model: every bone held where `clip` puts it at `at` s, and the
 * BREATH bones leaning back and forth about the model's left-right (world X) axis, looping.
 */
function standingClip(root: Object3D, clip: AnimationClip, at: number): AnimationClip {
  const mixer = new AnimationMixer(root);
  mixer.clipAction(clip).play();
  mixer.setTime(at);
  root.updateMatrixWorld(true);
  const tracks = clip.tracks.filter((t) => !BREATH.some(([b]) => t.name === `${b}.quaternion`)).map((t) => {
    // createInterpolant: set per track by its interpolation mode (missing from three's types)
    const sampler = (t as unknown as { createInterpolant(result: Float32Array): { evaluate(time: number): Float32Array } }).createInterpolant(new Float32Array(t.getValueSize()));
    const value = Array.from(sampler.evaluate(at));
    return new (t.constructor as new (name: string, times: number[], values: number[]) => typeof t)(t.name, [0], value);
  });
  const samples = 16, times = Array.from({ length: samples + 1 }, (_, i) => (i / samples) * BREATH_PERIOD);
  const axis = new Vector3(1, 0, 0), parent = new Quaternion(), lean = new Quaternion(), q = new Quaternion();
  for (const [name, degrees, phase] of BREATH) {
    const bone = root.getObjectByName(name);
    if (!bone) continue;
    bone.parent!.getWorldQuaternion(parent);
    const local = axis.clone().applyQuaternion(parent.clone().invert()); // world X in the parent's frame
    const values: number[] = [];
    for (const t of times) {
      lean.setFromAxisAngle(local, ((degrees * Math.PI) / 180) * Math.sin(2 * Math.PI * (t / BREATH_PERIOD - phase)));
      values.push(...q.multiplyQuaternions(lean, bone.quaternion).toArray());
    }
    tracks.push(new QuaternionKeyframeTrack(`${name}.quaternion`, times, values));
  }
  mixer.stopAllAction();
  mixer.uncacheRoot(root);
  return new AnimationClip('stand', BREATH_PERIOD, tracks);
}

/**
 * How far a bone is turned from where the animation puts it: the angle between its world rotation
 * now (the rig's output, `bone.quaternion` up the chain) and the one the animation gives it (the
 * rig's input, `tree.localRotations`, up the same chain), rad. Read after `rig.apply()`.
 */
class TurnProbe {
  private readonly chain: { node: Object3D; tree: Tree | null; joint: number }[] = [];
  /** The bone is pinned (kinematic): it moves only through a bone above it. */
  readonly pinned: boolean;
  private static readonly animated = new Quaternion();
  private static readonly output = new Quaternion();
  private static readonly local = new Quaternion();

  constructor(rig: PendulumRig, bone: Object3D) {
    for (let o: Object3D | null = bone; o && rig.jointOf(o) >= 0; o = o.parent) {
      const at = rig.treeJointOf(o)!;
      this.chain.unshift({ node: o, tree: at.tree, joint: at.joint });
    }
    this.pinned = rig.getBoneParams(bone).kinematic;
  }

  turn(): number {
    const { animated, output, local } = TurnProbe;
    animated.identity();
    output.identity();
    for (const { node, tree, joint } of this.chain) {
      output.multiply(local.copy(node.quaternion).normalize()); // (clips may hold quaternions a little off unit length)
      const r = tree!.localRotations;
      animated.multiply(local.set(r[4 * joint]!, r[4 * joint + 1]!, r[4 * joint + 2]!, r[4 * joint + 3]!).normalize());
    }
    return animated.angleTo(output);
  }
}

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
  hint: 'Click a body to hit it, or drag across it to swipe it: it reacts, then settles back onto its clip (drag off it to orbit).',
  legend: "green: their response, grey-blue: the animation's targets, red: the hit",
  controls: ['settlingTime', 'dampingRatio', 'inertia', 'targetSpace', 'integrator', 'settling', 'hitStrength', 'hitDuration', 'hitDirection', 'helpers', 'timeScale'],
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
    const choice = { clip: ranges.find((r) => r.name.startsWith('Idle'))?.name ?? ranges[0]!.name, bcn: 'stand' as string };
    const bcnClips: Record<string, AnimationClip> = {
      stand: standingClip(clone(bcnGltf.scene), bcnGltf.animations[0]!, STAND_AT),
      file: bcnGltf.animations[0]!,
    };
    let current: { ninja: Character; bcn: Character } | null = null;
    const play = (c: Character, clip: AnimationClip): void => {
      c.action.stop();
      c.action = c.mixer.clipAction(clip).play();
    };
    // Labels without clips.json's parenthesised remarks (the panel is narrow).
    const labels = Object.fromEntries([...ninjaClips.keys()].map((name) => [name.replace(/\s*\(.*\)\s*$/, ''), name]));
    tip(ctx.gui.add(choice, 'clip', labels).name('ninja clip'), "the ninja's animation: one of the 20 ranges of his 12 s clip (25 fps); the reaction plays over it")
      .onChange(() => { if (current) play(current.ninja, ninjaClips.get(choice.clip)!); });
    tip(ctx.gui.add(choice, 'bcn', BCN_CLIPS).name('BCN clip'), "the BCN man's animation: standing and breathing (calm: the reaction shows), or the file's own 3.3 s clip, which throws him about")
      .onChange(() => { if (current) play(current.bcn, bcnClips[choice.bcn]!); });

    // The ninja's key light and a rim light behind both (they stay over rebuilds).
    const key = new SpotLight(NINJA_KEY.color, NINJA_KEY.intensity, 0, NINJA_KEY.angle, 0.5, 2);
    key.position.set(...NINJA_KEY.at);
    key.target.position.set(SPACING, 1, 0);
    const rim = new DirectionalLight(RIM.color, RIM.intensity);
    rim.position.set(...RIM.at);
    rim.target.position.set(0, 1, 0);
    stage.scene.add(key, key.target, rim, rim.target);

    // Hits: a click on a body pushes the bones skinning the point (into the surface, across the
    // view, by default); a drag that starts on a body swipes it.
    let rigs: PendulumRig[] = [];
    hitBodies(ctx, () => rigs);

    return (world): SceneInstance => {
      const params: JointParams = { settlingTime: ctx.tuning.settlingTime, dampingRatio: ctx.tuning.dampingRatio };
      const bcn = addCharacter(stage.scene, world, bcnGltf, { x: -SPACING, scale: 1, turn: 0 }, bcnClips[choice.bcn]!, params, {
        bones: (b) => (FACE.test(b.name) ? { kinematic: true, targetSpace: 'parent' } : undefined),
      });
      // The ninja's head and arms hang from nodes that skin nothing (plain Object3Ds): the rig keeps
      // them in the chain, so the whole body is one tree.
      const ninja = addCharacter(
        stage.scene, world, ninjaGltf, { x: SPACING, scale: NINJA_SCALE, turn: Math.PI }, ninjaClips.get(choice.clip)!, params, {},
      );
      const both = [bcn, ninja];
      current = { ninja, bcn };

      rigs = both.map((c) => c.rig);

      const byName = { ninja, bcn };
      const targets: Record<string, (out: Vector3) => boolean> = {};
      const probes: [name: string, probe: TurnProbe][] = [];
      const parts: Record<string, { turn: number; pinned: boolean }> = {};
      for (const [name, [who, bone, end]] of Object.entries(TARGETS)) {
        const c = byName[who];
        const find = (n: string): Object3D => c.rig.bones.find((b) => b.name === n)!;
        const target = new SkinnedTarget(c.meshes, find(bone), end === undefined ? undefined : find(end));
        targets[name] = (out) => target.locate(stage.camera, out);
        const probe = new TurnProbe(c.rig, find(bone));
        probes.push([name, probe]);
        parts[name] = { turn: 0, pinned: probe.pinned };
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
          for (const c of both) if (c.helper.visible) c.helper.update();
        },
        updateStatus() {
          status.deviation = { ninja: maxError(ninja.rig.trees), bcn: maxError(bcn.rig.trees) };
          for (const [name, probe] of probes) parts[name]!.turn = probe.turn();
          status.parts = parts;
        },
        setHelpers(visible) {
          for (const c of both) c.helper.visible = visible;
        },
        dispose() {
          rigs = [];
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
