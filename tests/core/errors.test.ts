// Bad input: a PendulaError with a code and a message naming the field and value, and the world
// exactly as it was (compared with a twin world that never saw the bad call).
import { describe, expect, it } from 'vitest';
import { PendulaError, type Tree, type World } from '@pendula/core';
import { pendula, thrown } from './helpers.js';

function state(tree: Tree): number[] {
  return [tree.outputRotations, tree.tailPositions, tree.jointPositions, tree.errors, tree.rates].flatMap((v) => Array.from(v));
}

const joint = { parent: -1, tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.3 };

describe('bad input', () => {
  it('names the joint and field of a bad tree, and adds nothing', async () => {
    const p = await pendula();
    const world = p.createWorld();
    const heap = p.heapBytes();
    const cases: [unknown, string, RegExp][] = [
      [{ joints: [] }, 'OUT_OF_RANGE', /^joints must hold 1 to 1048576 joints, got 0$/],
      [{ joints: [joint, { ...joint, parent: 1 }] }, 'INVALID_STRUCTURE', /^joints\[1\]\.parent is 1: a joint cannot be its own parent/],
      [{ joints: [joint, { ...joint, parent: 2 }, { ...joint, parent: 0 }] }, 'INVALID_STRUCTURE', /^joints\[1\]\.parent is 2: parents must come before their children/],
      [{ joints: [joint, { ...joint, parent: 7 }] }, 'INVALID_STRUCTURE', /^joints\[1\]\.parent is 7, which is not a joint of this tree/],
      [{ joints: [{ ...joint, parent: -2 }] }, 'INVALID_STRUCTURE', /^joints\[0\]\.parent must be -1 \(a root\) or the index of an earlier joint, got -2$/],
      [{ joints: [{ ...joint, parent: 0.5 }] }, 'INVALID_ARGUMENT', /^joints\[0\]\.parent must be an integer/],
      // Integers past int32 are named as given, not wrapped (2^32 - 1 read as -1, 2^32 + 1 as 1).
      [{ joints: [{ ...joint, parent: 2 ** 32 - 1 }] }, 'INVALID_STRUCTURE', /^joints\[0\]\.parent is 4294967295, which is not a joint of this tree/],
      [{ joints: [joint, { ...joint, parent: 2 ** 32 }] }, 'INVALID_STRUCTURE', /^joints\[1\]\.parent is 4294967296, which is not a joint/],
      [{ joints: [joint, { ...joint, parent: 2 ** 32 + 1 }] }, 'INVALID_STRUCTURE', /^joints\[1\]\.parent is 4294967297, which is not a joint/],
      [{ joints: [{ ...joint, parent: -(2 ** 32) - 1 }] }, 'INVALID_STRUCTURE', /^joints\[0\]\.parent must be -1 \(a root\) or the index of an earlier joint, got -4294967297$/],
      [{ joints: [{ ...joint, parent: 2 ** 31 }] }, 'INVALID_STRUCTURE', /^joints\[0\]\.parent is 2147483648, which is not a joint/],
      [{ joints: [{ ...joint, parent: 1e21 }] }, 'INVALID_STRUCTURE', /^joints\[0\]\.parent is 1e\+21, which is not a joint/],
      [{ joints: [joint, { ...joint, parent: 0, tail: [0, 0, 0] }] }, 'OUT_OF_RANGE', /^joints\[1\]\.tail must have a length of at least 0\.000001 m, got 0$/],
      [{ joints: [{ ...joint, tail: [0, -1] }] }, 'INVALID_ARGUMENT', /^joints\[0\]\.tail must be an array of 3 numbers or an \{ x, y, z \} object \(a Vector3\), got \[0, -1\]$/],
      [{ joints: [{ ...joint, offset: [0, NaN, 0] }] }, 'INVALID_ARGUMENT', /^joints\[0\]\.offset\[1\] must be a finite number, got NaN$/],
      [{ joints: [{ ...joint, settlingTime: -1 }] }, 'OUT_OF_RANGE', /^joints\[0\]\.settlingTime must be in \[0\.001, 1000\] s, got -1$/],
      [{ joints: [{ ...joint, dampingRatio: 0 }] }, 'OUT_OF_RANGE', /^joints\[0\]\.dampingRatio must be in \[0\.001, 1000\], got 0$/],
      [{ joints: [{ ...joint, inertia: 2 }] }, 'OUT_OF_RANGE', /^joints\[0\]\.inertia must be in \[0, 1\], got 2$/],
      [{ joints: [{ ...joint, settlingTime: '1' }] }, 'INVALID_ARGUMENT', /^joints\[0\]\.settlingTime must be a number, got '1'$/],
      [{ joints: [{ ...joint, targetSpace: 'local' }] }, 'INVALID_ARGUMENT', /^joints\[0\]\.targetSpace must be 'world' or 'parent', got 'local'$/],
      [{ joints: [{ ...joint, dampingratio: 1 }] }, 'INVALID_ARGUMENT', /^joints\[0\] has an unknown field 'dampingratio' \(did you mean 'dampingRatio'\?\)$/],
      [{ joints: [joint], rootRotation: [0, 0, 0, 0] }, 'OUT_OF_RANGE', /^rootRotation must be a unit quaternion/],
      [{ joints: [joint], rootPosition: [2e6, 0, 0] }, 'OUT_OF_RANGE', /^rootPosition\[0\] must be within ±1000000 m, got 2000000$/],
    ];
    for (const [def, code, message] of cases) {
      const e = thrown(() => world.addTree(def as never));
      expect(e.code, e.message).toBe(code);
      expect(e.message).toMatch(message);
      expect(world.treeCount).toBe(0);
      expect(p.heapBytes()).toBe(heap);
    }
    world.dispose();
  });

  it('leaves the world as it was: the next step equals a twin world that never saw the bad calls', async () => {
    const p = await pendula();
    const make = (): [World, Tree] => {
      const world = p.createWorld();
      const tree = world.addTree({ joints: [joint] });
      tree.perturb(0, [0.1, 0, 0]);
      world.step(1 / 60);
      return [world, tree];
    };
    const [world, tree] = make();
    const [twin, twinTree] = make();
    const before = state(tree);
    for (const dt of [-1, NaN, Infinity]) {  // 0 and long dts are taken: gameloop.test.ts
      const e = thrown(() => world.step(dt));
      expect(e.field).toBe('dt');
      expect(e.message).toContain(`got ${dt}`);
    }
    expect(thrown(() => tree.perturb(1, [1, 0, 0])).message).toBe('joint 1 does not exist: this tree has 1 joint (0..0)');
    expect(thrown(() => tree.perturb(0, [0, NaN, 0])).message).toBe('displacement[1] (joint 0) must be a finite number, got NaN');
    expect(thrown(() => tree.perturb(0, [0, 0, -3e6])).code).toBe('OUT_OF_RANGE');
    expect(thrown(() => tree.perturb(0, [0, 0])).code).toBe('INVALID_ARGUMENT');
    const bad = thrown(() => tree.setJointParams(0, { settlingTime: 0.2, dampingRatio: NaN }));
    expect(bad.message).toBe('dampingRatio (joint 0) must be a finite number, got NaN');
    expect(tree.getJointParams(0).settlingTime).toBe(0.5);  // neither field was applied
    expect(thrown(() => tree.setRootTransform([0, 0, 0], [0, 0, 0, 2])).code).toBe('OUT_OF_RANGE');
    expect(thrown(() => p.createWorld({ integrator: 'rk4' as never })).message).toBe("integrator must be 'exact' or 'verlet', got 'rk4'");
    expect(thrown(() => p.createWorld({ tolerance: 0.9 })).message).toBe('tolerance must be in [0.0001, 0.5], got 0.9');
    expect(thrown(() => p.createWorld({ coupling: 'chain' as never })).message).toBe("coupling must be 'tree' or 'joint', got 'chain'");
    expect(thrown(() => p.gains(-1, 0.5)).message).toBe('settlingTime must be in [0.001, 1000] s, got -1');
    expect(state(tree)).toEqual(before);
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });

  it('makes use after dispose a clear error; dispose twice is harmless', async () => {
    const p = await pendula();
    const world = p.createWorld();
    const a = world.addTree({ joints: [joint] });
    const b = world.addTree({ joints: [joint] });
    a.dispose();
    a.dispose();
    expect(a.disposed).toBe(true);
    expect(world.treeCount).toBe(1);
    expect(thrown(() => a.errors).code).toBe('DISPOSED');
    expect(thrown(() => a.perturb(0, [1, 0, 0])).message).toBe('this tree was disposed; create a new one');
    world.dispose();
    world.dispose();
    expect(b.disposed).toBe(true);
    expect(thrown(() => b.localRotations).code).toBe('DISPOSED');
    expect(thrown(() => world.step(1 / 60)).message).toBe('this world was disposed; create a new one');
    expect(thrown(() => world.addTree({ joints: [joint] })).code).toBe('DISPOSED');
  });
});

describe('memory', () => {
  it('keeps views valid across memory growth and returns the heap to its baseline', async () => {
    const p = await pendula();
    const base = p.heapBytes();
    const world = p.createWorld();
    const tree = world.addTree({ joints: [joint] });
    tree.perturb(0, [0.1, 0, 0]);
    world.step(1 / 60);
    const before = state(tree);
    const buffer = p.memory.buffer;
    // Force growth: a few big trees (each joint holds ~400 bytes).
    const big = Array.from({ length: 8 }, () => world.addTree({ joints: Array.from({ length: 5000 }, (_, i) => ({ parent: i - 1, tail: [0, -0.1, 0] })) }));
    expect(p.memory.buffer).not.toBe(buffer);  // it did grow
    expect(state(tree)).toEqual(before);       // and the tree's views follow
    tree.localRotations.set([0, 0, 0, 1]);
    world.step(1 / 60);
    expect(tree.errors[0]).not.toBe(before[10]);
    for (const t of big) t.dispose();
    world.dispose();
    expect(p.heapBytes()).toBe(base);
  });

  it('cloth.poke is all or nothing: a refused poke pushes no chain', async () => {
    // Issue 16: poke([1, 1.25, 0], [1.2e6, 0, 0], 3) threw OUT_OF_RANGE after 9 of the 16 chains
    // already had a push pending (and named "joint 9", not the chain); a NaN point returned 0.
    const p = await pendula();
    const make = (): [World, ReturnType<World['addCloth']>] => {
      const world = p.createWorld();
      const cloth = world.addCloth({});
      world.step(1 / 60);
      return [world, cloth];
    };
    const [world, cloth] = make();
    const [twin, twinCloth] = make();
    const cases: [() => unknown, string, RegExp][] = [
      [() => cloth.poke([1, 1.25, 0], [1.2e6, 0, 0], 3), 'OUT_OF_RANGE', /^displacement\[0\] must be in \[-1000000, 1000000\] m, got 1200000$/],
      [() => cloth.poke([NaN, 1.25, 0], [0.1, 0, 0], 3), 'INVALID_ARGUMENT', /^point\[0\] must be a finite number of m, got NaN$/],
      [() => cloth.poke([0, 1.25, 0], [0.1, Infinity, 0], 3), 'INVALID_ARGUMENT', /^displacement\[1\] must be a finite number of m, got Infinity$/],
      [() => cloth.poke([0, 1.25, 0], [0.1, 0, 0], 3, 61), 'OUT_OF_RANGE', /^duration must be in \[0, 60\] s, got 61$/],
      [() => cloth.poke([0, 1.25, 0], [0.1, 0, 0], 3, NaN), 'INVALID_ARGUMENT', /^duration must be in \[0, 60\] s, got NaN$/],
    ];
    for (const [call, code, message] of cases) {
      const e = thrown(call);
      expect(e.code).toBe(code);
      expect(e.message).toMatch(message);
    }
    for (let k = 0; k < 30; k++) { world.step(1 / 60); twin.step(1 / 60); }
    expect(cloth.trees.flatMap(state)).toEqual(twinCloth.trees.flatMap(state));  // no chain was pushed
    expect(cloth.poke([0, 1.25, 0], [0.1, 0, 0], 3)).toBe(16);  // the control: a good one pushes all 16
    // What earlier pokes left never refuses a valid one part-way: pushes under way saturate at 1e6 m.
    expect(cloth.poke([0, 1.25, 0], [9e5, 0, 0], 30)).toBe(16);
    expect(cloth.poke([0, 1.25, 0], [9e5, 0, 0], 30)).toBe(16);  // was OUT_OF_RANGE after some chains
    world.dispose();
    twin.dispose();
  });

  it('numbers must be numbers, and a wrong type is a PendulaError naming the field, not a TypeError', async () => {
    // Issue 16: step('0.1' | true | [0.1] | { valueOf }) ran; ['0.1', 0, 0], [null, 0, 0] and
    // [true, 0, 0] passed perturb, setRootTransform and cloth.poke; perturb(0, v, null),
    // stats(null | 5 | 's'), windAcceleration(null | 5 | 'abc' | a frozen array) and step(1n | Symbol())
    // threw TypeErrors; windAcceleration(new Float32Array(1)) wrote one component.
    const p = await pendula();
    const make = (): [World, Tree, ReturnType<World['addCloth']>] => {
      const world = p.createWorld();
      const tree = world.addTree({ joints: [joint, { ...joint, parent: 0 }] });
      const cloth = world.addCloth({ columns: 4, rows: 4 });
      world.step(1 / 60);
      return [world, tree, cloth];
    };
    const [world, tree, cloth] = make();
    const [twin, twinTree] = make();
    const bad = (call: () => unknown, field: string) => {
      const e = thrown(call);
      expect(e).toBeInstanceOf(PendulaError);
      expect(e.code).toBe('INVALID_ARGUMENT');
      expect(e.field).toBe(field);
    };
    const asNumber = (v: unknown) => v as number;
    for (const dt of ['0.1', true, [0.1], { valueOf: () => 0.1 }, 1n, Symbol('dt'), null]) bad(() => world.step(asNumber(dt)), 'dt');
    for (const x of ['0.1', null, true, 1n, { valueOf: () => 0.1 }]) {
      bad(() => tree.perturb(1, [asNumber(x), 0, 0]), 'displacement[0]');
      bad(() => tree.setRootTransform([0, asNumber(x), 0], [0, 0, 0, 1]), 'position[1]');
      bad(() => tree.setRootTransform([0, 0, 0], [0, 0, asNumber(x), 1]), 'rotation[2]');
      bad(() => cloth.poke([asNumber(x), 0, 0], [0.1, 0, 0], 1), 'point[0]');
      bad(() => cloth.poke([0, 0, 0], [0, 0, asNumber(x)], 1), 'displacement[2]');
    }
    bad(() => world.addCloth(null as never), 'cloth');
    // null is not "absent": a wind seed, direction or gustiness of null was taken as the default.
    bad(() => world.setWind({ strength: 1, seed: null as never }), 'wind.seed');
    bad(() => world.setWind({ strength: 1, direction: null as never }), 'wind.direction');
    bad(() => world.setWind({ strength: 1, gustiness: null as never }), 'wind.gustiness');
    bad(() => cloth.poke([0, 0, 0], [0.1, 0, 0], Symbol('r') as never), 'radius');  // was a TypeError
    bad(() => cloth.poke([0, 0, 0], [0.1, 0, 0], '1' as never), 'radius');
    bad(() => tree.perturb(1, [0.1, 0, 0], null as never), 'options');
    bad(() => tree.perturb(1, [0.1, 0, 0], 5 as never), 'options');
    bad(() => tree.perturb(1, [0.1, 0, 0], { duration: 0.1, durration: 1 } as never), 'options.durration');
    for (const target of [null, 5, 's']) bad(() => world.stats(target as never), 'target');
    bad(() => world.stats(Object.freeze({ integratedJoints: 0, awakeTrees: 0, sleepingTrees: 0, substeps: 0, requestedSubsteps: 0, contacts: 0 })), 'target');
    for (const target of [null, 5, 'abc', Object.freeze([0, 0, 0]), new Float32Array(1), [0, 0]]) {
      bad(() => world.windAcceleration(target as never), 'target');
    }
    expect(Array.from(world.windAcceleration(new Float64Array(3)))).toEqual([0, 0, 0]);  // the control
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(tree)).toEqual(state(twinTree));
    world.dispose();
    twin.dispose();
  });
});
