/** Small helpers the page's modules (and the worker, for `messageOf`) share. */

/** The element with this id; a page without it is a build error worth saying so. */
export function byId<T extends HTMLElement>(id: string): T {
  const element = document.getElementById(id);
  if (!element) throw new Error(`walkreach: the page has no #${id}`);
  return element as T;
}

/** The words of whatever was thrown. */
export function messageOf(thrown: unknown): string {
  return thrown instanceof Error ? thrown.message : String(thrown);
}
