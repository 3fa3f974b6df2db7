// Footskate cleanup as a student sees it: a planned walk's feet are held where they land (the
// panel says how much less they skate than the walk as the motion graph plays it), and the
// "Hold planted feet" switch shows the walk before and after. Assertions read
// `window.__walkreach.walk` (web/src/testing.ts).
import { CORNER, expect, openWithGraph, switchAndReplan, test, walkState } from './fixtures';

test.describe.configure({ timeout: 90_000 });

const walk = walkState;


test('the walk holds its planted feet; the switch shows it as the graph plays it', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate((p) => window.__walkreach!.drawPath(p), CORNER);
  await expect.poll(async () => (await walk(page))?.result?.frames ?? 0, { timeout: 30_000 }).toBeGreaterThan(0);
  const held = (await walk(page))!.result!;
  expect(held.cleanup).not.toBeNull();
  expect(held.skate!.contact_speed_cm_s).toBeLessThan(held.raw_skate!.contact_speed_cm_s);
  expect(held.skate!.sliding_share).toBeLessThan(held.raw_skate!.sliding_share);
  const feet = page.getByTestId('walk-feet');
  await expect(feet).toContainText(`${held.skate!.contact_speed_cm_s.toFixed(2)} cm/s`);
  await expect(feet).toContainText(`as the graph plays it: ${held.raw_skate!.contact_speed_cm_s.toFixed(2)} cm/s`);
  const heldPoses = await page.evaluate(() => window.__walkreach!.walk!.poseChecksum);

  // Off: the same walk (the search is the same), its feet as the graph plays them.
  const raw = await switchAndReplan(page, 'plant-feet', false);
  expect(raw.cleanup).toBeNull();
  expect(raw.edges).toEqual(held.edges);
  expect(raw.skate).toEqual(held.raw_skate);
  await expect(feet).not.toContainText('as the graph plays it');
  await expect(feet).toContainText(`${held.raw_skate!.contact_speed_cm_s.toFixed(2)} cm/s`);
  expect(await page.evaluate(() => window.__walkreach!.walk!.poseChecksum)).not.toEqual(heldPoses);

  // On again: held again, bit for bit.
  const again = await switchAndReplan(page, 'plant-feet', true);
  expect(again.cleanup).not.toBeNull();
  expect(again.skate).toEqual(held.skate);
  expect(await page.evaluate(() => window.__walkreach!.walk!.poseChecksum)).toEqual(heldPoses);
});
