#!/usr/bin/env node
// Headless: load a .glb in Node with three's GLTFLoader.parse (no browser, no DOM), rig its
// skinned mesh with PendulumRig, hit it with a ray, play its animation for two seconds and print,
// as JSON, how far the hit deviated the body from the animation and whether it came back.
//
//   npm install @pendula/core @pendula/three three
//   node node-gltf.mjs character.glb        # (in this repository: assets/bcn/BCN_Epileptic.glb)
//
import { readFile } from 'node:fs/promises';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { loadPendula } from '@pendula/core';
import { PendulumRig } from '@pendula/three';

const file = process.argv[2] ?? new URL('../assets/bcn/BCN_Epileptic.glb', import.meta.url);
const bytes = await readFile(file);
// parse() takes an ArrayBuffer holding exactly the file (a Node Buffer may be a slice of a pool).
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const loader = new GLTFLoader();
// No textures: GLTFLoader decodes images with DOM APIs (createImageBitmap, Image) that Node does
// not have, and the rig needs none. A plugin's loadTexture answering null leaves the maps empty.
loader.register(() => ({ name: 'headless-no-textures', loadTexture: () => Promise.resolve(null) }));
const gltf = await loader.parseAsync(data, '');

const mesh = gltf.scene.getObjectByProperty('isSkinnedMesh', true);
if (!mesh) throw new Error(`${file}: no skinned mesh`);
const mixer = new THREE.AnimationMixer(gltf.scene);
if (gltf.animations[0]) mixer.clipAction(gltf.animations[0]).play();
gltf.scene.updateMatrixWorld(true);

const world = (await loadPendula()).createWorld();
const rig = new PendulumRig(world, mesh, { defaults: { settlingTime: 0.6, dampingRatio: 0.35 } });

// A ray at the chest from in front (glTF models face +Z).
const box = new THREE.Box3().setFromObject(gltf.scene, true);
const size = box.getSize(new THREE.Vector3());
const chest = box.getCenter(new THREE.Vector3()).setY(box.min.y + 0.7 * size.y);
const origin = chest.clone().setZ(box.max.z + size.y);
const raycaster = new THREE.Raycaster(origin, chest.clone().sub(origin).normalize());
const [hit] = rig.raycast(raycaster);
if (!hit) throw new Error('the ray missed the body');
// A push of a tenth of the skeleton's size (rig.size, world units): the same reaction at any scale.
const pushed = rig.hit(hit, raycaster.ray.direction, 0.1 * rig.size);

// The largest swing error of any bone (rad): 0 while the body plays its animation exactly.
const deviation = () => Math.max(0, ...rig.trees.flatMap((t) => Array.from({ length: t.jointCount }, (_, j) => Math.hypot(t.errors[2 * j], t.errors[2 * j + 1]))));

const dt = 1 / 60;
let peak = 0;
for (let frame = 0; frame < 120; frame++) {
  mixer.update(dt);
  rig.update(dt);
  peak = Math.max(peak, deviation());
}
console.log(JSON.stringify({
  mesh: mesh.name,
  bones: rig.bones.length,
  pushed,
  peakDegrees: (peak * 180) / Math.PI,
  afterDegrees: (deviation() * 180) / Math.PI,
}));
world.dispose();
