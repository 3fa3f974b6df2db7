// Unit tests (no browser) of how dropped files are paired: web/src/library.ts `planDrop`.
import { expect, test } from '@playwright/test';
import { planDrop, type DropPlan } from '../web/src/library';

const file = (name: string) => ({ name, text: '' });
const plan = (names: string[], latest?: number): DropPlan => {
  const result = planDrop(names.map(file), latest);
  if (typeof result === 'string') throw new Error(`expected a plan, got: ${result}`);
  return result;
};
const pairs = (p: DropPlan) => p.clips.map((c) => [c.file.name, c.skeleton]);

test('one ASF in the drop: every AMC uses it, in any order of files', () => {
  const p = plan(['16_15.amc', '16.asf', 'walk.AMC']);
  expect(p.skeletons.map((s) => s.name)).toEqual(['16.asf']);
  expect(pairs(p)).toEqual([
    ['16_15.amc', { batch: 0 }],
    ['walk.AMC', { batch: 0 }],
  ]);
});

test('several ASFs: an AMC pairs by name prefix, the longest prefix winning', () => {
  const p = plan(['02.asf', '16.asf', '16_a.asf', '02_01.amc', '16_a_03.amc', '16_15.amc', '16.amc']);
  expect(pairs(p)).toEqual([
    ['02_01.amc', { batch: 0 }],
    ['16_a_03.amc', { batch: 2 }],
    ['16_15.amc', { batch: 1 }],
    ['16.amc', { batch: 1 }],
  ]);
});

test('several ASFs and an AMC matching none: refused in words', () => {
  const result = planDrop([file('02.asf'), file('16.asf'), file('walk.amc')], undefined);
  expect(result).toContain('walk.amc');
  expect(result).toContain('02.asf, 16.asf');
});

test('an AMC alone uses the skeleton added last, or asks for its ASF', () => {
  expect(pairs(plan(['16_15.amc'], 7))).toEqual([['16_15.amc', { id: 7 }]]);
  expect(planDrop([file('16_15.amc')], undefined)).toBe(
    '16_15.amc: an .amc clip needs its skeleton. Drop the matching .asf file with it.',
  );
});

test('other files are ignored next to clips and refused on their own', () => {
  expect(plan(['16.asf', 'notes.txt']).ignored).toEqual(['notes.txt']);
  expect(planDrop([file('notes.txt')], 3)).toMatch(/^Nothing to add from notes\.txt/);
});

test('BVH files are a skeleton and a clip each, beside any ASF/AMC pairing', () => {
  const p = plan(['walk.bvh', '16.asf', '16_15.amc', 'RUN.BVH', 'notes.txt']);
  expect(p.bvh.map((f) => f.name)).toEqual(['walk.bvh', 'RUN.BVH']);
  expect(pairs(p)).toEqual([['16_15.amc', { batch: 0 }]]);
  expect(p.ignored).toEqual(['notes.txt']);
  // BVH alone needs no skeleton.
  expect(plan(['a.bvh'], undefined).bvh).toHaveLength(1);
});
