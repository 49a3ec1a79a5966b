/**
 * `window.__pendula`: a status object for end-to-end tests, updated in place every frame by the
 * demo (tests read it; nothing in the demo reads it back). Importing this module installs it and
 * the window's 'error' and 'unhandledrejection' listeners.
 */

/** The shape of `window.__pendula`. */
export interface PendulaStatus {
  /** The current scene's name. */
  scene: string;
  /** Assets loaded and at least 10 frames rendered. */
  ready: boolean;
  /** Frames rendered. */
  frames: number;
  /** Simulated seconds so far (the sum of the frames' dt, time scale included). */
  simTime: number;
  /** `?fixedStep`: the simulated seconds every frame advances; null: the wall clock. */
  fixedStep: number | null;
  /** Errors caught by the scene, and the window's 'error' and 'unhandledrejection' events. */
  errors: string[];
  /** Pendulums in the world. */
  joints: number;
  /** Pendulums in awake trees. */
  activeJoints: number;
  /** µs per frame of capture + step + apply/update: a moving median, or a mean with a coarse clock (see `clockMicros`). */
  stepMicros: number;
  /** How many frames `stepMicros` is over. */
  stepFrames: number;
  /** The resolution of performance.now(), µs, as measured by the page (5 in Chromium when cross-origin isolated, 100 when not). */
  clockMicros: number;
  /** The current settling time setting, s. */
  settlingTime: number;
  /** Now: the largest |swing error| over all pendulums, rad. */
  maxDeviation: number;
  /** Hits, pulls and pokes applied so far (clicks and programmatic). */
  hits: number;
  /** performance.now() of the last one. */
  lastHitAt: number | null;
  /** `simTime` of the last one. */
  lastHitSimTime: number | null;
  /** Whether the pendulum helpers are shown (the H key, the panel). */
  helpers: boolean;
  /** Screen positions (CSS px from the canvas's top-left) of named points, updated each frame. */
  targets: Record<string, [number, number] | null>;
  /** 3D scenes: the WebGL renderer and the quality the page draws at (low without a GPU: see stage.ts). */
  rendering?: { renderer: string; software: boolean; quality: 'full' | 'low'; pixelRatio: number };
  /** What the page told the user about the request, e.g. an unknown `?scene=` (null: nothing). */
  notice: string | null;
  /** The characters scene only: the largest |swing error| over each rig's pendulums now, rad. */
  deviation?: Record<string, number>;
  /**
   * The characters scene only, per target (body part): `turn`, the angle (rad) between the world
   * rotation of the part's bone now and the one the animation gives it (0, bit for bit, when
   * nothing deviates it); `pinned`, whether the bone is pinned (kinematic: it moves only
   * through a bone above it).
   */
  parts?: Record<string, { turn: number; pinned: boolean }>;
  /** The cloth scene: the largest relative edge stretch of the sheet now (0.02 = 2%). */
  stretch?: number;
  /** Ropes: joints in contact with a collider during the last step; mocap: ponytail joints the body pushed out then. */
  contacts?: number;
  /** Ropes: strand segments inside the ball now; mocap: ponytail mass points inside the body (0 with colliders on). */
  penetrations?: number;
  /**
   * The vrm scene only: which avatars show and the motion (the panel's choices); `swing`, per
   * engine, the largest angle over the avatar's spring chains between each tip's direction now and
   * at rest, in the chain's parent's frame, degrees (0 at rest); the Pendula avatar's spring
   * joints and colliders.
   */
  vrm?: {
    shown: 'both' | 'pendula' | 'three-vrm';
    motion: 'idle' | 'still';
    /** PendulaVRM's `body` option, and the joints of its trees (68 and 19 for Godette). */
    body: 'react' | 'none';
    joints: number;
    swing: Record<'pendula' | 'three-vrm', number>;
    springJoints: number;
    colliders: number;
  };
}

/** The one status object, also `window.__pendula`. */
export const status: PendulaStatus = {
  scene: '',
  ready: false,
  frames: 0,
  simTime: 0,
  fixedStep: null,
  errors: [],
  joints: 0,
  activeJoints: 0,
  stepMicros: 0,
  stepFrames: 0,
  clockMicros: 0,
  settlingTime: 0,
  maxDeviation: 0,
  hits: 0,
  lastHitAt: null,
  lastHitSimTime: null,
  helpers: false,
  targets: {},
  notice: null,
};

declare global {
  interface Window {
    /** The demo's status, for end-to-end tests (read it, don't write it). */
    readonly __pendula: PendulaStatus;
  }
}
Object.defineProperty(window, '__pendula', { value: status, writable: false, enumerable: true });

const listeners: ((message: string) => void)[] = [];

/** Records an error in `status.errors` (and tells the listeners, e.g. the page's error line). */
export function reportError(error: unknown): void {
  const message = error instanceof Error ? `${error.name}: ${error.message}` : String(error);
  status.errors.push(message);
  for (const listener of listeners) listener(message);
}

/** Calls `listener` with every error recorded from now on. */
export function onError(listener: (message: string) => void): void {
  listeners.push(listener);
}

window.addEventListener('error', (e) => reportError(e.error ?? e.message));
window.addEventListener('unhandledrejection', (e) => reportError(e.reason));
