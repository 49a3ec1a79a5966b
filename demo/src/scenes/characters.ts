/**
 * Pendula demo, `?scene=characters` (the default): two animated characters, assimp's BCN human and
 * the irrlicht ninja, each with a PendulumRig in one shared world. Click a body to hit it: the
 * red arrow is the hit, the green bars are the pendulums' response and the grey-blue lines the
 * animation's target directions (the paper's figure 1). Importing this module mounts the scene on
 * the page's #view canvas and #panel.
 */
import { loadPendula, type JointParams } from '@pendula/core';
import { PendulumRig, PendulumRigHelper, type PendulumRigOptions } from '@pendula/three';
import {
  AnimationMixer, AnimationUtils, Box3, Color, DirectionalLight, Fog, Group, HemisphereLight, Mesh, MeshStandardMaterial,
  PerspectiveCamera, PlaneGeometry, Raycaster, Scene, Vector2, Vector3, WebGLRenderer,
  type AnimationAction, type AnimationClip, type Bone, type Intersection, type SkinnedMesh,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { GLTFLoader, type GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';

const BCN_URL = new URL('../../../assets/bcn/BCN_Epileptic.glb', import.meta.url).href;
const NINJA_URL = new URL('../../../assets/ninja/ninja.glb', import.meta.url).href;
const NINJA_CLIPS_URL = new URL('../../../assets/ninja/clips.json', import.meta.url).href;

const DEFAULTS: JointParams = { settlingTime: 0.6, dampingRatio: 0.35 };
const FACE = /Eye|Lid|Brow|Cheek|Mouth|Lip|Jaw/; // BCN face bones: pinned, they ride on the head
const NINJA_SCALE = 0.19; // the ninja is ~9.6 units tall: ~1.8 m
const SPACING = 0.75; // m from the centre to each character
const BAR_COLOR = 0x33dd66; // the response (green)
const TARGET_COLOR = 0x7da2e8; // the animation's target directions (grey-blue)
const HIT_SCALE = 2; // hit arrow length per metre of strength
const CLICK_SLOP = 5; // px a pointer may move between down and up and still be a click

/** A range of the ninja's single 25 fps clip (1-based, inclusive frames), from clips.json. */
interface ClipRange { name: string; start: number; end: number; fps: number }

interface Character {
  readonly meshes: SkinnedMesh[]; // every SkinnedMesh of the model (they share one skeleton)
  readonly mixer: AnimationMixer;
  readonly rig: PendulumRig;
  readonly helper: PendulumRigHelper;
  action: AnimationAction;
}

document.title = 'Pendula: characters';
document.querySelector<HTMLDivElement>('#panel')!.innerHTML = `
  <h1>Pendula: characters</h1>
  <label>settling time <input id="settling-time" type="range" min="0.1" max="2" step="0.05" value="${DEFAULTS.settlingTime}" />
    <output id="settling-time-value"></output></label>
  <label>damping ratio <input id="damping" type="range" min="0.05" max="1.5" step="0.05" value="${DEFAULTS.dampingRatio}" />
    <output id="damping-value"></output></label>
  <label>hit strength <input id="strength" type="range" min="0.05" max="1" step="0.05" value="0.25" />
    <output id="strength-value"></output></label>
  <label>ninja clip <select id="clip"></select></label>
  <label><input id="show-pendulums" type="checkbox" checked /> show pendulums</label>
  <span id="fps"></span>
  <p class="hint">Click a body to hit it (drag to orbit). Red: the hit; green: the pendulums' response;
    grey-blue: the animation's target directions.</p>
  <p id="status"></p>`;

const canvas = document.querySelector<HTMLCanvasElement>('#view')!;
const $ = <T extends HTMLElement>(id: string): T => document.getElementById(id) as T;
const clipSelect = $<HTMLSelectElement>('clip');
const showPendulums = $<HTMLInputElement>('show-pendulums');
const fpsOutput = $<HTMLSpanElement>('fps');
const status = $<HTMLParagraphElement>('status');

/** Binds a slider to its output; returns a getter of its value. */
function slider(id: string, format: (v: number) => string, onInput?: () => void): () => number {
  const input = $<HTMLInputElement>(id), output = $<HTMLOutputElement>(`${id}-value`);
  const show = (): void => { output.textContent = format(Number(input.value)); };
  input.addEventListener('input', () => { show(); onInput?.(); });
  show();
  return () => Number(input.value);
}

// --- Scene: renderer, camera framing both characters, ground and lights. ---
const renderer = new WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.shadowMap.enabled = true;
const scene = new Scene();
scene.background = new Color(0x202329);
scene.fog = new Fog(0x202329, 8, 30);
const camera = new PerspectiveCamera(40, 1, 0.05, 100);
camera.position.set(0, 1.5, 4.8);
const controls = new OrbitControls(camera, canvas);
controls.target.set(0, 1, 0);
controls.update();

const ground = new Mesh(new PlaneGeometry(100, 100), new MeshStandardMaterial({ color: 0x3b4048, roughness: 0.95 }));
ground.rotation.x = -Math.PI / 2;
ground.receiveShadow = true;
scene.add(ground);
scene.add(new HemisphereLight(0xdde8ff, 0x2a2d33, 1.6));
const sun = new DirectionalLight(0xffffff, 2.2);
sun.position.set(2.5, 5, 4);
sun.castShadow = true;
sun.shadow.mapSize.set(1024, 1024);
Object.assign(sun.shadow.camera, { left: -3, right: 3, top: 3, bottom: -3, near: 0.5, far: 15 });
scene.add(sun);

function resize(): void {
  renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
  camera.aspect = canvas.clientWidth / Math.max(1, canvas.clientHeight);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

// --- Load the core and the assets together. ---
const loader = new GLTFLoader();
const [pendula, bcnGltf, ninjaGltf, ranges] = await Promise.all([
  loadPendula(),
  loader.loadAsync(BCN_URL),
  loader.loadAsync(NINJA_URL),
  fetch(NINJA_CLIPS_URL).then((r) => r.json() as Promise<ClipRange[]>),
]).catch((err: unknown) => {
  status.textContent = `Could not load the demo: ${String(err)}`;
  throw err;
});
const world = pendula.createWorld();

/**
 * Puts a model in the scene, scaled by `scale`, turned to face the camera (both models face -z),
 * its root bone above (x, 0) and its feet on the ground, and rigs it. The rig is built in the rest
 * pose at the final scale, on the model's first SkinnedMesh: the others share its skeleton, so
 * `rig.hit` accepts their intersections too.
 */
function addCharacter(gltf: GLTF, x: number, scale: number, clip: AnimationClip, options: PendulumRigOptions): Character {
  const holder = new Group();
  holder.add(gltf.scene);
  holder.scale.setScalar(scale);
  holder.rotation.y = Math.PI;
  scene.add(holder);
  const meshes: SkinnedMesh[] = [];
  gltf.scene.traverse((o) => {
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
  const rig = new PendulumRig(world, meshes[0]!, { defaults: DEFAULTS, ...options });
  const helper = new PendulumRigHelper(rig, { barColor: BAR_COLOR, targetColor: TARGET_COLOR, hitScale: HIT_SCALE });
  scene.add(helper); // world space: not under the holder
  const mixer = new AnimationMixer(gltf.scene);
  return { meshes, mixer, rig, helper, action: mixer.clipAction(clip).play() };
}

const bcn = addCharacter(bcnGltf, -SPACING, 1, bcnGltf.animations[0]!, {
  bones: (b) => (FACE.test(b.name) ? { kinematic: true, targetSpace: 'parent' } : undefined),
});

// The ninja's one 12 s clip, split into its named ranges (frame f is at f / fps s).
const ninjaClips = new Map<string, AnimationClip>();
for (const r of ranges) {
  ninjaClips.set(r.name, AnimationUtils.subclip(ninjaGltf.animations[0]!, r.name, r.start, r.end + 1, r.fps));
  clipSelect.add(new Option(r.name, r.name));
}
clipSelect.value = ranges.find((r) => r.name.startsWith('Idle'))?.name ?? ranges[0]!.name;
// The ninja's head and arms hang from nodes that skin nothing (plain Object3Ds): the rig keeps
// them in the chain, so the whole body is one tree.
const ninja = addCharacter(ninjaGltf, SPACING, NINJA_SCALE, ninjaClips.get(clipSelect.value)!, {});
const characters = [bcn, ninja];

clipSelect.addEventListener('change', () => {
  ninja.action.stop();
  ninja.action = ninja.mixer.clipAction(ninjaClips.get(clipSelect.value)!).play();
});
showPendulums.addEventListener('change', () => {
  for (const c of characters) c.helper.visible = showPendulums.checked;
});

// --- HUD sliders: settling time and damping of every pendulum that is not pinned. ---
function applyParams(): void {
  const params: JointParams = { settlingTime: settlingTime(), dampingRatio: damping() };
  for (const { rig } of characters) {
    for (const tree of rig.trees) {
      for (let j = 0; j < tree.jointCount; j++) if (!tree.getJointParams(j).kinematic) tree.setJointParams(j, params);
    }
  }
}
const settlingTime = slider('settling-time', (v) => `${v.toFixed(2)} s`, applyParams);
const damping = slider('damping', (v) => v.toFixed(2), applyParams);
const strength = slider('strength', (v) => `${v.toFixed(2)} m`);

// --- Hits: a click (not a drag) on a body pushes the bones skinning the point along the ray. ---
const raycaster = new Raycaster();
const pointer = new Vector2();

/** Every intersection of the ray with a character's meshes, on their animated surfaces. */
function intersect(c: Character): Intersection[] {
  return c.meshes.flatMap((mesh) => {
    if (mesh === c.rig.mesh) return c.rig.raycast(raycaster);
    mesh.computeBoundingSphere(); // three caches the skinned bounds of the first pose it saw
    mesh.computeBoundingBox();
    return raycaster.intersectObject(mesh, false);
  });
}

function hit(clientX: number, clientY: number): void {
  const rect = canvas.getBoundingClientRect();
  pointer.set(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(pointer, camera);
  let best: { c: Character; at: Intersection } | null = null;
  for (const c of characters) {
    for (const at of intersect(c)) if (!best || at.distance < best.at.distance) best = { c, at };
  }
  best?.c.rig.hit(best.at, raycaster.ray.direction, strength());
}

let down: { x: number; y: number } | null = null;
canvas.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY }; });
canvas.addEventListener('pointerup', (e) => {
  if (down && Math.hypot(e.clientX - down.x, e.clientY - down.y) <= CLICK_SLOP) hit(e.clientX, e.clientY);
  down = null;
});

// --- Frame: animate, capture both rigs, step the world once, apply, draw. ---
let last = performance.now();
let fpsFrames = 0, fpsSince = last;
function frame(now: number): void {
  const dt = Math.min(Math.max((now - last) / 1000, 0), 0.1);
  last = now;
  if (dt > 0) {
    for (const c of characters) c.mixer.update(dt);
    for (const c of characters) c.rig.capture();
    world.step(dt);
    for (const c of characters) c.rig.apply();
    for (const c of characters) c.helper.update();
  }
  controls.update();
  renderer.render(scene, camera);
  fpsFrames++;
  if (now - fpsSince >= 500) {
    fpsOutput.textContent = `${((1000 * fpsFrames) / (now - fpsSince)).toFixed(0)} fps`;
    fpsFrames = 0;
    fpsSince = now;
  }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);
