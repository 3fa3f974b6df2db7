/**
 * A scene in a link (issue 14 §2): the scene file's JSON, deflated (the browser's own
 * CompressionStream, raw DEFLATE, RFC 1951) and written base64url (RFC 4648 §5) into the URL's
 * fragment as `#scene=…`. A fragment never reaches the server, so a link carries the scene
 * whole and the page reads it on load. Only a scene on the default library fits: a scene with
 * the user's own clips embedded is saved as a file instead.
 */

/** The fragment's key. */
export const LINK_KEY = 'scene';
/** Longest link text this page writes (browsers and chat programs cut much longer URLs). */
export const MAX_LINK_CHARS = 64_000;
/** Largest scene text a link may inflate to: a hostile link cannot make the tab allocate more. */
export const MAX_LINK_SCENE_BYTES = 8 * 1024 * 1024;

/** A link that names a scene but cannot be read; the message says why, in words. */
export class LinkError extends Error {
  override name = 'LinkError';
}

async function pump(stream: ReadableStream<Uint8Array>, limit: number): Promise<Uint8Array> {
  const reader = stream.getReader();
  const parts: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.length;
    if (total > limit) {
      await reader.cancel();
      throw new LinkError(`the link's scene is larger than ${limit / (1024 * 1024)} MiB once inflated`);
    }
    parts.push(value);
  }
  const out = new Uint8Array(total);
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

function through(bytes: Uint8Array, transform: CompressionStream | DecompressionStream, limit: number): Promise<Uint8Array> {
  const source = new Blob([bytes as BlobPart]).stream();
  return pump(source.pipeThrough(transform as unknown as ReadableWritablePair<Uint8Array, Uint8Array>), limit);
}

function toBase64Url(bytes: Uint8Array): string {
  let binary = '';
  for (let i = 0; i < bytes.length; i += 0x8000) binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function fromBase64Url(text: string): Uint8Array {
  if (!/^[A-Za-z0-9_-]*$/.test(text)) throw new LinkError('the link\'s scene is not base64url text (it was cut or changed)');
  const b64 = text.replace(/-/g, '+').replace(/_/g, '/') + '='.repeat((4 - (text.length % 4)) % 4);
  const binary = atob(b64);
  const out = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) out[i] = binary.charCodeAt(i);
  return out;
}

/** The fragment (without '#') that carries `sceneText`. */
export async function encodeLink(sceneText: string): Promise<string> {
  const packed = await through(new TextEncoder().encode(sceneText), new CompressionStream('deflate-raw'), Infinity);
  return `${LINK_KEY}=${toBase64Url(packed)}`;
}

/** The scene text a fragment carries, null when it carries none; throws in words for a
 *  fragment that names a scene but is damaged. */
export async function decodeLink(fragment: string): Promise<string | null> {
  const params = new URLSearchParams(fragment.replace(/^#/, ''));
  const packed = params.get(LINK_KEY);
  if (packed === null) return null;
  if (packed.length > MAX_LINK_CHARS * 2) throw new LinkError(`the link is longer than ${MAX_LINK_CHARS * 2} characters`);
  let bytes: Uint8Array;
  try {
    bytes = await through(fromBase64Url(packed), new DecompressionStream('deflate-raw'), MAX_LINK_SCENE_BYTES);
  } catch (thrown) {
    if (thrown instanceof LinkError) throw thrown;
    const why = thrown instanceof Error ? thrown.message : String(thrown);
    throw new LinkError(`the link's scene could not be inflated (it was cut or changed): ${why}`);
  }
  try {
    return new TextDecoder('utf-8', { fatal: true }).decode(bytes);
  } catch {
    throw new LinkError('the link\'s scene is not UTF-8 text');
  }
}
