// Runs Godette's spring chains through the same procedural motion with three-vrm's spring bones
// or with Pendula (PendulaVRM), at a given frame rate, and records each chain's tip direction.
import { Vector3 } from 'three';
import type { VRM } from '@pixiv/three-vrm';
import { loadPendula } from '@pendula/core';
import type { Pendula, WorldOptions } from '@pendula/core';
import { PendulaVRM } from '@pendula/vrm';
import type { PendulaVRMOptions } from '@pendula/vrm';
import { GODETTE, chains, fileBytes, loadGLTF, pose, tipDirection } from './avatar.js';

export type Engine = 'three-vrm' | 'pendula';
export interface Run {
  rate: number;
  names: string[];
  /** dirs[c][k]: chain c's tip direction after frame k + 1 (t = (k + 1) / rate). */
  dirs: Vector3[][];
}

let pendula: Pendula | null = null;
const bytes = fileBytes(GODETTE);

export async function run(engine: Engine, rate: number, seconds = 3, options: PendulaVRMOptions = {}, world: WorldOptions = {}, colliders = true): Promise<Run> {
  pendula ??= await loadPendula();
  const gltf = await loadGLTF(bytes, true);
  const vrm = gltf.userData.vrm as VRM;
  const cs = chains(vrm);
  if (!colliders) for (const j of vrm.springBoneManager!.joints) j.colliderGroups = [];
  let springs: PendulaVRM | null = null;
  const w = pendula.createWorld(world);
  if (engine === 'pendula') springs = new PendulaVRM(w, vrm, options);
  const dt = 1 / rate;
  const dirs: Vector3[][] = cs.map(() => []);
  const frames = Math.round(seconds * rate);
  for (let k = 1; k <= frames; k++) {
    pose(vrm, k * dt);
    vrm.update(dt);         // humanoid (and three-vrm's springs, unless PendulaVRM replaced them)
    springs?.update(dt);
    cs.forEach((c, i) => dirs[i]!.push(tipDirection(c)));
  }
  springs?.dispose();
  w.dispose();
  return { rate, names: cs.map((c) => c.name), dirs };
}

/** RMS and largest angle (degrees) between two runs' tips per chain, at the frames of `a` (same rate). */
export function compare(a: Run, b: Run, from = 0): { name: string; rms: number; max: number }[] {
  return a.names.map((name, c) => {
    let s = 0, m = 0, n = 0;
    for (let k = from; k < a.dirs[c]!.length; k++) {
      const d = angle(a.dirs[c]![k]!, b.dirs[c]![k]!);
      s += d * d; m = Math.max(m, d); n++;
    }
    return { name, rms: Math.sqrt(s / n), max: m };
  });
}

/** Largest angle (degrees) per chain between a run and the 60 Hz run, at the times both have (multiples of 1/6 s). */
export function rateDifference(r: Run, ref: Run): { name: string; max: number }[] {
  return r.names.map((name, c) => {
    let m = 0;
    const every = r.rate / 6, refEvery = ref.rate / 6;
    for (let j = 1; j * every <= r.dirs[c]!.length && j * refEvery <= ref.dirs[c]!.length; j++) {
      m = Math.max(m, angle(r.dirs[c]![j * every - 1]!, ref.dirs[c]![j * refEvery - 1]!));
    }
    return { name, max: m };
  });
}

const angle = (a: Vector3, b: Vector3): number => (Math.acos(Math.min(1, Math.max(-1, a.dot(b)))) * 180) / Math.PI;
