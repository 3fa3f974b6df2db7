// The page works from the built files with no network beyond its own origin: every request
// it (or its worker) makes goes to the page's own host, and nothing fails to load.
import { test, expect, openPage } from './fixtures';

test('the page loads, plays and builds its graph using only its own origin', async ({ page, baseURL }) => {
  const origin = new URL(baseURL ?? 'http://127.0.0.1:4173').origin;
  const foreign: string[] = [];
  const failed: string[] = [];
  page.context().on('request', (r) => {
    const url = r.url();
    if (!url.startsWith(origin) && !url.startsWith('data:') && !url.startsWith('blob:')) foreign.push(url);
  });
  page.context().on('requestfailed', (r) => failed.push(`${r.url()}: ${r.failure()?.errorText ?? ''}`));
  page.context().on('response', (r) => {
    if (r.status() >= 400) failed.push(`${r.url()}: HTTP ${r.status()}`);
  });
  await openPage(page);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.clips.length)).toBeGreaterThan(5);
  // The wasm core and the default library came over the network from this origin only.
  expect(foreign, 'requests to other origins').toEqual([]);
  expect(failed, 'failed requests').toEqual([]);
});

test("the page's explanations link to the sections of the project's algorithm notes, served with it", async ({ page }) => {
  await openPage(page);
  const links = page.locator('a.notes-link');
  expect(await links.count()).toBeGreaterThanOrEqual(8);
  for (const href of await links.evaluateAll((as) => as.map((a) => (a as HTMLAnchorElement).href))) {
    const url = new URL(href);
    expect(url.pathname.endsWith('/algorithms.html')).toBe(true);
    const reply = await page.request.get(href);
    expect(reply.status()).toBe(200);
    // The section it names is there, with its heading.
    expect(await reply.text()).toMatch(new RegExp(`<h2 id="${url.hash.slice(1)}">`));
  }
});
