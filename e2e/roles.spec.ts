// The skeleton's roles (issue 12 §2) and BVH capture start to end (issue 12 §7): the roles
// panel lists what the planners use of the skeleton shown and colours it; a skeleton whose
// names say nothing gets its roles from the rest pose and a pick corrects one; walks planned on
// the default library, downloaded as BVH and dropped back as capture, build a graph at the
// first try, walk and reach, and download as BVH on their hierarchy. web/src/roles-panel.ts.
import fs from 'node:fs';
import path from 'node:path';
import type { Page } from '@playwright/test';
import { downloaded, dropFiles, expect, openPage, openWithGraph, test, walkState } from './fixtures';

test.describe.configure({ timeout: 120_000 });

const roles = (page: Page) => page.evaluate(() => window.__walkreach!.roles);
const graph = (page: Page) => page.evaluate(() => window.__walkreach!.graph);

/** The names of a role's joints on the skeleton shown. */
async function chainNames(page: Page, found: 'left_arm' | 'right_arm' | 'left_leg' | 'right_leg' | 'head') {
  const r = await roles(page);
  return r.report![found].joints.map((j) => r.joints[j]);
}

test('the roles panel lists the chains the planners use and colours the skeleton by role', async ({ page }) => {
  await openPage(page);
  await expect.poll(async () => (await roles(page)).report !== null).toBe(true);
  expect(await chainNames(page, 'left_arm')).toEqual([
    'lowerback', 'upperback', 'thorax', 'lclavicle', 'lhumerus', 'lradius', 'lwrist', 'lhand',
  ]);
  expect(await chainNames(page, 'right_leg')).toEqual(['rfemur', 'rtibia', 'rfoot', 'rtoes']);
  expect(await chainNames(page, 'head')).toEqual(['lowerneck', 'upperneck', 'head']);
  await page.locator('[data-testid="roles"] summary').click();
  await expect(page.getByTestId('role-left_wrist')).toContainText('lowerback → upperback → thorax → lclavicle');
  await expect(page.getByTestId('role-pick-left_wrist')).toHaveValue('');
  expect((await roles(page)).colouredBones).toBe(0);
  await page.getByTestId('roles-colour').check();
  // Every bone of the five limbs drawn in its role's colour (the spine's once).
  await expect.poll(async () => (await roles(page)).colouredBones).toBeGreaterThanOrEqual(20);
  await page.screenshot({ path: 'test-results/roles.png' });
  await page.getByTestId('roles-colour').uncheck();
  await expect.poll(async () => (await roles(page)).colouredBones).toBe(0);
});

/** The CMU-style BVH test file with every joint renamed j1, j2, … and `seconds` of a gait. */
function anonymousBvh(): { name: string; text: string } {
  const file = path.resolve(import.meta.dirname, '../rust-core/tests/data/bvh/cmu_style.bvh');
  let n = 0;
  const text = fs.readFileSync(file, 'utf8').replace(/^(\s*)(ROOT|JOINT) \S+/gm, (_, pad, kind) => `${pad}${kind} j${++n}`);
  return { name: 'anonymous.bvh', text };
}

test('a Mixamo skeleton is drawn with its left and right limbs told apart', async ({ page }) => {
  await openPage(page);
  const file = path.resolve(import.meta.dirname, '../rust-core/tests/data/bvh/mixamo_style.bvh');
  await dropFiles(page, [{ name: 'mixamo.bvh', text: fs.readFileSync(file, 'utf8') }]);
  await expect.poll(async () => (await roles(page)).joints.some((j) => j.startsWith('mixamorig:'))).toBe(true);
  const { sides } = await roles(page);
  // Arms (shoulder, arm, forearm, hand) and legs (up leg, leg, foot, toe base, toe end) a side.
  expect(sides.left).toBe(sides.right);
  expect(sides.left).toBeGreaterThanOrEqual(8);
});

test('a skeleton whose names say nothing gets its roles from the rest pose; a pick corrects one', async ({ page }) => {
  await openPage(page);
  const before = (await roles(page)).skeletonKey;
  await dropFiles(page, [anonymousBvh()]);
  // The dropped clip is shown: its skeleton's roles.
  await expect.poll(async () => (await roles(page)).skeletonKey).not.toBe(before);
  await expect.poll(async () => (await roles(page)).report !== null).toBe(true);
  const r = (await roles(page)).report!;
  for (const limb of ['left_arm', 'right_arm', 'left_leg', 'right_leg'] as const) {
    expect(r[limb].error, limb).toBeNull();
  }
  expect(r.left_arm.joints.length).toBe(7);
  expect(r.right_arm.key).not.toBe(r.left_arm.key);
  // The right wrist picked for the left arm: the left arm is found from it.
  await page.locator('[data-testid="roles"] summary').click();
  await page.getByTestId('role-pick-left_wrist').selectOption(String(r.right_arm.key));
  await expect.poll(async () => (await roles(page)).report!.left_arm.key).toBe(r.right_arm.key);
  expect((await roles(page)).report!.picked.left_wrist).toBe(r.right_arm.key);
  // Back to "find it": the rest pose's choice again.
  await page.getByTestId('role-pick-left_wrist').selectOption('');
  await expect.poll(async () => (await roles(page)).report!.left_arm.key).toBe(r.left_arm.key);
  // A thigh's end as the left wrist: no three spine bones above it, said in the row.
  await page.getByTestId('role-pick-left_wrist').selectOption(String(r.left_leg.joints[0]));
  await expect(page.getByTestId('role-left_wrist')).toContainText('three spine bones');
  // A joint the skeleton does not have is refused in words; the roles stay as they were.
  const kept = (await roles(page)).report!;
  await page.evaluate(() => window.__walkreach!.pickRole('right_ankle', 9999));
  const after = await roles(page);
  expect(after.error).toContain('not a bone');
  await expect(page.getByTestId('roles-message')).toContainText('not a bone');
  expect(after.report).toEqual(kept);
  expect(await page.evaluate(() => window.__walkreach!.errors)).toEqual([]);
});

/** Plans a walk along `points` on the graph shown and downloads it as BVH. */
async function walkAsBvh(page: Page, points: [number, number][], name: string) {
  await page.evaluate((p) => window.__walkreach!.drawPath(p, { smooth: true }), points);
  const w = (await walkState(page))!;
  expect(w.error).toBeNull();
  return { name, text: (await downloaded(page, 'walk-download-bvh')).text };
}

test('BVH capture start to end: dropped, a graph at the first try, walk and reach, downloaded as BVH', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  // Capture in CMU's BVH layout: three walks of the default library, written by the page.
  const capture = [
    await walkAsBvh(page, [[0, 0], [0, 4], [2, 7]], 'take_1.bvh'),
    await walkAsBvh(page, [[0, 0], [1, 3], [-1, 6]], 'take_2.bvh'),
    await walkAsBvh(page, [[0, 0], [-2, 3], [-2, 6]], 'take_3.bvh'),
  ];
  await page.getByTestId('walk-toggle').click();
  const builds = (await graph(page))!.builds;
  await dropFiles(page, capture);
  await expect.poll(async () => (await graph(page))!.builds, { timeout: 60_000 }).toBeGreaterThan(builds);
  await expect.poll(async () => (await graph(page))!.building).toBe(false);
  const g = (await graph(page))!;
  expect(g.error).toBeNull();
  expect(g.clipNames).toEqual(['take_1', 'take_2', 'take_3']);
  expect(g.stats!.nodes_after).toBeGreaterThan(0);
  // The roles of the BVH skeleton, by its joint names.
  expect(await chainNames(page, 'left_arm')).toEqual([
    'Spine', 'Spine1', 'LeftShoulder', 'LeftArm', 'LeftForeArm', 'LeftHand', 'LeftFingerBase', 'LeftHandIndex1',
  ]);
  // Walk and reach on it, along a drawn path: the hand ends on the target.
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 3]]));
  await page.evaluate(() => window.__walkreach!.reachFor([0.4, 1.0, 3.4]));
  const r = (await page.evaluate(() => window.__walkreach!.reach))!;
  expect(r.result?.result, r.result?.message).toBe('Reached');
  expect(r.handErrorMm!).toBeLessThan(10);
  // Downloaded as BVH on the capture's hierarchy, every frame of the motion.
  const w = (await walkState(page))!;
  await expect(page.getByTestId('walk-download')).toHaveText('Download walk.bvh');
  await expect(page.getByTestId('walk-download-bvh')).toBeHidden();
  const { text } = await downloaded(page, 'walk-download');
  const hierarchy = (t: string) => t.slice(0, t.indexOf('MOTION'));
  expect(hierarchy(text)).toEqual(hierarchy(capture[0]!.text));
  expect(text).toContain(`Frames: ${w.result!.motion_frames}`);
  await page.screenshot({ path: 'test-results/bvh-reach.png' });
  expect(await page.evaluate(() => window.__walkreach!.errors)).toEqual([]);
});
