// What a game loop gives the core (issue 15, points 7-9): a THREE.Clock's dt of 0 on the first
// frame and 1.35 s after a tab switch, three's Vector3 and Quaternion or { x, y, z } objects
// wherever a vector is taken, null where options go, and a reset between rounds.
import { describe, expect, it } from 'vitest';
import { PendulaError, type Tree, type World } from '@pendula/core';
import { pendula, Quaternion, thrown, Vector3 } from './helpers.js';

const chain = {
  joints: [
    { parent: -1, tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.3 },
    { parent: 0, tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.3 },
  ],
};

function state(tree: Tree): number[] {
  return [tree.outputRotations, tree.tailPositions, tree.jointPositions, tree.errors, tree.rates, tree.twists].flatMap((v) => Array.from(v));
}

/** Two worlds built and pushed the same way: what one does to the first, the second can check. */
async function twins(options = {}): Promise<[World, Tree, World, Tree]> {
  const p = await pendula();
  const make = (): [World, Tree] => {
    const world = p.createWorld(options);
    const tree = world.addTree(chain);
    tree.perturb(1, [0.2, 0, 0.1]);
    world.step(1 / 60);
    return [world, tree];
  };
  return [...make(), ...make()];
}

describe('time steps from a game loop', () => {
  it('dt = 0 changes nothing: the outputs stay bit for bit, and the next step equals a twin that never saw it', async () => {
    const [world, tree, twin, twinTree] = await twins();
    const before = state(tree);
    world.step(0);
    world.step(-0);
    expect(state(tree)).toEqual(before);
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });

  it('a dt over maxDelta (default 0.1 s) steps maxDelta: 1.35 s after a tab switch equals 0.1 s', async () => {
    const [world, tree, twin, twinTree] = await twins();
    expect(world.options.maxDelta).toBe(0.1);
    world.step(1.35);
    twin.step(0.1);
    expect(state(tree)).toEqual(state(twinTree));
    world.step(1e9);  // any finite dt is taken
    twin.step(0.1);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });

  it('maxDelta is an option in (0, 1] s: 0.25 steps 0.25, 1 keeps every dt up to 1 s', async () => {
    const [world, tree, twin, twinTree] = await twins({ maxDelta: 0.25 });
    expect(world.options.maxDelta).toBe(0.25);
    world.step(0.6);
    twin.step(0.25);
    expect(state(tree)).toEqual(state(twinTree));
    const [w1, t1, w2, t2] = await twins({ maxDelta: 1 });
    w1.step(0.9);
    w2.step(0.5);
    w2.step(0.4);
    for (const [a, b] of state(t1).map((v, i) => [v, state(t2)[i]!])) expect(Math.abs(a! - b)).toBeLessThan(1e-5);
    expect(state(t1)).not.toEqual(state(tree));
    for (const w of [world, twin, w1, w2]) w.dispose();
  });

  it('rejects a bad maxDelta and a dt that is not a finite number >= 0, naming the value', async () => {
    const p = await pendula();
    for (const [value, code] of [[0, 'OUT_OF_RANGE'], [-0.1, 'OUT_OF_RANGE'], [1.5, 'OUT_OF_RANGE'], [NaN, 'INVALID_ARGUMENT'], ['0.1', 'INVALID_ARGUMENT'], [null, 'INVALID_ARGUMENT']] as const) {
      const e = thrown(() => p.createWorld({ maxDelta: value as number }));
      expect(e.code, String(value)).toBe(code);
      expect(e.field).toBe('maxDelta');
      expect(e.message).toMatch(/^maxDelta must be .*\(0, 1\].*, got /);
    }
    const [world, tree, twin, twinTree] = await twins();
    for (const [dt, code] of [[-1, 'OUT_OF_RANGE'], [-1e-9, 'OUT_OF_RANGE'], [NaN, 'INVALID_ARGUMENT'], [Infinity, 'INVALID_ARGUMENT'], [-Infinity, 'OUT_OF_RANGE']] as const) {
      const e = thrown(() => world.step(dt));
      expect(e.code, String(dt)).toBe(code);
      expect(e.message).toBe(`dt must be a finite number of seconds >= 0, got ${dt}`);
    }
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });
});

describe('vectors and quaternions as three.js gives them', () => {
  it('takes a Vector3, a Quaternion and { x, y, z } objects as it takes arrays, bit for bit', async () => {
    const [world, tree, twin, twinTree] = await twins();
    const worldCloth = world.addCloth({ columns: 4, rows: 4 }), twinCloth = twin.addCloth({ columns: 4, rows: 4 });
    const wc = world.addCollider({ shape: 'sphere', radius: 0.1, position: new Vector3(0.3, -0.4, 0) });
    const tc = twin.addCollider({ shape: 'sphere', radius: 0.1, position: [0.3, -0.4, 0] });
    tree.setRootTransform(new Vector3(0.1, 0.2, 0.3), new Quaternion(0, Math.SQRT1_2, 0, Math.SQRT1_2));
    twinTree.setRootTransform([0.1, 0.2, 0.3], [0, Math.SQRT1_2, 0, Math.SQRT1_2]);
    tree.perturb(0, { x: 0.1, y: 0, z: -0.05 });
    twinTree.perturb(0, new Float32Array([0.1, 0, -0.05]));
    expect(worldCloth.poke(new Vector3(0, 0, 0), { x: 0.2, y: 0, z: 0 }, 1)).toBe(twinCloth.poke([0, 0, 0], [0.2, 0, 0], 1));
    wc.setTransform({ x: 0.3, y: -0.5, z: 0 }, new Quaternion());
    tc.setTransform([0.3, -0.5, 0], [0, 0, 0, 1]);
    for (let k = 0; k < 20; k++) { world.step(1 / 60); twin.step(1 / 60); }
    expect(state(tree)).toEqual(state(twinTree));
    expect(Array.from(worldCloth.vertices)).toEqual(Array.from(twinCloth.vertices));
    tree.teleport(new Vector3(5, 0, 0), { x: 0, y: 0, z: 0, w: 1 });
    twinTree.teleport([5, 0, 0], [0, 0, 0, 1]);
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });

  it('names a bad object: a Quaternion where a vector goes, a missing or non-numeric field', async () => {
    const [world, tree, twin, twinTree] = await twins();
    expect(thrown(() => tree.perturb(0, new Quaternion() as never)).message)
      .toBe('displacement must be an array of 3 numbers or an { x, y, z } object (a Vector3), got an object');
    expect(thrown(() => tree.perturb(0, { x: 1, y: 2 } as never)).field).toBe('displacement.z');
    expect(thrown(() => tree.perturb(0, { x: 1, y: '2', z: 0 } as never)).message).toBe("displacement.y must be a number, got '2'");
    expect(thrown(() => tree.perturb(0, { x: NaN, y: 0, z: 0 })).message).toBe('displacement[0] (joint 0) must be a finite number, got NaN');
    expect(thrown(() => tree.setRootTransform([0, 0, 0], new Vector3() as never)).field).toBe('rotation.w');
    expect(thrown(() => tree.setRootTransform([0, 0, 0], { x: 0, y: 0, z: 0, w: 2 })).code).toBe('OUT_OF_RANGE');
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });
});

describe('null options and reset', () => {
  it('null where options go is a PendulaError naming the options, never a TypeError', async () => {
    const p = await pendula();
    const [world, tree, twin, twinTree] = await twins();
    const calls: [() => unknown, string][] = [
      [() => tree.perturb(0, [0.1, 0, 0], null as never), 'options'],
      [() => p.createWorld(null as never), 'options'],
      [() => world.addCloth(null as never), 'cloth'],
      [() => world.addCollider(null as never), 'collider'],
      [() => tree.setJointParams(0, null as never), 'params'],
      [() => world.stats(null as never), 'target'],
    ];
    for (const [call, field] of calls) {
      const e = thrown(call);
      expect(e, field).toBeInstanceOf(PendulaError);
      expect(e.code).toBe('INVALID_ARGUMENT');
      expect(e.field ?? '').toContain(field);
    }
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });

  it('reset() ends every reaction at once: the next step plays the animation exactly, as a new tree does', async () => {
    const p = await pendula();
    const [world, tree] = await twins();
    for (let k = 0; k < 5; k++) world.step(1 / 60);
    expect(tree.isSettled()).toBe(false);
    tree.reset();
    expect(Array.from(tree.errors).every((e) => e === 0)).toBe(true);
    expect(Array.from(tree.rates).every((e) => e === 0)).toBe(true);
    const fresh = p.createWorld().addTree(chain);
    fresh.world.step(1 / 60);
    world.step(1 / 60);
    expect(Array.from(tree.outputRotations)).toEqual(Array.from(fresh.outputRotations));
    expect(Array.from(tree.tailPositions)).toEqual(Array.from(fresh.tailPositions));
    expect(tree.isSettled()).toBe(true);
    world.dispose();
    fresh.world.dispose();
  });
});
