/**
 * `?scene=octopus`: the paper's procedural octopus (section 4.1), lifeless but for random pulls of
 * its tentacles' roots toward the body; click a tentacle to pull it yourself.
 */
import { Octopus, PendulumRigHelper, type OctopusOptions } from '@pendula/three';
import { Box3, type Bone, type Raycaster } from 'three';
import type { SceneContext, SceneDef, SceneInstance } from '../app.js';
import { SkinnedTarget } from '../targets.js';
import { tip } from '../ui/tuning.js';

const HEIGHT = 0.25; // m between the tentacles' lowest point and the ground
const TURN = (-5 * Math.PI) / 8; // about +Y: tentacle 0 reaches toward the camera, on the left
const MIDDLE = 5; // tentacle bone at half the tentacle's length (bones shorten by 0.9 each)

/**
 * createOctopus's Octopus, telling the demo about every pull (its own random ones included):
 * each one counts as a hit for the status and restarts the plot's trace.
 */
class CountedOctopus extends Octopus {
  constructor(options: OctopusOptions, private readonly onPull: () => void) {
    super(options);
  }

  override pull(index: number, strength?: number): void {
    super.pull(index, strength);
    this.onPull();
  }
}

/** Pulls the tentacle whose mesh the ray meets first (its dominant skinning bone's tentacle); false for none. */
function pullAt(octopus: Octopus, ray: Raycaster, ctx: SceneContext): boolean {
  const [at] = octopus.rig.raycast(ray);
  if (!at) return false;
  const { bones, weights } = octopus.rig.skinningAt(at);
  const dominant = bones[weights.indexOf(Math.max(...weights))];
  const index = octopus.tentacles.findIndex((chain) => chain.includes(dominant as Bone));
  if (index < 0) return false; // the body
  octopus.pull(index, ctx.tuning.hitStrength);
  return true;
}

const octopus: SceneDef = {
  name: 'octopus',
  title: 'octopus',
  hint: 'Random tentacle pulls (the paper, section 4.1). Click a tentacle to pull it toward the body (drag to orbit).',
  legend: "green: their response, grey-blue: the animation's targets",
  controls: ['settlingTime', 'dampingRatio', 'inertia', 'targetSpace', 'integrator', 'settling', 'hitStrength', 'helpers', 'timeScale'],
  defaults: { settlingTime: 1.2, dampingRatio: 0.25, hitStrength: 0.15 },
  tips: {
    settlingTime: 's: how long a reaction lasts, for the tentacle roots (each bone down a tentacle settles in 0.85 times its parent\'s time)',
    hitStrength: 'm (world units): how far a pull (a click, or a random one) draws the tentacle\'s root toward the body',
  },
  stage: { camera: [0, 3.3, 6.4], target: [0, 1.1, 0] },

  async setup(ctx) {
    const stage = ctx.stage!;
    const options = { pulling: true };
    let current: Octopus | null = null;
    tip(ctx.gui.add(options, 'pulling').name('random pulls'), 'the octopus pulls a random tentacle toward its body every 0.6 to 2 s').onChange(() => { if (current) current.pulling = options.pulling; });
    stage.onClick((ray) => { if (current) pullAt(current, ray, ctx); });

    return (world): SceneInstance => {
      // Settling times shorten down each tentacle (settlingTaper): the tuned value is the roots'.
      const o = new CountedOctopus({ world, seed: 7, settlingTime: ctx.tuning.settlingTime, dampingRatio: ctx.tuning.dampingRatio }, () => ctx.hit());
      o.pulling = options.pulling;
      o.mesh.castShadow = true;
      o.mesh.frustumCulled = false;
      o.mesh.position.y = HEIGHT - new Box3().setFromObject(o.mesh).min.y;
      o.mesh.rotation.y = TURN;
      stage.scene.add(o.mesh);
      o.mesh.updateMatrixWorld(true);
      const helper = new PendulumRigHelper(o.rig, { barColor: 0x33dd66, targetColor: 0x7da2e8 });
      stage.scene.add(helper);
      current = o;
      const middle = new SkinnedTarget([o.mesh], o.tentacles[0]![MIDDLE]!, o.tentacles[0]![MIDDLE + 1]!);

      return {
        trees: o.rig.trees,
        targets: { tentacle0: (out) => middle.locate(stage.camera, out) },
        animate() {
          o.pullStrength = ctx.tuning.hitStrength;
        },
        step(dt) {
          o.update(dt); // its random pulls, then rig.update(dt): capture, world.step, apply
        },
        draw() {
          helper.update();
        },
        setHelpers(visible) {
          helper.visible = visible;
        },
        dispose() {
          current = null;
          stage.scene.remove(o.mesh, helper);
          helper.dispose();
          o.dispose();
        },
      };
    };
  },
};

export default octopus;
