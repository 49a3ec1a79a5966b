/**
 * The three.js stage shared by the 3D scenes: renderer on the page's #view canvas, a camera with
 * orbit controls, a ground and lights, resizing, clicks that are not drags, and projection of
 * world points to CSS pixels (for `window.__pendula.targets`).
 */
import {
  Color, DirectionalLight, Fog, HemisphereLight, Mesh, MeshStandardMaterial, PerspectiveCamera, PlaneGeometry, Raycaster,
  Scene, Vector2, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const CLICK_SLOP = 5; // px a pointer may move between down and up and still be a click
const BACKGROUND = 0x202329;
const PANEL_WIDTH = 320; // px: the tuning panel and the plot on the right (index.html)

/** Where the camera starts. */
export interface StageOptions {
  /** Camera position, m. */
  camera: [number, number, number];
  /** The point the camera looks at and orbits, m. */
  target: [number, number, number];
  /** Vertical field of view, degrees. @default 40 */
  fov?: number;
}

/**
 * How the stage renders. Without a GPU (a software WebGL: SwiftShader, llvmpipe) a browser draws
 * the 3D scenes at 2-3 fps at full resolution with antialiasing, while the physics step takes a
 * fraction of a millisecond: the page then renders at half resolution without antialiasing
 * (`'low'`: 3-5 times the frame rate), unless `?quality=full` (or `?quality=low` on a GPU).
 */
export interface Rendering {
  /** The WebGL renderer's name, as the browser gives it ('' when it does not). */
  readonly renderer: string;
  /** Whether it is a software renderer (no GPU). */
  readonly software: boolean;
  readonly quality: 'full' | 'low';
  /** Canvas pixels per CSS pixel. */
  readonly pixelRatio: number;
}

const SOFTWARE = /swiftshader|llvmpipe|softpipe|software|basic render/i;

/** Reads the renderer's name from a throwaway context and picks the quality (see {@link Rendering}). */
function chooseRendering(): Rendering {
  let name = '';
  const probe = document.createElement('canvas').getContext('webgl2') ?? document.createElement('canvas').getContext('webgl');
  if (probe) {
    const info = probe.getExtension('WEBGL_debug_renderer_info');
    name = String(probe.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : probe.RENDERER) ?? '');
    probe.getExtension('WEBGL_lose_context')?.loseContext();
  }
  const software = SOFTWARE.test(name);
  const asked = new URLSearchParams(location.search).get('quality');
  const quality = asked === 'full' || asked === 'low' ? asked : software ? 'low' : 'full';
  return { renderer: name, software, quality, pixelRatio: quality === 'low' ? window.devicePixelRatio / 2 : window.devicePixelRatio };
}

/** The renderer, scene, camera and input of a 3D scene. */
export interface Stage {
  readonly rendering: Rendering;
  readonly canvas: HTMLCanvasElement;
  readonly renderer: WebGLRenderer;
  readonly scene: Scene;
  readonly camera: PerspectiveCamera;
  readonly controls: OrbitControls;
  /** Set by {@link Stage.rayAt}: the ray from the camera through a pixel. */
  readonly raycaster: Raycaster;
  /** Aims `raycaster` through the pixel at client coordinates (x, y) and returns it. */
  rayAt(clientX: number, clientY: number): Raycaster;
  /** Calls `handler` with the ray under the pointer on a click (down and up within 5 px: not an orbit drag). */
  onClick(handler: (ray: Raycaster, event: PointerEvent) => void): void;
  /**
   * Swipes: a drag that starts where `grab` finds something (it returns what, or null: the drag
   * orbits as usual) does not orbit; when the pointer is released more than 5 px away, `handler`
   * gets what was grabbed and the drag in CSS px (y down). Shorter ones are clicks ({@link onClick}).
   */
  onSwipe<T>(grab: (ray: Raycaster) => T | null, handler: (grabbed: T, swipe: { x: number; y: number }) => void): void;
  /** Writes the CSS pixel position of a world point (from the canvas's top-left) into `out`; false if off screen. */
  project(point: Vector3, out: [number, number]): boolean;
  /** Moves the camera and its target by the same offset (following a moving body keeps the user's orbit). */
  pan(offset: Vector3): void;
  render(): void;
}

/** Makes the stage on the #view canvas: renderer, camera and controls, a ground, a sky light and a sun with shadows. */
export function createStage(options: StageOptions): Stage {
  const canvas = document.querySelector<HTMLCanvasElement>('#view')!;
  const rendering = chooseRendering();
  const renderer = new WebGLRenderer({ canvas, antialias: rendering.quality === 'full' });
  renderer.setPixelRatio(rendering.pixelRatio);
  renderer.shadowMap.enabled = true;
  const scene = new Scene();
  scene.background = new Color(BACKGROUND);
  scene.fog = new Fog(BACKGROUND, 10, 40);
  const camera = new PerspectiveCamera(options.fov ?? 40, 1, 0.05, 100);
  camera.position.fromArray(options.camera);
  const controls = new OrbitControls(camera, canvas);
  controls.target.fromArray(options.target);
  controls.update();

  const ground = new Mesh(new PlaneGeometry(200, 200), new MeshStandardMaterial({ color: 0x3b4048, roughness: 0.95 }));
  ground.rotation.x = -Math.PI / 2;
  ground.receiveShadow = true;
  scene.add(ground);
  scene.add(new HemisphereLight(0xdde8ff, 0x2a2d33, 1.6));
  const sun = new DirectionalLight(0xffffff, 2.2);
  sun.position.set(2.5, 5, 4);
  sun.castShadow = true;
  sun.shadow.mapSize.set(1024, 1024);
  Object.assign(sun.shadow.camera, { left: -4, right: 4, top: 4, bottom: -4, near: 0.5, far: 20 });
  scene.add(sun, sun.target);

  // The view's centre (where the camera's target shows) is moved left, to the middle of the part
  // of the canvas that the tuning panel and the plot on the right leave free.
  const resize = (): void => {
    const w = canvas.clientWidth, h = Math.max(1, canvas.clientHeight);
    const shift = w > 2 * PANEL_WIDTH ? PANEL_WIDTH : 0;
    renderer.setSize(w, h, false);
    camera.aspect = (w + shift) / h;
    camera.setViewOffset(w + shift, h, shift, 0, w, h);
  };
  window.addEventListener('resize', resize);
  resize();

  const raycaster = new Raycaster();
  const pointer = new Vector2();
  const ndc = new Vector3();
  const rayAt = (clientX: number, clientY: number): Raycaster => {
    const rect = canvas.getBoundingClientRect();
    pointer.set(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(pointer, camera);
    return raycaster;
  };

  return {
    canvas, renderer, scene, camera, controls, raycaster, rayAt, rendering,
    onClick(handler) {
      let down: { x: number; y: number } | null = null;
      canvas.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY }; });
      canvas.addEventListener('pointerup', (e) => {
        if (down && Math.hypot(e.clientX - down.x, e.clientY - down.y) <= CLICK_SLOP) handler(rayAt(e.clientX, e.clientY), e);
        down = null;
      });
    },
    onSwipe<T>(grab: (ray: Raycaster) => T | null, handler: (grabbed: T, swipe: { x: number; y: number }) => void) {
      let start: { x: number; y: number; grabbed: T } | null = null;
      // Capture phase: before OrbitControls' own listener, so that a swipe does not orbit.
      canvas.addEventListener('pointerdown', (e) => {
        const grabbed = grab(rayAt(e.clientX, e.clientY));
        start = grabbed === null ? null : { x: e.clientX, y: e.clientY, grabbed };
        controls.enabled = start === null;
      }, { capture: true });
      window.addEventListener('pointerup', (e) => {
        if (start && Math.hypot(e.clientX - start.x, e.clientY - start.y) > CLICK_SLOP) {
          handler(start.grabbed, { x: e.clientX - start.x, y: e.clientY - start.y });
        }
        start = null;
        controls.enabled = true;
      });
    },
    project(point, out) {
      ndc.copy(point).project(camera);
      if (!(Math.abs(ndc.x) <= 1 && Math.abs(ndc.y) <= 1 && Math.abs(ndc.z) <= 1)) return false;
      out[0] = Math.round(((ndc.x + 1) / 2) * canvas.clientWidth * 10) / 10;
      out[1] = Math.round(((1 - ndc.y) / 2) * canvas.clientHeight * 10) / 10;
      return true;
    },
    pan(offset) {
      camera.position.add(offset);
      controls.target.add(offset);
      sun.position.add(offset);
      sun.target.position.add(offset);
    },
    render() {
      controls.update();
      renderer.render(scene, camera);
    },
  };
}
