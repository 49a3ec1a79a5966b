/**
 * `?scene=ropes`: a row of ropes and hair strands (createRope: chains whose target is gravity)
 * hanging from a bar that slides sideways back and forth, in gusty wind. They trail the bar
 * (inertia 1); click one to push it along the ray, drag across one to swipe it. Balls are thrown through the curtain: with
 * "balls collide" on (an ObjectCollider per ball, the strands' collisionRadius 1 cm) they push the
 * strands aside, off they pass through (`?collide=0` starts with it off, for the e2e test).
 */
import { createRope, hitDirection, ObjectCollider, RopeLine, type Rope } from '@pendula/three';
import { status } from '../ui/status.js';
import {
  BoxGeometry, Color, LineBasicMaterial, Mesh, MeshStandardMaterial, SphereGeometry, Vector3, type Intersection, type Ray, type Raycaster,
} from 'three';
import { tip } from '../ui/tuning.js';
import type { SceneDef, SceneInstance } from '../app.js';
import { TreeLines } from '../treeLines.js';

const COUNT = 8;
const BAR_Y = 2.4, BAR_WIDTH = 2.8; // m
const SWAY = 0.5, PERIOD = 4; // m and s of the bar's sideways motion
const LENGTHS = [1.4, 1.0, 1.6, 1.2, 1.5, 0.9, 1.3, 1.1]; // m: strands of different lengths
const SEGMENTS = 14;
const WIND = { direction: [0.4, 0, -1], strength: 1.5, gustiness: 0.5, gustFrequency: 0.3 } as const;
const PICK = 0.12; // m: how close to a line a click counts (the strands move fast: generous)
const BALL = 0.15, STRAND_RADIUS = 0.01; // m
const THROW_EVERY = 1.3, THROW_SPEED = 4.5; // s, m/s
const THROW_FROM = [1.45, 2.2] as const; // m: the ball's height and distance in front of the curtain when thrown
const CURTAIN_Y = 1.6; // m: the height it crosses the curtain at, where every strand hangs (the longest ends at 0.8 m, the shortest at 1.5 m)
const GRAVITY = 9.81;

const ropes: SceneDef = {
  name: 'ropes',
  title: 'ropes and hair',
  hint: 'Ropes trail the sliding bar and blow in the wind; balls are thrown through them; click one to push it along the ray, or drag across one to swipe it (drag off them to orbit).',
  legend: 'green: the bars, grey-blue: their targets (gravity)',
  controls: ['settlingTime', 'dampingRatio', 'inertia', 'targetSpace', 'integrator', 'settling', 'hitStrength', 'hitDuration', 'helpers', 'timeScale'],
  defaults: { settlingTime: 1.0, dampingRatio: 0.4, inertia: 1, hitStrength: 0.2 },
  tips: { settlingTime: 's: how long a reaction lasts, for the strands\' tips (the segments stiffen toward the bar)' },
  stage: { camera: [1.4, 1.9, 4.8], target: [0, 1.5, 0] },

  async setup(ctx) {
    const stage = ctx.stage!;
    const options = { wind: true, sway: true, balls: true, collide: new URLSearchParams(location.search).get('collide') !== '0' };
    type Grab = { rope: Rope; joint: number; ray: Ray };
    let current: { wind(): void; pick(ray: Raycaster): Grab | null; push(grab: Grab, direction: Vector3): void; collide(): void } | null = null;
    tip(ctx.gui.add(options, 'wind').name('wind'), 'gusty wind across the strands').onChange(() => current?.wind());
    tip(ctx.gui.add(options, 'sway').name('bar slides'), `the bar slides ${SWAY} m to each side and back every ${PERIOD} s; the strands trail it (inertia)`);
    tip(ctx.gui.add(options, 'balls').name('throw balls'), `a ${2 * BALL * 100} cm ball thrown through the curtain every ${THROW_EVERY} s`);
    tip(ctx.gui.add(options, 'collide').name('balls collide'), 'the balls push the strands aside (a collider per ball, strands 1 cm thick); off, they pass through').onChange(() => current?.collide());
    stage.raycaster.params.Line.threshold = PICK;
    // A click pushes the strand under the cursor along the view ray; a drag that starts on one
    // swipes it along the drag (across the screen: easier to see than a push in depth).
    const direction = new Vector3();
    stage.onClick((ray) => {
      const grab = current?.pick(ray);
      if (grab) current!.push(grab, grab.ray.direction);
    });
    stage.onSwipe((ray) => current?.pick(ray) ?? null, (grab, swipe) => {
      current?.push(grab, hitDirection(null, grab.ray, { mode: 'swipe', swipe, camera: stage.camera }, direction));
    });
    const bar = new Mesh(new BoxGeometry(BAR_WIDTH + 0.2, 0.06, 0.06), new MeshStandardMaterial({ color: 0x8a8f99, metalness: 0.6, roughness: 0.4 }));
    bar.position.y = BAR_Y;
    bar.castShadow = true;
    stage.scene.add(bar);
    let time = 0;

    return (world): SceneInstance => {
      const anchor = (i: number, out: number[]): number[] => {
        out[0] = bar.position.x + (i / (COUNT - 1) - 0.5) * BAR_WIDTH; out[1] = BAR_Y; out[2] = 0;
        return out;
      };
      const a = [0, 0, 0];
      const strands: Rope[] = LENGTHS.map((length, i) => createRope({
        world, segments: SEGMENTS, length, anchor: anchor(i, a),
        settlingTime: ctx.tuning.settlingTime, dampingRatio: ctx.tuning.dampingRatio, inertia: ctx.tuning.inertia,
      }));
      const colors = strands.map((_, i) => new Color().setHSL(0.08 + 0.07 * i, 0.7, 0.62));
      const lines = strands.map((rope, i) => new RopeLine(rope, new LineBasicMaterial({ color: colors[i] })));
      const tips = strands.map((_, i) => new Mesh(new SphereGeometry(0.03, 12, 8), new MeshStandardMaterial({ color: colors[i] })));
      const helper = new TreeLines(strands.map((r) => r.tree), { bar: 0x33dd66, target: 0x7da2e8 });
      stage.scene.add(...lines, ...tips, helper);
      const wind = (): void => world.setWind(options.wind ? { ...WIND, direction: [...WIND.direction] } : null);
      wind();
      // The ball: thrown from the camera's side through the curtain, on a ballistic path.
      const ball = new Mesh(new SphereGeometry(BALL, 24, 16), new MeshStandardMaterial({ color: 0xd9d2c3, roughness: 0.5 }));
      ball.castShadow = true;
      ball.visible = false;
      stage.scene.add(ball);
      const velocity = new Vector3();
      let flight = -1, throws = 0;  // s since the throw, -1: waiting
      let nextThrow = 0.5;
      const throwBall = (): void => {
        // At a strand, a different one each time: where its segment at the crossing height is now.
        const rope = strands[(3 * throws++) % COUNT]!;
        const j = Math.min(rope.segments - 1, Math.round(((BAR_Y - CURTAIN_Y) / rope.length) * rope.segments));
        ball.position.set(rope.tree.tailPositions[3 * j]!, THROW_FROM[0], THROW_FROM[1]);
        // Up just enough to cross the curtain (z = 0) at CURTAIN_Y, THROW_FROM[1] / THROW_SPEED s later.
        const t = THROW_FROM[1] / THROW_SPEED;
        velocity.set(0, (CURTAIN_Y - THROW_FROM[0] + (GRAVITY * t * t) / 2) / t, -THROW_SPEED);
        ball.visible = true;
        flight = 0;
        collider.teleport();  // picked up at the start: no sweep from where it fell
        ctx.hit();
      };
      ball.position.set(0, -10, 0);  // out of the way until thrown
      const collider = new ObjectCollider(world, ball, { radius: BALL });
      const collide = (): void => {
        for (const rope of strands) {
          for (let j = 0; j < rope.segments; j++) {
            rope.tree.setJointParams(j, { collisionRadius: STRAND_RADIUS, collisionMask: options.collide ? -1 : 0 });
          }
        }
      };
      collide();
      // Strand segments inside the ball now (the demo's own geometry check: 0 when colliding).
      const a0 = new Vector3(), a1 = new Vector3(), q = new Vector3();
      const penetrations = (): number => {
        if (!ball.visible) return 0;
        let n = 0;
        for (const rope of strands) {
          const joints = rope.tree.jointPositions, tails = rope.tree.tailPositions;
          for (let j = 0; j < rope.segments; j++) {
            a0.fromArray(joints, 3 * j);
            a1.fromArray(tails, 3 * j);
            const d = a1.clone().sub(a0), t = Math.min(1, Math.max(0, q.copy(ball.position).sub(a0).dot(d) / d.lengthSq()));
            if (a0.clone().addScaledVector(d, t).distanceTo(ball.position) < BALL + STRAND_RADIUS - 0.002) n++;
          }
        }
        return n;
      };
      const push = [0, 0, 0];
      current = {
        wind,
        collide,
        pick(ray) {
          const hits: Intersection[] = ray.intersectObjects([...lines, ...tips], false);
          const at = hits[0];
          if (!at) return null;
          const line = lines.indexOf(at.object as RopeLine), rope = strands[line >= 0 ? line : tips.indexOf(at.object as (typeof tips)[number])]!;
          const joint = line >= 0 ? Math.min(at.index ?? 0, rope.segments - 1) : rope.segments - 1; // the segment hit, or the tip
          return { rope, joint, ray: ray.ray.clone() };
        },
        push({ rope, joint }, direction) {
          direction.toArray(push);
          for (let c = 0; c < 3; c++) push[c]! *= ctx.tuning.hitStrength;
          rope.tree.perturb(joint, push, { duration: ctx.tuning.hitDuration });
          ctx.hit();
        },
      };
      const tip = (i: number, out: Vector3): Vector3 => out.fromArray(strands[i]!.tree.tailPositions, 3 * (SEGMENTS - 1));

      return {
        trees: strands.map((r) => r.tree),
        targets: {
          'rope0.tip': (out) => (tip(0, out), true),
          ball: (out) => { out.copy(ball.position); return ball.visible && Math.abs(ball.position.z) < 0.3; },  // at the curtain
        },
        animate(dt) {
          if (options.sway) time += dt;
          bar.position.x = SWAY * Math.sin((2 * Math.PI * time) / PERIOD);
          if (flight >= 0) {
            flight += dt;
            velocity.y -= GRAVITY * dt;
            ball.position.addScaledVector(velocity, dt);
            if (ball.position.z < -3) { flight = -1; ball.visible = false; ball.position.set(0, -10, 0); nextThrow = THROW_EVERY; }
          } else if (options.balls && (nextThrow -= dt) <= 0) {
            throwBall();
          }
          collider.update();  // where the ball is this frame: the step sweeps it from the last one
        },
        step(dt) {
          strands.forEach((rope, i) => rope.setAnchor(anchor(i, a))); // this frame's anchor: the ropes trail it
          world.step(dt);
          for (const line of lines) line.update();
        },
        updateStatus() {
          status.contacts = world.stats().contacts;
          status.penetrations = penetrations();
          (status as { ballZ?: number }).ballZ = ball.visible ? ball.position.z : undefined;
        },
        draw() {
          tips.forEach((m, i) => tip(i, m.position));
          if (helper.visible) helper.update();
        },
        setHelpers(visible) {
          helper.visible = visible;
        },
        dispose() {
          current = null;
          stage.scene.remove(...lines, ...tips, helper, ball);
          collider.dispose();
          ball.geometry.dispose();
          ball.material.dispose();
          for (const line of lines) line.dispose();
          for (const m of tips) { m.geometry.dispose(); m.material.dispose(); }
          helper.dispose();
          for (const rope of strands) rope.dispose();
        },
      };
    };
  },
};

export default ropes;
