/**
 * Live tuning shared by the scenes: a lil-gui panel over one values object, and
 * {@link JointTuner}, which applies the per-joint parameters to a scene's trees at once
 * (`tree.setJointParams`: the error and its rate are kept, so nothing jumps).
 */
import GUI from 'lil-gui';
import type { Integrator, JointParams, SettlingMode, TargetSpace, Tree } from '@pendula/core';

/** Everything the panel can tune. */
export interface TuningValues {
  /** s: every free joint's settling time, or the scene's reference joint's when it grades them. */
  settlingTime: number;
  dampingRatio: number;
  inertia: number;
  targetSpace: TargetSpace;
  /** World options, fixed at creation: changing one rebuilds the world and the scene. */
  integrator: Integrator;
  settling: SettlingMode;
  /** m (world units): how far a hit, pull or poke pushes. */
  hitStrength: number;
  /** s over which a hit is spread (0: at once). */
  hitDuration: number;
  /** Which way a click pushes: into the surface, tilted across the view (reads on screen), or along the view ray. */
  hitDirection: HitMode;
  /** Show the pendulum helpers. */
  helpers: boolean;
  /** Simulated seconds per second: below 1 is slow motion. */
  timeScale: number;
}

/** `hitDirection` of `@pendula/three` for a click ('swipe' is a drag, whatever this says). */
export type HitMode = 'surface' | 'ray';

/** A control of the panel. */
export type TuningKey = keyof TuningValues;

/** The values a scene starts from unless it says otherwise. */
export const TUNING_DEFAULTS: Readonly<TuningValues> = Object.freeze({
  settlingTime: 0.6,
  dampingRatio: 0.35,
  inertia: 0,
  targetSpace: 'world',
  integrator: 'exact',
  settling: 'exact',
  hitStrength: 0.25,
  hitDuration: 0,
  hitDirection: 'surface',
  helpers: false, // the helpers cover the meshes: off until asked for (the H key or the panel)
  timeScale: 1,
});

/**
 * One line per control, shown as its tooltip (the `title` of its row): what it does, in the
 * units it takes. Scene-specific controls get theirs with {@link tip}.
 */
export const TIPS: Readonly<Record<TuningKey, string>> = Object.freeze({
  settlingTime: 's: how long a reaction lasts; after it the swing stays within 5% of its peak',
  dampingRatio: 'ζ, no unit: below 1 the swing overshoots and wobbles back (0.2: floppy), 1 comes back without overshoot, above 1 creeps back',
  inertia: '0 to 1, no unit: how much a bone keeps its place in the world when its parent moves: 0 follows the animation exactly, 1 trails behind like hair or a rope',
  targetSpace: "world: each bone aims at the animation's world direction (the paper); parent: it aims at its animated local rotation on its parent's deviated frame, so a limb rides on a swinging parent",
  integrator: "world option, rebuilds the scene: exact steps the spring-damper in closed form (stable at any frame rate); verlet is the paper's scheme, substepped",
  settling: "world option, rebuilds the scene: exact makes the swing enter the 5% band at the settling time for any ζ; paper uses the paper's formula, late near ζ = 1, early near 0.7",
  hitStrength: 'm (world units): how far a click pushes the pendulums under the cursor, shared out by their skin weights',
  hitDuration: 's: the push is spread over this long (0: an instant shove)',
  hitDirection: 'surface: a click pushes into the surface, tilted across the view, so the reaction shows on screen; ray: along the view ray (in depth). A drag that starts on the body swipes it along the drag',
  helpers: 'draw the pendulums: green bars (the response), grey-blue lines (the animation\'s target directions), red arrow (the last hit); key H',
  timeScale: 'simulated seconds per real second: 1 is real time, 0.25 is four times slower (physics and animation)',
});

/** Gives a panel control its one-line tooltip (the title of its whole row); returns the controller. */
export function tip<C extends { domElement: HTMLElement }>(controller: C, text: string): C {
  controller.domElement.title = text;
  return controller;
}

/** What changed, for {@link createTuning}'s callback. */
export type TuningChange = 'joints' | 'world' | 'helpers' | 'other';

const JOINT_KEYS: readonly TuningKey[] = ['settlingTime', 'dampingRatio', 'inertia', 'targetSpace'];
const WORLD_KEYS: readonly TuningKey[] = ['integrator', 'settling'];

/**
 * Builds the lil-gui panel in `container` for the `controls` a scene uses, bound to `values`
 * (edited in place). `onChange` says which kind of value changed: `'joints'` (apply with a
 * {@link JointTuner}), `'world'` (rebuild the world: the labels say so), `'helpers'` or `'other'`
 * (read where used: strength, duration, time scale). Every control gets its tooltip: `tips[key]`, or
 * {@link TIPS}. Returns the panel, for scene-specific controls.
 */
export function createTuning(
  container: HTMLElement, title: string, controls: readonly TuningKey[], values: TuningValues,
  onChange: (change: TuningChange) => void, tips: Partial<Record<TuningKey, string>> = {},
): GUI {
  const gui = new GUI({ container, title, width: 290 });
  const kind = (key: TuningKey): TuningChange =>
    JOINT_KEYS.includes(key) ? 'joints' : WORLD_KEYS.includes(key) ? 'world' : key === 'helpers' ? 'helpers' : 'other';
  const add: Record<TuningKey, () => ReturnType<GUI['add']>> = {
    settlingTime: () => gui.add(values, 'settlingTime', 0.1, 3, 0.05).name('settling time (s)'),
    dampingRatio: () => gui.add(values, 'dampingRatio', 0.05, 1.5, 0.01).name('damping ratio ζ'),
    inertia: () => gui.add(values, 'inertia', 0, 1, 0.05).name('inertia'),
    targetSpace: () => gui.add(values, 'targetSpace', ['world', 'parent']).name('target space'),
    integrator: () => gui.add(values, 'integrator', ['exact', 'verlet']).name('integrator (rebuilds)'),
    settling: () => gui.add(values, 'settling', ['exact', 'paper']).name('settling (rebuilds)'),
    hitStrength: () => gui.add(values, 'hitStrength', 0.01, 1, 0.01).name('hit strength (m)'),
    hitDuration: () => gui.add(values, 'hitDuration', 0, 0.5, 0.01).name('hit duration (s)'),
    hitDirection: () => gui.add(values, 'hitDirection', ['surface', 'ray']).name('hit direction'),
    helpers: () => gui.add(values, 'helpers').name('show pendulums'),
    timeScale: () => gui.add(values, 'timeScale', 0.05, 1, 0.05).name('time scale (slow motion)'),
  };
  for (const key of controls) tip(add[key](), tips[key] ?? TIPS[key]).onChange(() => onChange(kind(key)));
  return gui;
}

/**
 * Applies the panel's per-joint values to a scene's trees, on every joint that is not kinematic
 * (pinned joints stay as they are). Settling times scale: a joint built with settling time s,
 * when the scene was built with `reference`, gets `s · value / reference`, so a scene that
 * grades its joints (octopus, ropes, cloth) keeps the grading.
 */
export class JointTuner {
  private readonly bases: Float64Array[];

  /** Reads each joint's settling time and whether it is kinematic, as built. */
  constructor(private readonly trees: readonly Tree[], private readonly reference: number) {
    this.bases = trees.map((tree) => {
      const base = new Float64Array(tree.jointCount);
      for (let j = 0; j < tree.jointCount; j++) {
        const p = tree.getJointParams(j);
        base[j] = p.kinematic ? Number.NaN : p.settlingTime;
      }
      return base;
    });
  }

  /** Sets the values of `keys` (the scene's controls) on every free joint. */
  apply(values: TuningValues, keys: readonly TuningKey[]): void {
    const params: JointParams = {};
    if (keys.includes('dampingRatio')) params.dampingRatio = values.dampingRatio;
    if (keys.includes('inertia')) params.inertia = values.inertia;
    if (keys.includes('targetSpace')) params.targetSpace = values.targetSpace;
    const scale = keys.includes('settlingTime') ? values.settlingTime / this.reference : 1;
    this.trees.forEach((tree, t) => {
      const base = this.bases[t]!;
      for (let j = 0; j < tree.jointCount; j++) {
        if (Number.isNaN(base[j])) continue;
        params.settlingTime = base[j]! * scale;
        tree.setJointParams(j, params);
      }
    });
  }
}
