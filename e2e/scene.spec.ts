// Scenes (issue 14): a scene file planned by the page's core gives the motion the CLI's
// `walkreach scene` gives for the same file and clips, to the bit (their digests), and a file
// that is not one is refused in words. rust-core/src/scene/, rust-core/wasm/src/scene.rs.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { expect, openWithGraph, test } from './fixtures';

test.describe.configure({ timeout: 120_000 });

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const clipsDir = path.join(root, 'public/clips');

const SCENE = {
  format: 'walkreach scene',
  version: 1,
  tasks: [
    { walk: { path: [[0, 0], [0, 2.5], [1, 4]] } },
    { reach: { target: [1.8, 1.0, 7.5], hand: 'auto' } },
    { stand: { seconds: 1.5 } },
    { walk: { path: [[1.7, 7.6], [1.9, 9.0], [3.0, 10.5]] } },
  ],
};

/** The CLI (the release build the test command makes; built here if it is missing). */
function walkreach(args: string[]): string {
  const bin = path.join(root, 'target/release/walkreach');
  if (!fs.existsSync(bin)) execFileSync('cargo', ['build', '--release', '-p', 'walkreach'], { cwd: root, stdio: 'inherit' });
  return execFileSync(bin, args, { cwd: root, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}

test('a scene planned in the page is the CLI\'s motion to the bit', async ({ page }) => {
  await openWithGraph(page);
  const text = JSON.stringify(SCENE);
  const summary = await page.evaluate((t) => window.__walkreach!.planScene('s.walkreach.json', t), text);
  expect(summary.tasks.map((t) => t.kind)).toEqual(['walk', 'reach', 'stand', 'walk']);
  expect(summary.tasks[1]!.reach!.result).toBe('Reached');
  // The same clips in the page's order, the same scene, natively.
  const names = (await page.evaluate(() => window.__walkreach!.clips)).map((c) => c.name);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'walkreach-scene-'));
  const file = path.join(dir, 's.walkreach.json');
  fs.writeFileSync(file, text);
  const args = ['scene', file, '--asf', path.join(clipsDir, 'walker.asf')];
  for (const n of names) args.push('--amc', path.join(clipsDir, `${n}.amc`));
  const native = JSON.parse(walkreach([...args, '--json'])) as typeof summary;
  expect(summary.frames).toBe(native.frames);
  expect(summary.tasks.map((t) => [t.kind, t.from, t.to, t.edges])).toEqual(native.tasks.map((t) => [t.kind, t.from, t.to, t.edges]));
  expect(summary.motion_digest).toBe(native.motion_digest);
  console.log(`scene: ${summary.frames} frames, digest ${summary.motion_digest} in the page and natively`);
});

test('a file that is not a scene, or a newer one, is refused in words', async ({ page }) => {
  await openWithGraph(page);
  const refused = (name: string, text: string) =>
    page.evaluate(
      ([n, t]) => window.__walkreach!.planScene(n!, t!).then(() => 'planned', (e: unknown) => String(e instanceof Error ? e.message : e)),
      [name, text],
    );
  expect(await refused('p.json', '{"points": [[0, 0], [0, 2]]}')).toContain("p.json: not a walkreach scene");
  expect(await refused('n.walkreach.json', JSON.stringify({ ...SCENE, version: 9 }))).toContain('written by a newer walkreach (scene version 9)');
  // The page goes on: a good scene plans after them.
  expect((await page.evaluate((t) => window.__walkreach!.planScene('s.walkreach.json', t), JSON.stringify(SCENE))).tasks).toHaveLength(4);
});
