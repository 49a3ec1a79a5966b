/**
 * `?scene=vrm`: Godette (a VRM 0.x avatar, CC BY 3.0) twice, side by side, playing the same
 * procedural idle: the left one's hair and ribbon on three-vrm's own spring bones
 * (`vrm.springBoneManager`), the right one's on Pendula (`PendulaVRM` of `@pendula/vrm`, in a
 * world with `coupling: 'joint'`, as docs/vrm.md recommends). Click the right one (hair, buns,
 * ribbon, shorts, body) to hit it, or drag across her to swipe her (demo/src/hits.ts). The frame is docs/vrm.md's order: the motion, `vrm.update(dt)` (the
 * humanoid; the left one's spring bones too), then `springs.update(dt)` (timed).
 */
import type { World } from '@pendula/core';
import { PendulumRigHelper, type PendulumRig } from '@pendula/three';
import { PendulaVRM } from '@pendula/vrm';
import { VRMLoaderPlugin, VRMUtils, type VRM, type VRMSpringBoneManager } from '@pixiv/three-vrm';
import {
  CanvasTexture, DirectionalLight, Matrix4, SRGBColorSpace, Sprite, SpriteMaterial, Vector3,
  type Object3D, type SkinnedMesh,
} from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { SceneDef, SceneInstance } from '../app.js';
import { hitBodies } from '../hits.js';
import { SkinnedTarget } from '../targets.js';
import { status } from '../ui/status.js';
import { tip } from '../ui/tuning.js';

const GODETTE_URL = new URL('../../../assets/vrm/Godette_vrm_v4.vrm', import.meta.url).href;
const CREDIT = 'Godette by SirRichard94, VRM adaptation by Lyuma, CC BY 3.0';

const SPACING = 0.45; // m from the centre to each avatar (Godette is 1.5 m tall)
const BAR_COLOR = 0x33dd66; // the response (green)
const TARGET_COLOR = 0x7da2e8; // the animation's target directions (grey-blue)
const COLLIDER_COLOR = 0xffcc33; // the VRM's sphere colliders (yellow)
const HIT_SCALE = 2; // hit arrow length per metre of strength
const LABEL_HEIGHT = 1.6; // m: the engine's name over each head
const FADE = 0.6; // s: the idle fades in and out over this long (the motion control)
const ARMS_DOWN = 1.2; // rad: the upper arms lowered from the file's T pose

/** Which avatars show: both side by side, or one in the middle. */
const SHOWN = { 'side by side': 'both', 'Pendula only': 'pendula', 'three-vrm only': 'three-vrm' } as const;
type Shown = (typeof SHOWN)[keyof typeof SHOWN];
type Engine = 'pendula' | 'three-vrm';

// Points on the Pendula avatar's skinned surface (bone, the child it ends at) for status.targets.
const TARGETS: Record<string, readonly [bone: string, end?: string]> = {
  // (Its hair locks are low-poly: 4 to 6 vertices each, at the lock's ends: the bone's every triangle counts.)
  'vrm.hair': ['FrontHair_R'], // the lock over her right cheek (left on screen)
  'vrm.bun': ['HairBall_L'], // the bun on her left (right on screen)
  'vrm.shorts': ['thighl_Armature', 'shinl_Armature'],
  'vrm.body': ['chest_Armature', 'neck_Armature'],
};
// The ribbon (the bow under her collar, in the backpack's primitive) has 4 vertices, each half
// skinned to the Ribbon bone: too few for SkinnedTarget's "half the triangle" rule.
const RIBBON = 'Ribbon';
const RIBBON_WEIGHT = 0.9; // triangles with two of them (SkinnedTarget asks for 1.5)

/** Smoothstep on [0, 1] (clamped). */
const smooth = (x: number): number => (x <= 0 ? 0 : x >= 1 ? 1 : x * x * (3 - 2 * x));

/**
 * A glance: from -1 to 1 and back, a side every `period / 2` s, turning in `turn` s (a
 * smoothstep), so that the head and hips start and stop briskly and the hair swings.
 */
function glance(t: number, period: number, turn: number): number {
  const half = period / 2, n = Math.floor(t / half), to = n % 2 === 0 ? 1 : -1;
  return -to + 2 * to * smooth((t - n * half) / turn);
}

/**
 * The idle: she looks left and right every 1.5 s, her hips turning after her head, and sways,
 * bobs and breathes; smooth functions of t (s), times `k` in [0, 1] (0: the rest pose); the
 * arms hang down in any case. Like tests/vrm/avatar.ts's `pose` (Node-only, a test fixture),
 * with glances and the arms down.
 */
function idle(vrm: VRM, t: number, k: number, hipsRest: Vector3): void {
  const bone = (name: Parameters<VRM['humanoid']['getNormalizedBoneNode']>[0]): Object3D => vrm.humanoid.getNormalizedBoneNode(name)!;
  const wave = (hz: number, phase = 0): number => k * Math.sin(2 * Math.PI * hz * t + phase);
  const hips = bone('hips').position.copy(hipsRest);
  hips.x += 0.04 * wave(0.5);
  hips.y += 0.012 * wave(1);
  bone('hips').rotation.set(0, 0.3 * k * glance(t - 0.15, 3, 0.6), 0.05 * wave(0.5));
  bone('spine').rotation.set(0.06 * wave(0.25), 0.12 * k * glance(t - 0.08, 3, 0.5), 0.06 * wave(0.5, 1));
  bone('neck').rotation.set(0.05 * wave(0.7), 0, 0);
  bone('head').rotation.set(0.12 * wave(0.5, 0.5), 0.45 * k * glance(t, 3, 0.4), 0.1 * wave(0.5, 2));
  // VRM 0.x normalized bones are mirrored (the file faces -Z): +z lowers the left arm.
  bone('leftUpperArm').rotation.set(0, 0, ARMS_DOWN + 0.05 * wave(0.5));
  bone('rightUpperArm').rotation.set(0, 0, -ARMS_DOWN + 0.05 * wave(0.5, 0.5));
  bone('leftLowerArm').rotation.set(0, 0.25, 0);
  bone('rightLowerArm').rotation.set(0, -0.25, 0);
}

/** A spring chain: its first bone's parent, its last bone and that bone's tail (in its frame). */
interface Chain { name: string; parent: Object3D; root: Object3D; last: Object3D; tail: Vector3; rest: Vector3 }

const _a = new Vector3(), _b = new Vector3(), _c = new Vector3(), _m = new Matrix4();

/** The unit direction from a chain's root to its tip, in its parent's frame (current matrices). */
function tipInParent(c: Chain, out: Vector3): Vector3 {
  _a.setFromMatrixPosition(c.root.matrixWorld);
  out.copy(c.tail).applyMatrix4(c.last.matrixWorld).sub(_a);
  return out.transformDirection(_m.copy(c.parent.matrixWorld).invert());
}

/** The avatar's chains (0.x: a root bone and its _End), from three-vrm's joints, in the rest pose. */
function chainsOf(manager: VRMSpringBoneManager): Chain[] {
  const joints = [...manager.joints];
  const out: Chain[] = [];
  for (const j of joints) {
    if (joints.some((o) => o.bone === j.bone.parent)) continue; // not a chain's first bone
    let last = j;
    for (let next = joints.find((o) => o.bone.parent === last.bone); next; next = joints.find((o) => o.bone.parent === last.bone)) last = next;
    const tail = last.child ? last.child.position.clone() : last.initialLocalChildPosition.clone();
    const c: Chain = { name: j.bone.name, parent: j.bone.parent!, root: j.bone, last: last.bone, tail, rest: new Vector3() };
    tipInParent(c, c.rest);
    out.push(c);
  }
  return out;
}

/** The largest angle over the chains between each tip's direction now and at rest, in its parent's frame, degrees. */
function swing(chains: readonly Chain[]): number {
  let most = 0;
  for (const c of chains) most = Math.max(most, tipInParent(c, _b).angleTo(c.rest));
  return (most * 180) / Math.PI;
}

/** The centre nearest the camera of the triangles skinned to `bone` by `least` or more (the sum of their 3 vertices' weights). */
class FewVertexTarget {
  private readonly faces: { mesh: SkinnedMesh; v: [number, number, number] }[] = [];

  constructor(meshes: readonly SkinnedMesh[], bone: Object3D, least: number) {
    for (const mesh of meshes) {
      const k = mesh.skeleton.bones.indexOf(bone as never);
      const index = mesh.geometry.getIndex();
      if (k < 0 || !index) continue;
      const si = mesh.geometry.getAttribute('skinIndex'), sw = mesh.geometry.getAttribute('skinWeight');
      const weight = (v: number): number => [0, 1, 2, 3].reduce((w, c) => w + (si.getComponent(v, c) === k ? sw.getComponent(v, c) : 0), 0);
      for (let i = 0; i + 2 < index.count; i += 3) {
        const v: [number, number, number] = [index.getX(i), index.getX(i + 1), index.getX(i + 2)];
        if (weight(v[0]) + weight(v[1]) + weight(v[2]) >= least) this.faces.push({ mesh, v });
      }
    }
  }

  locate(camera: Object3D, out: Vector3): boolean {
    let best = Infinity;
    for (const { mesh, v } of this.faces) {
      mesh.getVertexPosition(v[0], _a).add(mesh.getVertexPosition(v[1], _b)).add(mesh.getVertexPosition(v[2], _c)).divideScalar(3).applyMatrix4(mesh.matrixWorld);
      const d = _a.distanceToSquared(camera.position);
      if (d < best) { best = d; out.copy(_a); }
    }
    return best < Infinity;
  }
}

/** A name over an avatar's head: a sprite of canvas text, `height` m tall. */
function label(text: string, color: string, height = 0.09): Sprite {
  const canvas = document.createElement('canvas');
  const g = canvas.getContext('2d')!;
  const font = 'bold 56px system-ui, sans-serif';
  g.font = font;
  canvas.width = Math.ceil(g.measureText(text).width) + 40;
  canvas.height = 84;
  g.font = font;
  g.fillStyle = 'rgba(20, 22, 26, 0.7)';
  g.beginPath();
  g.roundRect(0, 0, canvas.width, canvas.height, 20);
  g.fill();
  g.fillStyle = color;
  g.textBaseline = 'middle';
  g.fillText(text, 20, canvas.height / 2 + 2);
  const texture = new CanvasTexture(canvas);
  texture.colorSpace = SRGBColorSpace;
  const sprite = new Sprite(new SpriteMaterial({ map: texture, fog: false, depthWrite: false }));
  sprite.scale.set((height * canvas.width) / canvas.height, height, 1);
  sprite.renderOrder = 1;
  return sprite;
}

interface Avatar {
  readonly engine: Engine;
  readonly vrm: VRM;
  readonly meshes: SkinnedMesh[];
  readonly hipsRest: Vector3;
  /** three-vrm's spring bones (on the left avatar they run; on the right, PendulaVRM replaces them on each build). */
  readonly manager: VRMSpringBoneManager;
  readonly chains: Chain[];
}

const vrmScene: SceneDef = {
  name: 'vrm',
  title: 'VRM avatar',
  hint: `Click or swipe the right avatar (Pendula): hair, buns, ribbon, shorts, body. The left one is on three-vrm's spring bones (no hits). ${CREDIT}.`,
  legend: "green: the response, grey-blue: the targets, yellow: the file's colliders (one 1 m sphere over her head), red: the hit",
  controls: ['integrator', 'settling', 'hitStrength', 'hitDuration', 'hitDirection', 'helpers', 'timeScale'],
  // The plot's step response: Godette's front hair as PendulaVRM maps it (docs/vrm.md: Ts 0.198 s,
  // ζ 0.296); no control sets them (the springs keep the file's parameters).
  defaults: { hitStrength: 0.06, settlingTime: 0.198, dampingRatio: 0.296 },
  tips: {
    hitStrength: "m (world units): how far a click pushes the Pendula avatar's spring bones (hair locks 5 to 8 cm long) or body bones under the cursor, shared out by their skin weights",
    integrator: "world option, rebuilds the scene (the idle starts over): exact steps the VRM-mapped spring-dampers in closed form; verlet is the paper's scheme, substepped",
    settling: "world option, rebuilds the scene: how settling times are read; the VRM mapping follows it, so the springs' motion is the same either way",
  },
  stage: { camera: [0, 1.15, 3.35], target: [0, 1.0, 0], fov: 40 },

  async setup(ctx) {
    const stage = ctx.stage!;
    const loader = new GLTFLoader();
    loader.register((parser) => new VRMLoaderPlugin(parser));
    const bytes = await fetch(GODETTE_URL).then((r) => {
      if (!r.ok) throw new Error(`${GODETTE_URL}: HTTP ${r.status}`);
      return r.arrayBuffer();
    });
    // Two avatars from the same file, kept over rebuilds (a rebuild puts them back at rest).
    const load = async (engine: Engine): Promise<Avatar> => {
      const gltf = await loader.parseAsync(bytes, '');
      const vrm = gltf.userData.vrm as VRM;
      VRMUtils.rotateVRM0(vrm); // the 0.x file faces -Z: turn it to face the camera
      const meshes: SkinnedMesh[] = [];
      vrm.scene.traverse((o) => {
        if (!(o as SkinnedMesh).isSkinnedMesh) return;
        meshes.push(o as SkinnedMesh);
        o.castShadow = true;
        o.frustumCulled = false; // three culls a skinned mesh by its bind-pose bounds
      });
      vrm.scene.add(engine === 'pendula' ? label('Pendula', '#7dffa8') : label('three-vrm', '#ffd27d'));
      vrm.scene.children.at(-1)!.position.set(0, LABEL_HEIGHT, 0);
      stage.scene.add(vrm.scene);
      vrm.scene.updateMatrixWorld(true);
      const manager = vrm.springBoneManager!;
      const hipsRest = vrm.humanoid.getNormalizedBoneNode('hips')!.position.clone();
      return { engine, vrm, meshes, hipsRest, manager, chains: chainsOf(manager) };
    };
    const left = await load('three-vrm');
    const right = await load('pendula');
    const both = [left, right];

    // A front fill light: MToon shades the side away from the stage's sun flat and dark.
    const fill = new DirectionalLight(0xfff2e6, 1.2);
    fill.position.set(-2, 2, 4);
    fill.target.position.set(0, 0.9, 0);
    stage.scene.add(fill, fill.target);

    // Targets on the Pendula avatar's surface, picked in the rest pose.
    const find = (n: string): Object3D => right.vrm.scene.getObjectByName(n)!;
    const targets: [string, { locate(camera: Object3D, out: Vector3): boolean }][] = Object.entries(TARGETS).map(([name, [bone, end]]) => (
      [name, new SkinnedTarget(right.meshes, find(bone), end === undefined ? undefined : find(end))]
    ));
    targets.splice(2, 0, ['vrm.ribbon', new FewVertexTarget(right.meshes, find(RIBBON), RIBBON_WEIGHT)]);

    const choice: { shown: Shown; motion: 'idle' | 'still'; body: 'react' | 'none' } = { shown: 'both', motion: 'idle', body: 'react' };
    let current: { layout(): void } | null = null;
    tip(ctx.gui.add(choice, 'shown', SHOWN).name('spring bones'), 'side by side: three-vrm (left) and Pendula (right) on the same motion; or one of them alone, in the middle (the other keeps running, hidden)')
      .onChange(() => current?.layout());
    tip(ctx.gui.add(choice, 'motion', ['idle', 'still']).name('motion'), `idle: she looks left and right every 1.5 s and sways (both avatars, the same motion); still: it fades out over ${FADE} s to the rest pose, so a hit shows alone`);
    tip(ctx.gui.add(choice, 'body', ['react', 'none']).name('body').onChange(() => ctx.rebuild()), "PendulaVRM's body option, rebuilds the scene: react, her 52 humanoid bones are pendulums too (68 joints: a click on the body makes it react); none, only the spring bones and the bones they hang from, as three-vrm (19 joints, about half the frame time: a click on the body pushes nothing)");

    // Clicks and swipes (demo/src/hits.ts): springs.raycast and springs.hit are the rig's.
    let hittable: PendulumRig[] = [];
    hitBodies(ctx, () => hittable);

    return (_appWorld): SceneInstance => {
      // The VRM fit needs coupling 'joint' (docs/vrm.md), which the app's world does not have:
      // the scene makes its own world with the panel's options (the app's stays empty).
      const world: World = ctx.pendula.createWorld({ integrator: ctx.tuning.integrator, settling: ctx.tuning.settling, coupling: 'joint' });
      // Both avatars back at rest, three-vrm's manager back on the right one for PendulaVRM to take.
      for (const a of both) {
        a.vrm.humanoid.resetNormalizedPose();
        a.vrm.humanoid.getNormalizedBoneNode('hips')!.position.copy(a.hipsRest);
        (a.vrm as { springBoneManager?: VRMSpringBoneManager }).springBoneManager = a.manager;
        for (const j of a.manager.joints) j.bone.matrixAutoUpdate = false; // as three-vrm's joints set it
        a.vrm.update(0);
        a.manager.reset();
      }
      const springs = new PendulaVRM(world, right.vrm, { body: choice.body }); // takes right.vrm.springBoneManager off
      const helper = new PendulumRigHelper(springs.rig, { barColor: BAR_COLOR, targetColor: TARGET_COLOR, colliderColor: COLLIDER_COLOR, hitScale: HIT_SCALE });
      stage.scene.add(helper);
      let time = 0, amount = choice.motion === 'idle' ? 1 : 0;

      const layout = (): void => {
        left.vrm.scene.visible = choice.shown !== 'pendula';
        right.vrm.scene.visible = choice.shown !== 'three-vrm';
        left.vrm.scene.position.x = choice.shown === 'both' ? -SPACING : 0;
        right.vrm.scene.position.x = choice.shown === 'both' ? SPACING : 0;
        helper.visible = ctx.tuning.helpers && right.vrm.scene.visible;
        hittable = right.vrm.scene.visible ? [springs.rig] : [];
        for (const a of both) a.vrm.scene.updateMatrixWorld(true);
        springs.teleport(); // moved: no reaction
        left.manager.reset();
      };
      layout();
      current = { layout };


      const located: Record<string, (out: Vector3) => boolean> = {};
      for (const [name, target] of targets) located[name] = (out) => right.vrm.scene.visible && target.locate(stage.camera, out);
      const swings: Record<Engine, number> = { pendula: 0, 'three-vrm': 0 };

      return {
        trees: springs.rig.trees,
        targets: located,
        animate(dt) {
          time += dt;
          const goal = choice.motion === 'idle' ? 1 : 0;
          amount = goal > amount ? Math.min(goal, amount + dt / FADE) : Math.max(goal, amount - dt / FADE);
          const k = smooth(amount); // no jerk at either end
          for (const a of both) {
            idle(a.vrm, time, k, a.hipsRest);
            a.vrm.update(dt); // the humanoid; on the left one, three-vrm's spring bones too
          }
        },
        step(dt) {
          springs.update(dt); // capture, world.step(dt), apply
        },
        draw() {
          if (helper.visible) helper.update();
          for (const a of both) a.vrm.scene.updateMatrixWorld();
        },
        updateStatus() {
          swings.pendula = swing(right.chains);
          swings['three-vrm'] = swing(left.chains);
          status.vrm = { shown: choice.shown, motion: choice.motion, body: choice.body, joints: springs.rig.trees.reduce((n, t) => n + t.jointCount, 0), swing: swings, springJoints: springs.joints.length, colliders: springs.colliders.length };
        },
        setHelpers(visible) {
          helper.visible = visible && right.vrm.scene.visible;
        },
        dispose() {
          hittable = [];
          current = null;
          stage.scene.remove(helper);
          helper.dispose();
          springs.dispose();
          world.dispose();
        },
      };
    };
  },
};

export default vrmScene;
