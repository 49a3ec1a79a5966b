/**
 * `?scene=cloth`: the paper's cloth (section 4.2), 1,520 pendulums in 16 vertical chains pinned
 * at the top edge. Click or drag on the sheet to poke it where the ray meets it, along the ray;
 * turn the wind on and off.
 */
import { PendulumCloth } from '@pendula/three';
import { CylinderGeometry, Mesh, MeshStandardMaterial, Vector3, type Raycaster } from 'three';
import { status } from '../ui/status.js';
import { tip } from '../ui/tuning.js';
import type { SceneDef, SceneInstance } from '../app.js';
import { TreeLines } from '../treeLines.js';

const TOP = 2.3; // m: the middle of the top edge
const WIDTH = 2, HEIGHT = 1.5; // m
const BOTTOM_SETTLING = 0.6 / 0.9; // the bottom row's settling time over the top row's (the core's default grading)
const DRAG_SPACING = 0.5; // a drag pokes again when the hit point has moved this fraction of the radius
const WIND = { direction: [0.2, 0, -1], strength: 2.5, gustiness: 0.7, gustFrequency: 0.4 } as const; // away from the camera

const cloth: SceneDef = {
  name: 'cloth',
  title: 'cloth',
  hint: 'Click or drag on the sheet to poke it along the ray (drag off it to orbit). 1,520 pendulums; poked chains wake, settled ones sleep.',
  legend: 'green: the bars, grey-blue: their rest directions',
  controls: ['settlingTime', 'dampingRatio', 'inertia', 'integrator', 'settling', 'hitStrength', 'hitDuration', 'helpers', 'timeScale'],
  defaults: { settlingTime: 0.9, dampingRatio: 0.5, hitStrength: 0.15 },
  tips: { settlingTime: "s: how long a reaction lasts, for the top row of the sheet (the bottom row's is 2/3 of it, the rows between graded)" },
  stage: { camera: [2.2, 2.0, 3.8], target: [0, 1.5, 0] },

  async setup(ctx) {
    const stage = ctx.stage!;
    const options = { radius: 0.4, wind: new URLSearchParams(location.search).get('wind') === '1' };
    let current: { sheet: PendulumCloth; wind(): void } | null = null;
    tip(ctx.gui.add(options, 'radius', 0.1, 1, 0.05).name('poke radius (m)'), 'm: the reach of a poke around the point hit (a smooth falloff over this radius)');
    tip(ctx.gui.add(options, 'wind').name('wind'), 'gusty wind blowing away from the camera (a sheet in wind never sleeps)').onChange(() => current?.wind());
    const rod = new Mesh(new CylinderGeometry(0.03, 0.03, WIDTH + 0.3, 12).rotateZ(Math.PI / 2), new MeshStandardMaterial({ color: 0x8a8f99, metalness: 0.6, roughness: 0.4 }));
    rod.position.set(0, TOP + 0.02, 0);
    rod.castShadow = true;
    stage.scene.add(rod);

    // Poke where the ray meets the sheet: on a click, and along a drag that starts on it.
    const last = new Vector3();
    let dragging = false;
    const poke = (ray: Raycaster, always: boolean): boolean => {
      if (!current) return false;
      const sheet = current.sheet;
      sheet.geometry.computeBoundingSphere(); // three keeps the first one it computed; the sheet moves
      const [at] = ray.intersectObject(sheet, false);
      if (!at || (!always && at.point.distanceTo(last) < DRAG_SPACING * options.radius)) return !!at;
      last.copy(at.point);
      sheet.poke(at.point, ray.ray.direction.clone().multiplyScalar(ctx.tuning.hitStrength), options.radius, ctx.tuning.hitDuration);
      ctx.hit();
      return true;
    };
    // Capture phase: before OrbitControls' own listener, so that a drag on the sheet does not orbit.
    stage.canvas.addEventListener('pointerdown', (e) => {
      dragging = poke(stage.rayAt(e.clientX, e.clientY), true);
      stage.controls.enabled = !dragging;
    }, { capture: true });
    stage.canvas.addEventListener('pointermove', (e) => { if (dragging) poke(stage.rayAt(e.clientX, e.clientY), false); });
    window.addEventListener('pointerup', () => { dragging = false; stage.controls.enabled = true; });

    return (world): SceneInstance => {
      const ts = ctx.tuning.settlingTime;
      const sheet = new PendulumCloth(world, {
        width: WIDTH, height: HEIGHT, position: [0, TOP, 0], settlingTime: [ts, ts * BOTTOM_SETTLING], dampingRatio: ctx.tuning.dampingRatio,
      });
      sheet.castShadow = true;
      stage.scene.add(sheet);
      const lines = new TreeLines(sheet.cloth.trees, { bar: 0x33dd66 });
      stage.scene.add(lines);
      const wind = (): void => world.setWind(options.wind ? { ...WIND, direction: [...WIND.direction] } : null);
      wind();
      current = { sheet, wind };
      const columns = sheet.cloth.vertexColumns, middle = Math.floor(sheet.cloth.vertexRows / 2) * columns + Math.floor(columns / 2);

      return {
        trees: sheet.cloth.trees,
        targets: { 'cloth.center': (out) => (out.fromArray(sheet.cloth.vertices, 3 * middle), true) },
        step(dt) {
          world.step(dt);
          sheet.apply(); // the vertex blend and normals into the geometry
        },
        draw() {
          if (lines.visible) lines.update();
        },
        updateStatus() {
          status.stretch = sheet.stretch;
        },
        setHelpers(visible) {
          lines.visible = visible;
        },
        dispose() {
          current = null;
          stage.scene.remove(sheet, lines);
          lines.dispose();
          sheet.dispose();
        },
      };
    };
  },
};

export default cloth;
