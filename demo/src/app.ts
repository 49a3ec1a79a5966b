/**
 * What every scene shares: the core, the tuning panel, the plot, the stats line, the status
 * object for tests and the frame loop. A scene module default-exports a {@link SceneDef}; its
 * `setup` loads the assets once and returns a builder that makes the scene's objects in a world,
 * called again when a world option changes (the world is rebuilt).
 */
import { loadPendula, type Pendula, type Tree, type World } from '@pendula/core';
import type GUI from 'lil-gui';
import { Vector3 } from 'three';
import { createStage, type Stage, type StageOptions } from './stage.js';
import { Plot } from './ui/plot.js';
import { activeJoints, maxError, StatsLine, StepTimer } from './ui/stats.js';
import { onError, reportError, status } from './ui/status.js';
import { createTuning, JointTuner, TUNING_DEFAULTS, type TuningKey, type TuningValues } from './ui/tuning.js';

/** What a scene's setup gets. */
export interface SceneContext {
  readonly pendula: Pendula;
  /** The three.js stage (null for a scene that draws on the canvas itself). */
  readonly stage: Stage | null;
  /** The tuning panel: add the scene's own controls to it. */
  readonly gui: GUI;
  /** The panel's values, live. Build with `tuning.settlingTime` as the reference settling time. */
  readonly tuning: Readonly<TuningValues>;
  /** Call once per hit, pull or poke applied (clicks and programmatic): counts it and starts the plot's trace. */
  hit(): void;
  /** Builds the scene again in a new world (for a scene control that changes what is built). */
  rebuild(): void;
}

/** The objects of a scene in one world, from its builder. */
export interface SceneInstance {
  /** Every tree of the scene: tuned, counted and measured. */
  readonly trees: readonly Tree[];
  /** Before the step, not timed: animation mixers, anchors. */
  animate?(dt: number): void;
  /** Timed: capture + world.step(dt) + apply/update. */
  step(dt: number): void;
  /** After the step, not timed: helpers, drawing, the camera. */
  draw?(dt: number): void;
  /** Named world points for `status.targets`: each writes the point into `out`, false when there is none. */
  readonly targets?: Readonly<Record<string, (out: Vector3) => boolean>>;
  /** Scene-specific status fields, written each frame. */
  updateStatus?(): void;
  /** Shows or hides the pendulum helpers. */
  setHelpers?(visible: boolean): void;
  /** Removes the scene's objects (the world is disposed after). */
  dispose(): void;
}

/** A scene module's default export. */
export interface SceneDef {
  /** The `?scene=` name. */
  readonly name: string;
  readonly title: string;
  /** One line under the title: what to click. */
  readonly hint: string;
  /** What the helpers' colours mean, shown after the H key's hint. */
  readonly legend?: string;
  /** The tuning controls it uses. */
  readonly controls: readonly TuningKey[];
  /** Its starting values (over {@link TUNING_DEFAULTS}). */
  readonly defaults?: Partial<TuningValues>;
  /** Its own tooltips for shared controls (over `TIPS`), e.g. what a graded settling time refers to. */
  readonly tips?: Partial<Record<TuningKey, string>>;
  /** The camera, for a 3D scene; none: the scene draws on the #view canvas itself (and shows no plot). */
  readonly stage?: StageOptions;
  /** Loads the assets and adds scene controls, once; returns the builder. */
  setup(ctx: SceneContext): Promise<(world: World) => SceneInstance>;
}

const _point = new Vector3();
const HELPERS_KEY = 'h'; // toggles the pendulum helpers
const LONGEST_FRAME = 0.1; // s: a longer wall-clock frame (a background tab, a stall) advances only this much

/**
 * `?fixedStep=S`: every animation frame advances S simulated seconds (times the time scale),
 * whatever the wall clock did, so that a run is the same at any frame rate (end-to-end tests on
 * a loaded machine). `?fixedStep` alone: 1/60 s. Null: the wall clock (the default). Invalid
 * values give a notice and the wall clock.
 */
function fixedStepFromQuery(): number | null {
  const query = new URLSearchParams(location.search);
  if (!query.has('fixedStep')) return null;
  const text = query.get('fixedStep')!;
  const value = text === '' ? 1 / 60 : Number(text);
  if (Number.isFinite(value) && value > 0 && value <= LONGEST_FRAME) return value;
  status.notice = `?fixedStep=${text} is not a step in (0, ${LONGEST_FRAME}] s: using the wall clock.`;
  const note = document.createElement('p');
  note.className = 'notice';
  note.setAttribute('role', 'status');
  note.textContent = status.notice;
  document.body.append(note);
  return null;
}

/** Mounts and runs a scene until the page is left. */
export async function run(def: SceneDef): Promise<void> {
  const $ = (id: string): HTMLElement => document.getElementById(id)!;
  document.title = `Pendula: ${def.title}`;
  $('title').textContent = `Pendula: ${def.title}`;
  const hasHelpers = def.controls.includes('helpers');
  $('hint').textContent = hasHelpers ? `${def.hint} Press H to show or hide the pendulums${def.legend ? ` (${def.legend})` : ''}.` : def.hint;
  status.scene = def.name;
  const fixedStep = fixedStepFromQuery();
  status.fixedStep = fixedStep;
  onError((message) => { $('error').textContent = message; });

  const tuning: TuningValues = { ...TUNING_DEFAULTS, ...def.defaults };
  const stage = def.stage ? createStage(def.stage) : null;
  const plotCanvas = $('plot') as HTMLCanvasElement;
  plotCanvas.hidden = !stage;
  const plot = new Plot(plotCanvas);
  const timer = new StepTimer();
  const stats = new StatsLine($('stats'));
  if (stage) {
    status.rendering = stage.rendering;
    const r = stage.rendering;
    if (r.quality === 'low') stats.suffix = r.software
      ? ` · no GPU (${/swiftshader|llvmpipe|softpipe/i.exec(r.renderer)?.[0] ?? 'software WebGL'}): half resolution, no antialiasing (?quality=full)`
      : ' · half resolution, no antialiasing (?quality=low)';
  }

  let world: World | null = null;
  let instance: SceneInstance | null = null;
  let tuner: JointTuner | null = null;
  let joints = 0;
  let simTime = 0;
  let slots: Record<string, [number, number]> = {}; // one array per target, reused

  const gui = createTuning($('gui'), def.title, def.controls, tuning, (change) => {
    if (change === 'joints') tuner?.apply(tuning, def.controls);
    else if (change === 'world') rebuild();
    else if (change === 'helpers') showHelpers();
    if (change === 'joints' || change === 'world') updateResponse();
  }, def.tips);
  const showHelpers = (): void => {
    instance?.setHelpers?.(tuning.helpers);
    status.helpers = tuning.helpers;
  };
  if (hasHelpers) {
    const toggle = gui.controllers.find((c) => c.property === 'helpers')!;
    window.addEventListener('keydown', (e) => {
      const typing = e.target instanceof HTMLElement && e.target.closest('input:not([type=checkbox]), select, textarea') !== null;
      if (e.key.toLowerCase() !== HELPERS_KEY || e.ctrlKey || e.metaKey || e.altKey || typing) return;
      toggle.setValue(!tuning.helpers); // calls the panel's onChange: showHelpers()
    });
  }
  const pendula = await loadPendula();
  const updateResponse = (): void => {
    const { w0 } = pendula.gains(tuning.settlingTime, tuning.dampingRatio, { settling: tuning.settling });
    plot.setResponse(tuning.settlingTime, tuning.dampingRatio, w0, tuning.settling);
  };
  const context: SceneContext = {
    pendula, stage, gui, tuning,
    hit() {
      status.hits++;
      status.lastHitAt = performance.now();
      status.lastHitSimTime = simTime;
      plot.hit(simTime);
    },
    rebuild() { rebuild(); },
  };
  const build = await def.setup(context);

  /** (Re)creates the world with the panel's world options and the scene's objects in it. */
  function rebuild(): void {
    instance?.dispose();
    world?.dispose();
    world = pendula.createWorld({ integrator: tuning.integrator, settling: tuning.settling });
    instance = build(world);
    tuner = new JointTuner(instance.trees, tuning.settlingTime);
    tuner.apply(tuning, def.controls);
    showHelpers();
    joints = instance.trees.reduce((n, t) => n + t.jointCount, 0);
    status.targets = {};
    slots = {};
    for (const name of Object.keys(instance.targets ?? {})) { status.targets[name] = null; slots[name] = [0, 0]; }
  }
  rebuild();
  updateResponse();
  $('gui').hidden = false; // shown once the scene is built (index.html hides it while loading)

  let last = performance.now();
  function frame(now: number): void {
    try {
      const dt = (fixedStep ?? Math.min(Math.max((now - last) / 1000, 0), LONGEST_FRAME)) * tuning.timeScale;
      last = now;
      const scene = instance!;
      if (dt > 0) {
        scene.animate?.(dt);
        const t0 = performance.now();
        scene.step(dt);
        timer.add(performance.now() - t0);
        simTime += dt;
        status.simTime = simTime;
        scene.draw?.(dt);
      }
      status.maxDeviation = maxError(scene.trees);
      plot.sample(simTime, status.maxDeviation);
      stage?.render();
      status.frames++;
      status.ready = status.frames >= 10;
      status.joints = joints;
      status.activeJoints = activeJoints(scene.trees);
      status.stepMicros = timer.value;
      status.settlingTime = tuning.settlingTime;
      for (const [name, locate] of Object.entries(scene.targets ?? {})) {
        const at = slots[name]!;
        status.targets[name] = stage && locate(_point) && stage.project(_point, at) ? at : null;
      }
      scene.updateStatus?.();
      if (stage) plot.draw();
      status.stepFrames = timer.frames;
      status.clockMicros = timer.resolution;
      stats.update(now, joints, status.activeJoints, timer, fixedStep, simTime);
    } catch (err) {
      if (status.errors.length < 20) { reportError(err); console.error(err); }
    }
    requestAnimationFrame(frame);
  }
  requestAnimationFrame(frame);
}
