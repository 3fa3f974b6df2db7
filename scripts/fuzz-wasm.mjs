#!/usr/bin/env node
// The wasm entry points' fuzz run (issue 14 §3): seeded, structure-aware mutations of the calls
// the page makes, sent through the real wasm build (web/src/wasm/pkg/, `bash scripts/build-wasm.sh`)
// to every #[wasm_bindgen] function and method: the library (skeletons, clips, BVH, roles), the
// graph build and its views (threshold, pair, distance cell, transition), walks (plain and
// walk-and-reach) and their export, the search trace, scenes, the pool's job and worker classes,
// and the IK arm. Each answer is checked: it returns (JSON that parses; float arrays finite where
// the API says so), or it throws an `Error` with a message of 1 to 1,200 characters. A trap (a
// Rust panic: WebAssembly.RuntimeError, its message from take_panic_message()), a throw of
// anything else, or a call that runs past --hang-s is a finding. Plain Node (20+), no packages.
//
//   node scripts/fuzz-wasm.mjs [--seed 1] [--inputs 2000] [--target NAME[,NAME…]|all] [--from 0]
//       [--inputs-for library=300000,graph=…] [--jobs 1] [--skip-known] [--hang-s 20]
//       [--slow-ms 0] [--quiet]          (FUZZ_WASM_TRACE=1: every call on stderr;
//                                          FUZZ_WASM_JSON=FILE: the results as JSON)
//
// Targets: library, graph, walk, trace, scene, pool, ik. --inputs is per target (--inputs-for
// sets it for some); --jobs runs that many targets at once (worker threads). Inputs run in
// episodes of 32 on one library (calls may depend on what the episode did before), so a finding
// is replayed by running its episode: the report prints the command. --skip-known leaves out the
// inputs of the open findings listed in KNOWN below. Exit status 1 on any finding.

import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { Worker, isMainThread, parentPort, workerData } from 'node:worker_threads';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const PKG = path.join(ROOT, 'web/src/wasm/pkg');
const EPISODE = 32;
const MAX_MESSAGE = 1200;
/** --skip-known: leave out the inputs of open findings listed here (none now: the five found
 *  on 2026-12-25 — long arguments echoed into messages, a transition's context wrapping in
 *  wasm32, a distance batch's and a search graph's or wave's bytes unchecked, a bench's endless
 *  min_us — are fixed, and their inputs run in every run). A new finding that cannot be fixed
 *  at once goes here with a guard on its inputs, so CI fails on other new ones. */
const KNOWN = {};
let SKIP_KNOWN = false;
/** FUZZ_WASM_TRACE=1: every call, its time and what it threw, on stderr (for replays). */
const TRACE = !!process.env.FUZZ_WASM_TRACE;
const TARGETS = ['library', 'graph', 'walk', 'trace', 'scene', 'pool', 'ik'];

// ---------------------------------------------------------------- the PRNG (mulberry32 mixed)

function hash32(...xs) {
  let h = 0x811c9dc5;
  for (const x of xs) {
    h = Math.imul(h ^ (x >>> 0), 0x01000193);
    h ^= h >>> 15;
    h = Math.imul(h, 0x2c1b3c6d);
    h ^= h >>> 12;
  }
  return h >>> 0;
}

class Rng {
  constructor(seed) {
    this.s = seed >>> 0;
  }
  u32() {
    let t = (this.s = (this.s + 0x6d2b79f5) >>> 0);
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return (t ^ (t >>> 14)) >>> 0;
  }
  int(n) {
    return n <= 0 ? 0 : this.u32() % n;
  }
  range(a, b) {
    return a + this.int(b - a + 1);
  }
  chance(p) {
    return this.u32() / 4294967296 < p;
  }
  pick(a) {
    return a[this.int(a.length)];
  }
  float(a, b) {
    return a + (b - a) * (this.u32() / 4294967296);
  }
}

// ---------------------------------------------------------------- seeds: real files and calls

function readText(p) {
  try {
    return fs.readFileSync(p, 'utf8');
  } catch {
    return '';
  }
}

/** The header and the first `n` frames of an AMC (as rust-core/fuzz/harness.rs cuts them). */
function firstFrames(text, n) {
  const out = [];
  let seen = 0;
  for (const l of text.split('\n')) {
    const t = l.trim();
    if (t && /^\d+$/.test(t) && ++seen > n) break;
    out.push(l);
  }
  return out.join('\n') + '\n';
}

/** The first `n` frames of a BVH, its `Frames:` line set to match. */
function firstBvhFrames(text, n) {
  const at = text.indexOf('Frame Time');
  if (at < 0) return text;
  const nl = text.indexOf('\n', at);
  const end = nl < 0 ? text.length : nl + 1;
  const rows = text.slice(end).split('\n').filter((l) => l.trim()).slice(0, n);
  const head = text.slice(0, end).replace(/Frames:[^\n]*/, `Frames: ${rows.length}`);
  return head + rows.join('\n') + '\n';
}

function loadSeeds() {
  const clips = path.join(ROOT, 'public/clips');
  const hostile = path.join(ROOT, 'rust-core/tests/data/hostile');
  const bvhDir = path.join(ROOT, 'rust-core/tests/data/bvh');
  const list = (d, ext) => (fs.existsSync(d) ? fs.readdirSync(d).filter((f) => f.endsWith(ext)).sort() : []);
  const asfMain = readText(path.join(clips, 'walker.asf'));
  const amcNames = list(clips, '.amc');
  const amcFull = Object.fromEntries(amcNames.map((f) => [f, readText(path.join(clips, f))]));
  const seeds = {
    asfMain,
    tinyAsf: readText(path.join(hostile, 'units_before_root.asf')),
    asf: [asfMain, ...list(hostile, '.asf').map((f) => readText(path.join(hostile, f)))],
    // (text, which skeleton: 0 walker, 1 the tiny hostile one)
    amc: [
      ...amcNames.map((f) => [firstFrames(amcFull[f], 3), 0]),
      ...list(hostile, '.amc').map((f) => [readText(path.join(hostile, f)), 1]),
    ],
    amcNames,
    // The graph's clips: 2 s each at 120 fps (a build of three takes a few ms).
    graphClips: ['walk_normal.amc', 'idle.amc', 'turn_left_90.amc']
      .filter((f) => amcFull[f])
      .map((f) => [f, firstFrames(amcFull[f], 240)]),
    bvh: list(bvhDir, '.bvh').map((f) => [f, firstBvhFrames(readText(path.join(bvhDir, f)), 3)]),
  };
  if (!seeds.asfMain || seeds.graphClips.length < 2) throw new Error('public/clips is missing the walker and its clips');
  return seeds;
}

// Values that break argument checks.
const NUM_HOSTILE = [
  0, -0, 1, -1, 2, 3, 7, 0.5, -0.5, 2 ** 31 - 1, 2 ** 31, 2 ** 32 - 1, 2 ** 32, 2 ** 53, -(2 ** 53), 1e308, -1e308,
  5e-324, 1e-300, NaN, Infinity, -Infinity, 1e6, 65535, 4096, 1024,
];
// Raw JSON number tokens (some not JSON at all).
const JSON_NUMS = [
  '0', '-0', '-1', '1e308', '-1e308', '1e999', '-1e999', '5e-324', 'NaN', 'Infinity', '-Infinity', '4294967295',
  '4294967296', '9007199254740993', '18446744073709551616', '1e-320', '99999999999999999999999', '0.000001', '1.5',
  '1e6', '"5"', '""', 'null', 'true', '[]', '{}', '[1,2]',
];
const WORDS = [':root', ':bonedata', 'begin', 'end', 'dof', 'limits', '(-inf', 'inf)', 'HIERARCHY', 'ROOT', 'JOINT',
  'End Site', '{', '}', 'OFFSET', 'CHANNELS', 'MOTION', 'Frames:', 'Frame Time:', '"tasks"', '"walk"', '"reach"',
  '[', ']', ',', 'null', 'true', '\ufeff', '\0', '"version": 99'];
const RAW = Symbol('raw');
const raw = (text) => ({ [RAW]: text });

/** JSON text of `v`, where `raw(...)` values are written as given (NaN, 1e999, -0, …). */
function toJson(v) {
  if (v && typeof v === 'object' && RAW in v) return v[RAW];
  if (Array.isArray(v)) return '[' + v.map(toJson).join(',') + ']';
  if (v && typeof v === 'object') return '{' + Object.entries(v).map(([k, x]) => JSON.stringify(k) + ':' + toJson(x)).join(',') + '}';
  if (typeof v === 'number' && !Number.isFinite(v)) return String(v);
  if (Object.is(v, -0)) return '-0';
  return JSON.stringify(v);
}

const BIG = 'x'.repeat(1 << 20);

/** A hostile JSON value. */
function hostileValue(r) {
  switch (r.int(9)) {
    case 0: return raw(r.pick(JSON_NUMS));
    case 1: return r.pick(NUM_HOSTILE.filter(Number.isFinite));
    case 2: return r.pick(['', 'left', 'auto', 'right', 'cm', 'coherent', 'x'.repeat(r.range(1, 300))]);
    case 3: return r.chance(0.02) ? BIG : 'abc';
    case 4: return null;
    case 5: return r.chance(0.5);
    case 6: return Array.from({ length: r.pick([0, 1, 2, 3, 4, 31, 32, 1000]) }, () => r.pick([0, 1, -1, 1e308, 0.5]));
    case 7: return {};
    default: return raw(r.pick(['NaN', '1e999', '-0']));
  }
}

/** A valid JSON object mutated 0–4 times: fields dropped, added, retyped, set to limits; or its text
 *  mutated as a file. */
function mutateJson(r, obj, extraKeys = []) {
  const v = structuredClone(obj);
  const n = r.chance(0.15) ? 0 : r.range(1, 4);
  const walk = (o, depth) => {
    const keys = Object.keys(o);
    const op = r.int(6);
    if (op === 0 && keys.length) delete o[r.pick(keys)];
    else if (op === 1) o[r.chance(0.5) && extraKeys.length ? r.pick(extraKeys) : r.pick(['unknown', 'x', '', '__proto__x'])] = hostileValue(r);
    else if (keys.length) {
      const k = r.pick(keys);
      const x = o[k];
      if (x && typeof x === 'object' && !(RAW in x) && depth < 3 && r.chance(0.6)) walk(x, depth + 1);
      else o[k] = hostileValue(r);
    }
  };
  for (let i = 0; i < n; i++) walk(v, 0);
  let text = toJson(v);
  if (r.chance(0.08)) text = mutateText(r, text, '', r.range(1, 8), true);
  if (r.chance(0.01)) text = r.pick(['', 'null', '[]', '"x"', '{', '{"a":1}{', '1e999']);
  return text;
}

/** The native harness's text mutations: bytes flipped, inserted, deleted; number tokens swapped for
 *  limits; format words put anywhere; lines duplicated, deleted, swapped; truncation; splices. */
function mutateText(r, text, other, rounds = r.range(1, 8), bigToken = true) {
  let t = text;
  const numbers = JSON_NUMS.concat(['nan', 'inf', '-inf', '9223372036854775807', '1,5', '--1', '.', 'e5', '0x10']);
  for (let m = 0; m < rounds; m++) {
    const len = t.length;
    const k = r.int(len + 1);
    switch (r.int(12)) {
      case 0:
        if (len) t = t.slice(0, k) + String.fromCharCode(t.charCodeAt(Math.min(k, len - 1)) ^ (1 << r.int(8))) + t.slice(k + 1);
        break;
      case 1:
        t = t.slice(0, k) + String.fromCharCode(r.int(256)) + t.slice(k);
        break;
      case 2:
        t = t.slice(0, k) + t.slice(k + r.range(1, 16));
        break;
      case 3: case 4: case 5: {
        const re = /(^|\s|[[,:])(-?\d[\w.+-]*)/g;
        const hits = [...t.matchAll(re)];
        if (hits.length) {
          const h = r.pick(hits);
          const at = h.index + h[1].length;
          t = t.slice(0, at) + r.pick(numbers) + t.slice(at + h[2].length);
        }
        break;
      }
      case 6:
        t = t.slice(0, k) + ' ' + r.pick(WORDS) + ' ' + t.slice(k);
        break;
      case 7: case 8: case 9: {
        const lines = t.split('\n');
        if (lines.length > 1) {
          const i = r.int(lines.length);
          const j = r.int(lines.length);
          const op = r.int(3);
          if (op === 0) {
            const copies = r.chance(0.1) ? 200 : 1;
            for (let c = 0; c < copies; c++) lines.splice(j, 0, lines[i]);
          } else if (op === 1) lines.splice(i, 1);
          else [lines[i], lines[j]] = [lines[j], lines[i]];
          t = lines.join('\n');
        }
        break;
      }
      case 10:
        t = t.slice(0, k);
        break;
      default:
        if (other) {
          const a = r.int(other.length);
          const b = Math.min(other.length, a + r.int(4096));
          t = t.slice(0, k) + other.slice(a, b) + t.slice(k);
        }
    }
    if (t.length > 4 << 20) t = t.slice(0, 4 << 20);
  }
  if (bigToken && r.chance(0.01)) t = t.slice(0, k0(r, t)) + 'a'.repeat(1 << 20) + t.slice(k0(r, t)); // a megabyte token
  return t;
}
const k0 = (r, t) => r.int(t.length + 1);

/** A number argument: a valid one now and then, else a limit. */
function num(r, valid) {
  return r.chance(0.5) ? r.pick(valid) : r.pick(NUM_HOSTILE);
}

/** An index: mostly valid or just past the end, else a limit. */
function idx(r, n) {
  const c = r.int(10);
  if (c < 5) return r.int(Math.max(1, n));
  if (c < 7) return n + r.int(3);
  return r.pick(NUM_HOSTILE);
}

/** A file name: ordinary, empty, odd, or long. */
function name(r, base) {
  if (r.chance(0.8)) return base;
  return r.pick(['', ' ', '../../etc/passwd', 'a\u0000b', '\ud800', 'é.asf', 'x'.repeat(r.pick([300, 70000]))]);
}

/** Floor points (x, z pairs) from a valid path, mutated: NaN, inf, huge, odd length, empty,
 *  repeated points, many points. */
function points(r, valid) {
  let p = [...valid];
  if (r.chance(0.2)) return Float64Array.from(p);
  const n = r.range(1, 3);
  for (let m = 0; m < n; m++) {
    switch (r.int(9)) {
      case 0: if (p.length) p[r.int(p.length)] = r.pick([NaN, Infinity, -Infinity, 1e308, -1e308, 5e-324, -0, 1e6, 1e4]); break;
      case 1: p.pop(); break;
      case 2: p = []; break;
      case 3: p = p.slice(0, 2); break;
      case 4: p.push(p[p.length - 2] ?? 0, p[p.length - 1] ?? 0); break;
      case 5: { // many points along a short path
        const k = r.pick([100, 1000, 100001]);
        p = Array.from({ length: 2 * k }, (_, i) => (i % 2 ? (i >> 1) * (1.5 / k) : 0));
        break;
      }
      case 6: p = p.map((x) => x * r.pick([1e-9, 0, 10, 100, -1])); break;
      case 7: p.push(r.float(-3, 3), r.float(-3, 3)); break;
      default: p = p.map((x) => x + r.float(-0.5, 0.5));
    }
  }
  return Float64Array.from(p);
}

/** A byte buffer from valid bytes, mutated (flips, cuts, growth, random). */
function bytes(r, valid) {
  if (!valid || r.chance(0.05)) return Uint8Array.from({ length: r.int(64) }, () => r.int(256));
  const b = Array.from(valid);
  const n = r.range(1, 4);
  for (let m = 0; m < n; m++) {
    const k = r.int(b.length + 1);
    switch (r.int(7)) {
      case 0: if (b.length) b[Math.min(k, b.length - 1)] ^= 1 << r.int(8); break;
      case 1: b.length = k; break;
      case 2: b.splice(k, 0, ...Array.from({ length: r.range(1, 8) }, () => r.int(256))); break;
      case 3: if (b.length) b[Math.min(k, b.length - 1)] = r.pick([0, 0xff, 0x7f, 0x80]); break;
      case 4: b.splice(k, r.range(1, 16)); break;
      case 5: for (let i = 0; i < 5 && b.length; i++) b[r.int(b.length)] = 0xff; break;
      default: b.splice(k, 0, 0xff, 0xff, 0xff, 0xff, 0x0f); // a varint near u32::MAX
    }
  }
  return Uint8Array.from(b);
}

// ---------------------------------------------------------------- the wasm instance

const GLUE = fs.readFileSync(path.join(PKG, 'walkreach_wasm.js'), 'utf8');
const GLUE_NAMES = [...GLUE.matchAll(/^export (?:class|function) (\w+)/gm)].map((m) => m[1]);
/** The glue as a function, so that each call makes a fresh copy of its module state (the glue's
 *  `initSync` keeps one instance per module; a panicked instance cannot be used again). */
const makeGlue = new Function(
  GLUE.replace(/import\.meta\.url/g, "'file:///walkreach_wasm.js'")
    .replace(/^export (class|function) /gm, '$1 ')
    .replace(/^export \{[^}]*\};?\s*$/m, '') +
    `\nreturn { initSync, memoryBytes: () => wasm.memory.buffer.byteLength, ${GLUE_NAMES.join(', ')} };`,
);
let MODULE;

function instance() {
  MODULE ??= new WebAssembly.Module(fs.readFileSync(path.join(PKG, 'walkreach_wasm_bg.wasm')));
  const w = makeGlue();
  w.initSync({ module: MODULE });
  w.install_panic_hook();
  return w;
}

// ---------------------------------------------------------------- checks

class Panic extends Error {}
class Finding extends Error {}

/** Float array checks: 'finite' (every value), 'nan-ok' (NaN marks no value; no ±inf), or none. */
function checkValue(callName, v, floats) {
  if (typeof v === 'string' && floats === 'json') {
    try {
      JSON.parse(v);
    } catch (e) {
      throw new Finding(`${callName} returned text that is not JSON: ${String(e.message).slice(0, 200)}`);
    }
  }
  if (typeof v === 'number' && !Number.isFinite(v) && floats === 'finite') throw new Finding(`${callName} returned ${v}`);
  if (v instanceof Float32Array || v instanceof Float64Array) {
    if (floats === 'finite' || floats === 'nan-ok' || floats === 'not-nan') {
      for (let i = 0; i < v.length; i++) {
        const x = v[i];
        if (floats === 'not-nan' ? Number.isNaN(x) : !Number.isFinite(x) && !(floats === 'nan-ok' && Number.isNaN(x))) {
          throw new Finding(`${callName} returned ${x} at ${i} of ${v.length}`);
        }
      }
    }
  }
  return v;
}

/** Runs one call and sorts what happens: a value (checked), a thrown Error in words (undefined
 *  is returned), or a finding. */
function call(ctx, callName, body, floats = 'json') {
  ctx.calls++;
  if (TRACE) fs.writeSync(2, `input ${ctx.input}: ${callName} …\n`);
  const t0 = performance.now();
  let v;
  try {
    v = body();
  } catch (thrown) {
    const ms = performance.now() - t0;
    ctx.note(callName, ms);
    if (TRACE) fs.writeSync(2, `input ${ctx.input}: ${callName} threw in ${ms.toFixed(1)} ms: ${String(thrown?.message ?? thrown).slice(0, 300)}\n`);
    if (thrown instanceof WebAssembly.RuntimeError) {
      let panic;
      try {
        panic = ctx.w.take_panic_message();
      } catch {
        panic = undefined;
      }
      throw new Panic(`${callName}: trap (${thrown.message}); panic: ${panic ?? '(no message)'}`);
    }
    if (thrown instanceof Finding || thrown instanceof Panic) throw thrown;
    if (!(thrown instanceof Error)) throw new Finding(`${callName} threw a ${typeof thrown}, not an Error: ${String(thrown).slice(0, 200)}`);
    const m = thrown.message;
    if (typeof m !== 'string' || m.length === 0) throw new Finding(`${callName} threw an Error with an empty message`);
    if (m.length > MAX_MESSAGE) throw new Finding(`${callName} threw a ${m.length}-character message: ${m.slice(0, 200)}…`);
    if (/RuntimeError|unreachable executed|memory access out of bounds/.test(m)) throw new Finding(`${callName}: ${m.slice(0, 300)}`);
    ctx.errors++;
    return undefined;
  }
  ctx.note(callName, performance.now() - t0);
  if (TRACE) fs.writeSync(2, `input ${ctx.input}: ${callName} returned in ${(performance.now() - t0).toFixed(1)} ms\n`);
  ctx.ok++;
  return checkValue(callName, v, floats);
}

// ---------------------------------------------------------------- the episode's library

const GRAPH_OPTIONS = [
  { auto_threshold: true },
  { fps: 30, window: 10, threshold_cm: 5, auto_threshold: true },
  { fps: 30, threshold_cm: 20 },
  { fps: 20, window: 6, threshold_cm: 15, weights: null, auto_threshold: true },
];
const GRAPH_KEYS = ['fps', 'window', 'threshold_cm', 'weights', 'auto_threshold', 'min_jump_s', 'naive'];
const PATHS = [[0, 0, 0, 1.5], [0, 0, 0.3, 0.8, 0.6, 1.6], [0, 0, -0.5, 1.2]];
const WALK_OPTIONS = [
  { max_expansions: 2000 },
  { horizon_s: 1, commit_s: 0.5, max_expansions: 1500, max_ms: 2000 },
  { max_expansions: 3000, plant_feet: false, arrive: false, tolerance_cm: 1, task_cap: 500 },
  { max_expansions: 2000, exact: true, horizon_s: 0.8, min_speed: 0.5 },
  { max_expansions: 3000, reach: { target: [0.3, 1.0, 2.0], hand: 'auto' } },
  { max_expansions: 3000, reach: { target: [-0.2, 1.2, 1.8], hand: 'left', give_back: true } },
];
const WALK_KEYS = ['horizon_s', 'commit_s', 'max_expansions', 'max_ms', 'min_speed', 'exact', 'tolerance_cm',
  'task_cap', 'plant_feet', 'arrive', 'reach', 'workers', 'trace_walks'];

/** The library an episode works on: the walker, its three short clips, a graph of them. */
function baseLibrary(ctx, seeds) {
  const lib = new ctx.w.Library();
  const s = lib.add_skeleton('walker.asf', seeds.asfMain);
  const clips = seeds.graphClips.map(([f, t]) => lib.add_clip(s, f, t, 120));
  const st = { lib, skeleton: s, clips, skeletons: 1, built: false, graphClips: 0, transitions: 0, walked: false, frames: 0 };
  return st;
}

function ensureGraph(ctx, st, r, options = GRAPH_OPTIONS[0]) {
  if (st.built) return;
  const json = call(ctx, 'build_graph', () => st.lib.build_graph(Uint32Array.from(st.clips), JSON.stringify(options), undefined));
  noteGraph(st, json);
}

function noteGraph(st, json) {
  if (json === undefined) return;
  const g = JSON.parse(json);
  st.built = true;
  st.graphClips = g.clips.length;
  st.frames = g.frames;
  st.transitions = g.stats?.transitions_after ?? 0;
  st.hasGraph = !g.error;
  st.window = g.params.window;
}

function ensureWalk(ctx, st, r) {
  ensureGraph(ctx, st, r);
  if (st.walked) return;
  if (call(ctx, 'plan_walk', () => st.lib.plan_walk(Float64Array.from(PATHS[0]), JSON.stringify(WALK_OPTIONS[0]), undefined)) !== undefined) {
    st.walked = true;
  }
}

const progressFns = [undefined, () => {}, () => { throw new Error('progress callback threw'); }, () => 42];

// ---------------------------------------------------------------- targets: one input each

const INPUT = {
  library(ctx, st, r, seeds) {
    const lib = st.lib;
    const n = r.range(1, 3);
    for (let k = 0; k < n; k++) {
      switch (r.int(13)) {
        case 0: {
          const [t] = [r.pick(seeds.asf)];
          const id = call(ctx, 'add_skeleton', () => lib.add_skeleton(name(r, 'f.asf'), mutateText(r, t, r.pick(seeds.asf))));
          if (id !== undefined) st.skeletons = Math.max(st.skeletons, id + 1);
          break;
        }
        case 1: case 2: {
          const [t, which] = r.pick(seeds.amc);
          if (which === 1 && st.tiny === undefined) st.tiny = call(ctx, 'add_skeleton', () => lib.add_skeleton('tiny.asf', seeds.tinyAsf));
          const sk = r.chance(0.8) ? (which === 1 ? st.tiny ?? 0 : st.skeleton) : idx(r, st.skeletons);
          const text = r.chance(0.1) ? t : mutateText(r, t, r.pick(seeds.amc)[0]);
          call(ctx, 'add_clip', () => lib.add_clip(sk, name(r, 'f.amc'), text, r.chance(0.6) ? 120 : num(r, [30, 60, 120, 1, 1000])));
          break;
        }
        case 3: case 4: {
          if (!seeds.bvh.length) break;
          const [f, t] = r.pick(seeds.bvh);
          const units = r.chance(0.5) ? undefined : r.pick(['cm', 'm', 'in', 'cmu', '', 'CM', 'meters', 'x'.repeat(2000), '\u0000']);
          const text = r.chance(0.1) ? t : mutateText(r, t, r.pick(seeds.bvh)[1]);
          const reply = call(ctx, 'add_bvh', () => lib.add_bvh(name(r, f), text, units));
          if (reply !== undefined) st.skeletons = Math.max(st.skeletons, JSON.parse(reply).skeleton + 1);
          break;
        }
        case 5: call(ctx, 'remove_clip', () => lib.remove_clip(idx(r, st.clips.length + 4))); break;
        case 6: call(ctx, 'remove_skeleton', () => lib.remove_skeleton(idx(r, st.skeletons))); break;
        case 7: call(ctx, 'skeleton_info', () => lib.skeleton_info(idx(r, st.skeletons))); break;
        case 8: {
          const c = idx(r, st.clips.length + 4);
          call(ctx, 'clip_info', () => lib.clip_info(c));
          call(ctx, 'clip_pose_buffer', () => lib.clip_pose_buffer(c), 'finite');
          call(ctx, 'clip_footprints', () => lib.clip_footprints(c));
          break;
        }
        case 9: call(ctx, 'skeleton_roles', () => lib.skeleton_roles(idx(r, st.skeletons))); break;
        case 10: case 11: {
          const valid = { left_wrist: null, right_wrist: null, left_ankle: null, right_ankle: null, head_top: null };
          if (r.chance(0.5)) for (const k2 of Object.keys(valid)) if (r.chance(0.5)) valid[k2] = r.int(32);
          const json = mutateJson(r, valid, Object.keys(valid));
          call(ctx, 'set_skeleton_roles', () => lib.set_skeleton_roles(r.chance(0.8) ? st.skeleton : idx(r, st.skeletons), json));
          break;
        }
        default:
          call(ctx, 'census', () => lib.census());
          call(ctx, 'core_version', () => ctx.w.core_version(), null);
      }
    }
  },

  graph(ctx, st, r) {
    const lib = st.lib;
    const op = r.int(10);
    if (op < 3 || !st.built) {
      // A build: the clip list and the options mutated (fps and window kept to sizes that build in
      // milliseconds; the page's own limits refuse the rest, checked once in a while).
      let ids = [...st.clips];
      if (r.chance(0.3)) ids = r.pick([[], [st.clips[0]], [st.clips[0], st.clips[0]], [...ids, 99], [2 ** 32 - 1], ids.slice().reverse()]);
      let opts = r.pick(GRAPH_OPTIONS);
      let json = mutateJson(r, opts, GRAPH_KEYS);
      const parsed = safeParse(json);
      if (parsed && typeof parsed === 'object') {
        const fps = typeof parsed.fps === 'number' ? parsed.fps : 30;
        const win = typeof parsed.window === 'number' ? parsed.window : fps / 3;
        // A build costs about (frames at fps)² × window: keep it under a second.
        if (fps > 240 || (fps > 60 && win > 40) || win > 200) json = JSON.stringify({ ...opts, window: 10, fps: 30 });
      }
      const prog = r.pick(progressFns);
      const reply = call(ctx, 'build_graph', () => lib.build_graph(Uint32Array.from(ids), json, prog));
      if (reply !== undefined) {
        noteGraph(st, reply);
        st.walked = false;
      }
      return;
    }
    const nc = st.graphClips || 3;
    switch (op) {
      case 3: {
        const t = r.chance(0.5) ? r.pick([5, 10, 20, 50]) : r.pick(NUM_HOSTILE);
        const reply = call(ctx, 'set_threshold', () => lib.set_threshold(t));
        if (reply !== undefined) noteGraph(st, reply);
        st.walked = false;
        break;
      }
      case 4: {
        call(ctx, 'graph_json', () => lib.graph_json());
        const out = call(ctx, 'graph_tables', () => lib.graph_tables(), null);
        if (out) {
          call(ctx, 'take_nodes', () => out.take_nodes(), null);
          call(ctx, 'take_edges', () => out.take_edges(), null);
          call(ctx, 'take_transitions', () => out.take_transitions(), null);
          call(ctx, 'take_rms_cm', () => out.take_rms_cm(), 'finite');
          out.free();
        }
        call(ctx, 'graph_overview', () => lib.graph_overview(), 'nan-ok');
        call(ctx, 'graph_generation', () => lib.graph_generation(), 'finite');
        break;
      }
      case 5: case 6: {
        const a = idx(r, nc);
        const b = idx(r, nc);
        call(ctx, 'pair_matrix_shape', () => lib.pair_matrix_shape(a, b), 'finite');
        call(ctx, 'pair_matrix', () => lib.pair_matrix(a, b), 'nan-ok');
        call(ctx, 'pair_minima', () => lib.pair_minima(a, b));
        break;
      }
      case 7: case 8: {
        const f = Math.max(1, Math.round((st.frames || 180) / nc));
        call(ctx, 'distance_cell', () => lib.distance_cell(idx(r, nc), idx(r, nc), idx(r, f), idx(r, f)));
        break;
      }
      default: {
        const t = idx(r, st.transitions);
        const c = r.chance(0.6) ? r.pick([0, 5, 10, 30]) : r.pick(NUM_HOSTILE);
        call(ctx, 'transition_info', () => lib.transition_info(t, c));
        call(ctx, 'transition_poses', () => lib.transition_poses(t, c), 'finite');
      }
    }
  },

  walk(ctx, st, r) {
    const lib = st.lib;
    ensureGraph(ctx, st, r);
    const op = r.int(6);
    if (op < 3) {
      const opts = r.pick(WALK_OPTIONS);
      const json = boundedWalkJson(r, opts);
      const pts = opts.reach && r.chance(0.4) ? new Float64Array(0) : points(r, r.pick(PATHS));
      const reply = call(ctx, 'plan_walk', () => lib.plan_walk(pts, json, r.pick(progressFns)));
      if (reply !== undefined) st.walked = true;
      return;
    }
    if (r.chance(0.3)) ensureWalk(ctx, st, r);
    call(ctx, 'walk_poses', () => lib.walk_poses(), 'finite');
    call(ctx, 'walk_footprints', () => lib.walk_footprints());
    const nm = name(r, 'walk');
    call(ctx, 'walk_amc', () => lib.walk_amc(nm), null);
    call(ctx, 'walk_bvh', () => lib.walk_bvh(nm), null);
  },

  trace(ctx, st, r) {
    const lib = st.lib;
    ensureGraph(ctx, st, r);
    if (r.int(3) === 0 || !st.traced) {
      const opts = { ...r.pick(WALK_OPTIONS), trace_walks: r.pick([0, 100, 1000, 5000]) };
      const json = boundedWalkJson(r, opts);
      const pts = opts.reach && r.chance(0.4) ? new Float64Array(0) : points(r, r.pick(PATHS));
      const reply = call(ctx, 'trace_search', () => lib.trace_search(pts, json, r.pick(progressFns)));
      if (reply !== undefined) {
        st.traced = true;
        st.horizons = JSON.parse(reply).horizons.length;
      }
      return;
    }
    const h = idx(r, st.horizons ?? 1);
    const big = () => (r.chance(0.6) ? r.int(200) : r.pick(NUM_HOSTILE));
    // (An event's line is +∞ before its horizon has a complete walk: not-nan, not finite.)
    call(ctx, 'trace_events', () => lib.trace_events(h, big(), big()), 'not-nan');
    const tolerance = r.chance(0.6) ? r.pick([0, 0.01, 0.1, 1]) : r.pick(NUM_HOSTILE);
    const out = call(ctx, 'trace_walks', () => lib.trace_walks(h, big(), big(), tolerance), null);
    if (out) {
      call(ctx, 'take_records', () => out.take_records(), 'nan-ok');
      call(ctx, 'take_points', () => out.take_points(), 'finite');
      out.free();
    }
  },

  scene(ctx, st, r, seeds) {
    const scene = r.pick(SCENES);
    let text;
    if (r.chance(0.5)) text = mutateJson(r, scene, ['format', 'version', 'tasks', 'graph', 'clips', 'walk', 'reach', 'stand', 'seconds', 'path', 'target', 'hand']);
    else text = mutateText(r, toJson(scene), toJson(r.pick(SCENES)));
    const file = name(r, 'f.walkreach.json');
    call(ctx, 'read_scene', () => ctx.w.read_scene(file, text));
    if (r.chance(0.25)) {
      ensureGraph(ctx, st, r);
      // Planned only where it reads as a scene of short tasks (a long one is a long plan).
      const s = safeParse(text);
      if (s && sceneIsShort(s)) {
        const reply = call(ctx, 'plan_scene', () => st.lib.plan_scene(file, text, r.pick(progressFns)));
        if (reply !== undefined) {
          st.walked = true;
          call(ctx, 'walk_poses', () => st.lib.walk_poses(), 'finite');
        }
      }
    }
  },

  pool(ctx, st, r) {
    const lib = st.lib;
    if (r.chance(0.5)) {
      // A pooled build: start, run or feed the batches (their bytes mutated now and then), finish.
      let json = mutateJson(r, r.pick(GRAPH_OPTIONS), GRAPH_KEYS);
      const p = safeParse(json);
      if (p && typeof p === 'object' && ((typeof p.fps === 'number' && p.fps > 240) || (typeof p.window === 'number' && p.window > 200))) json = '{}';
      const ids = r.chance(0.8) ? st.clips : r.pick([[], [st.clips[0]], [7]]);
      const job = call(ctx, 'graph_start', () => lib.graph_start(Uint32Array.from(ids), json, undefined), null);
      if (!job) return;
      const n = call(ctx, 'batches', () => job.batches(), 'finite');
      call(ctx, 'batch_entries', () => job.batch_entries(idx(r, n)), 'finite');
      const pass = call(ctx, 'pass_bytes', () => job.pass_bytes(), null);
      const dw = call(ctx, 'DistanceWorker.new', () => new ctx.w.DistanceWorker(r.chance(0.7) ? pass : bytes(r, pass)), null);
      for (let b = 0; b < n; b++) {
        const mode = r.int(10);
        if (mode < 5 || !dw) call(ctx, 'run_batch', () => job.run_batch(r.chance(0.9) ? b : idx(r, n)));
        else {
          const out = call(ctx, 'DistanceWorker.run', () => dw.run(r.chance(0.9) ? b : idx(r, n)), null);
          if (out) call(ctx, 'feed', () => job.feed(mode === 9 ? bytes(r, out) : out));
          if (out && r.chance(0.03)) call(ctx, 'feed', () => job.feed(out)); // the same batch twice
        }
        if (r.chance(0.05)) call(ctx, 'feed', () => job.feed(bytes(r, undefined)));
      }
      call(ctx, 'has', () => job.has(idx(r, n)), null);
      if (r.chance(0.1)) call(ctx, 'note', () => job.note(r.chance(0.5) ? '' : 'x'.repeat(r.pick([10, 5000]))), null);
      dw?.free();
      if (r.chance(0.9)) {
        const reply = call(ctx, 'graph_finish', () => lib.graph_finish(job, undefined));
        if (reply !== undefined) {
          noteGraph(st, reply);
          st.walked = false;
        }
      } else job.free();
      return;
    }
    // A pooled plan: a search worker from the library's search graph, the waves run here or there.
    ensureGraph(ctx, st, r);
    const gb = call(ctx, 'search_graph_bytes', () => lib.search_graph_bytes(), null);
    const frames = call(ctx, 'search_frames', () => lib.search_frames(), 'finite');
    let sw;
    if (gb && r.chance(0.6)) {
      const fr = r.chance(0.8) ? frames : r.pick([0, 1, 2, 100, 1000]);
      sw = call(ctx, 'SearchWorker.new', () => new ctx.w.SearchWorker(r.chance(0.8) ? gb : bytes(r, gb), fr), null);
    }
    const opts = { ...r.pick(WALK_OPTIONS.filter((o) => !o.reach)) };
    const json = boundedWalkJson(r, opts);
    const width = r.chance(0.7) ? r.pick([1, 2, 4]) : r.pick(NUM_HOSTILE);
    const job = call(ctx, 'plan_start', () => lib.plan_start(points(r, r.pick(PATHS)), json, width), null);
    if (!job) {
      sw?.free();
      return;
    }
    const wb = call(ctx, 'plan_worker_bytes', () => lib.plan_worker_bytes(job), null);
    if (sw) call(ctx, 'SearchWorker.begin', () => sw.begin(r.chance(0.85) ? wb : bytes(r, wb)));
    for (let wave = 0; wave < 200; wave++) {
      const w = call(ctx, 'plan_next', () => lib.plan_next(job, undefined), null);
      if (!w) break;
      const n = call(ctx, 'wave_len', () => ctx.w.Library.wave_len(r.chance(0.95) ? w : bytes(r, w)), 'finite') ?? 0;
      const found = [];
      for (let i = 0; i < Math.min(n, 64); i++) {
        const wv = r.chance(0.97) ? w : bytes(r, w);
        const ti = r.chance(0.97) ? i : idx(r, n);
        const f = sw && r.chance(0.5)
          ? call(ctx, 'SearchWorker.run', () => sw.run(wv, ti), null)
          : call(ctx, 'plan_run_task', () => lib.plan_run_task(job, wv, ti), null);
        if (f) found.push(r.chance(0.97) ? f : bytes(r, f));
      }
      if (r.chance(0.03)) found.push(r.pick([new Uint8Array(0), 'not bytes', 5]));
      if (r.chance(0.03)) found.pop();
      call(ctx, 'plan_feed', () => lib.plan_feed(job, found));
    }
    const reply = call(ctx, 'plan_finish', () => lib.plan_finish(job));
    if (reply !== undefined) {
      st.walked = true;
      call(ctx, 'walk_poses', () => lib.walk_poses(), 'finite');
    }
    sw?.free();
  },

  ik(ctx, st, r, seeds) {
    const W = ctx.w;
    let arm;
    if (r.chance(0.5)) {
      const asf = r.chance(0.7) ? seeds.asfMain : mutateText(r, seeds.asfMain, r.pick(seeds.asf));
      const [amc] = r.pick(seeds.amc.filter(([, s]) => s === 0));
      const text = r.chance(0.5) ? amc : mutateText(r, amc, '');
      const frame = r.chance(0.7) ? r.int(3) : r.pick(NUM_HOSTILE);
      const side = r.chance(0.8) ? r.pick(['left', 'right', 'l', 'r']) : r.pick(['', 'LEFT', 'both', 'x'.repeat(5000)]);
      arm = call(ctx, 'IkArm.from_texts', () => W.IkArm.from_texts(name(r, 'walker.asf'), asf, name(r, 'f.amc'), text, frame, side), null);
    } else {
      const channels = st.channels ?? 0;
      let values = r.chance(0.3) ? [] : Array.from({ length: channels || 62 }, () => r.float(-0.3, 0.3));
      if (r.chance(0.4)) values[r.int(values.length + 1)] = r.pick([NaN, Infinity, 1e308, -1e308, 5e-324]);
      if (r.chance(0.2)) values = values.slice(0, r.int(values.length + 1));
      arm = call(ctx, 'IkArm.from_values', () => W.IkArm.from_values('walker.asf', seeds.asfMain, Float64Array.from(values), r.pick(['left', 'right'])), null);
    }
    if (!arm) return;
    call(ctx, 'reach', () => arm.reach(), 'finite');
    const opts = safeParse(call(ctx, 'options', () => arm.options()) ?? '{}');
    if (r.chance(0.6)) {
      let json = mutateJson(r, opts, Object.keys(opts));
      // Iterations and polish steps kept to a few hundred: a million iterations a solve is a slow
      // solve, by design.
      const p = safeParse(json);
      if (p && ((typeof p.max_iterations === 'number' && p.max_iterations > 200) || (typeof p.polish_steps === 'number' && p.polish_steps > 100) || (typeof p.stall_iterations === 'number' && p.stall_iterations > 200))) json = '{}';
      call(ctx, 'set_options', () => arm.set_options(json));
    }
    call(ctx, 'chain_json', () => arm.chain_json());
    const t = () => (r.chance(0.7) ? r.float(-1, 1) : r.pick(NUM_HOSTILE));
    call(ctx, 'solve', () => arm.solve(t(), t(), t()));
    call(ctx, 'solve_error', () => arm.solve_error(t(), t(), t()), null);
    call(ctx, 'points', () => arm.points(), 'finite');
    if (r.chance(0.3)) call(ctx, 'trace', () => arm.trace(t(), t(), t()));
    const n = r.chance(0.8) ? r.int(20) : r.pick([0, 1000, 1000001, 2 ** 32 - 1, -1, NaN]);
    const tg = call(ctx, 'random_targets', () => arm.random_targets(n, r.u32()), 'finite');
    // A fake clock that runs fast, so min_us holds for a bounded number of solves.
    let clock = 0;
    const now = r.chance(0.9) ? () => (clock += r.pick([1, 1, 1e9])) : r.pick([() => NaN, () => 'x', () => { throw new Error('clock'); }]);
    // (A NaN min_us holds each target for the loop's cap, 100,000 solves: one target then.)
    if (r.chance(0.3)) {
      const minUs = r.pick([0, 1, 100, -1, NaN, -Infinity, Infinity, 1e308]);
      let flat = Array.from(tg ?? []).slice(0, Number.isNaN(minUs) ? 3 : 12);
      if (r.chance(0.3)) flat.push(r.pick([NaN, 1e308, Infinity]));
      if (r.chance(0.2)) flat = flat.slice(0, r.int(flat.length + 1));
      call(ctx, 'bench_targets', () => arm.bench_targets(Float64Array.from(flat), minUs, now));
    }
    if (r.chance(0.1)) {
      const minUs = r.pick([0, 10, NaN, -1, Infinity]);
      const n = r.chance(0.8) ? r.int(Number.isNaN(minUs) ? 2 : 10) : 1000001;
      call(ctx, 'bench', () => arm.bench(n, r.u32(), minUs, now));
    }
    arm.free();
  },
};

/** Walk options mutated, with the search kept small (a plan with no cap on expansions is a long
 *  search, by design; the cap is the page's). */
function boundedWalkJson(r, opts) {
  let json = mutateJson(r, opts, WALK_KEYS);
  const p = safeParse(json);
  if (p && typeof p === 'object' && !Array.isArray(p)) {
    const ok = typeof p.max_expansions === 'number' && p.max_expansions >= 1 && p.max_expansions <= 5000 &&
      !(typeof p.horizon_s === 'number' && p.horizon_s > 4) && !(typeof p.trace_walks === 'number' && p.trace_walks > 10000);
    if (!ok && r.chance(0.97)) {
      p.max_expansions = r.pick([1, 10, 1000, 3000]);
      if (typeof p.horizon_s === 'number' && p.horizon_s > 4) p.horizon_s = 4;
      if (typeof p.trace_walks === 'number' && p.trace_walks > 10000) p.trace_walks = 10000;
      if (typeof p.max_ms !== 'number' || p.max_ms > 3000) p.max_ms = 3000;
      json = toJson(p);
    }
  }
  return json;
}

function safeParse(text) {
  try {
    return JSON.parse(text);
  } catch {
    return undefined;
  }
}

const SCENES = [
  { format: 'walkreach scene', version: 2, tasks: [{ walk: { path: [[0, 0], [0, 1.5]] } }, { stand: { seconds: 0.5 } }] },
  { format: 'walkreach scene', version: 1, tasks: [{ reach: { target: [0.3, 1.0, 2.0], hand: 'auto' } }] },
  {
    format: 'walkreach scene', version: 2,
    tasks: [{ walk: { path: [[0, 0], [0, 1.2], [0.4, 2]] } }, { reach: { target: [0.8, 1.0, 3.2], hand: 'left', path: [[0.4, 2], [0.6, 2.8]] } }, { stand: { seconds: 0.3 } }],
    graph: { clips: ['idle', 'walk_normal'], options: { fps: 30, threshold_cm: 5 } },
    clips: [
      { name: 'walker.asf', kind: 'asf', sha256: 'a'.repeat(64) },
      { name: 'idle.amc', kind: 'amc', sha256: 'b'.repeat(64), skeleton: 'walker.asf' },
      { name: 'mine.amc', kind: 'amc', sha256: '0'.repeat(64), skeleton: 'walker.asf', fps: 120, embedded: '1\nroot 0 0 0 0 0 0\n' },
    ],
  },
  { format: 'walkreach scene', version: 2, tasks: [{ stand: { seconds: 0.2 } }, { walk: { path: [[0, 0], [1, 1]] } }] },
];

/** A scene whose tasks are few and short (floor coordinates within 10 m, stands under 10 s). */
function sceneIsShort(s) {
  if (!s || !Array.isArray(s.tasks) || s.tasks.length > 6) return false;
  const small = (v) => (typeof v === 'number' ? Math.abs(v) <= 10 : Array.isArray(v) ? v.length <= 200 && v.every(small) : v && typeof v === 'object' ? Object.values(v).every(small) : true);
  return small(s.tasks) && s.tasks.every((t) => !(t && t.stand && typeof t.stand.seconds === 'number' && t.stand.seconds > 10));
}

// ---------------------------------------------------------------- the worker: runs one target

function runTarget({ target, seed, from, inputs, progress, skipKnown }) {
  SKIP_KNOWN = skipKnown;
  const seeds = loadSeeds();
  const slow = new Map();
  const ctx = {
    w: instance(),
    calls: 0,
    ok: 0,
    errors: 0,
    instances: 1,
    maxMemory: 0,
    note(nm, ms) {
      const s = slow.get(nm);
      if (!s || ms > s.ms) slow.set(nm, { ms, input: this.input });
    },
  };
  const findings = [];
  let st;
  // The walker's channel count (for IkArm.from_values), from the refusal of a one-value pose.
  let channels = 0;
  try {
    ctx.w.IkArm.from_values('walker.asf', seeds.asfMain, Float64Array.of(0), 'left');
  } catch (e) {
    channels = Number((/has (\d+) channels/.exec(e.message) ?? [])[1] ?? 0);
  }
  const t0 = performance.now();
  for (let i = from; i < from + inputs; i++) {
    ctx.input = i;
    Atomics.store(progress, 0, i - from + 1);
    try {
      if (!st || i % EPISODE === 0 || i === from) {
        try {
          st?.lib.free();
        } catch {
          // (a panicked instance: dropped with it)
        }
        st = baseLibrary(ctx, seeds);
        st.channels = channels;
      }
      INPUT[target](ctx, st, new Rng(hash32(seed, TARGETS.indexOf(target), i)), seeds);
    } catch (e) {
      const kind = e instanceof Panic ? 'panic' : e instanceof Finding ? 'check' : 'harness';
      findings.push({ target, input: i, episode: i - (i % EPISODE), kind, message: String(e.message).slice(0, 2000) });
      if (kind !== 'check') {
        // The instance is dead after a trap (and suspect after a harness error): a fresh one.
        ctx.w = instance();
        ctx.instances++;
      }
      st = undefined;
    }
    if ((i & 63) === 0) ctx.maxMemory = Math.max(ctx.maxMemory, ctx.w.memoryBytes());
  }
  ctx.maxMemory = Math.max(ctx.maxMemory, ctx.w.memoryBytes());
  const seconds = (performance.now() - t0) / 1000;
  const slowest = [...slow.entries()].sort((a, b) => b[1].ms - a[1].ms).slice(0, 3).map(([nm, s]) => ({ call: nm, ms: +s.ms.toFixed(1), input: s.input }));
  return { target, inputs, seconds, calls: ctx.calls, ok: ctx.ok, errors: ctx.errors, findings, instances: ctx.instances, wasmMemory: ctx.maxMemory, slowest };
}

if (!isMainThread) {
  const out = runTarget(workerData);
  parentPort.postMessage(out);
} else {
  await main();
}

// ---------------------------------------------------------------- the main thread

function parseArgs(argv) {
  const a = { seed: 1, inputs: 2000, target: 'all', from: 0, hangS: 20, quiet: false, slowMs: 0, skipKnown: false, jobs: 1, per: {} };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const v = () => argv[++i];
    if (k === '--seed') a.seed = Number(v());
    else if (k === '--inputs') a.inputs = Number(v());
    else if (k === '--target') a.target = v();
    else if (k === '--from') a.from = Number(v());
    else if (k === '--hang-s') a.hangS = Number(v());
    else if (k === '--slow-ms') a.slowMs = Number(v());
    else if (k === '--quiet') a.quiet = true;
    else if (k === '--skip-known') a.skipKnown = true;
    else if (k === '--jobs') a.jobs = Number(v());
    else if (k === '--inputs-for') {
      for (const kv of v().split(',')) {
        const [t, n] = kv.split('=');
        a.per[t] = Number(n);
      }
    }
    else if (k === '--help' || k === '-h') {
      console.log(fs.readFileSync(fileURLToPath(import.meta.url), 'utf8').split('\n').slice(1, 22).join('\n'));
      process.exit(0);
    } else throw new Error(`unknown argument ${k}`);
  }
  if (!Number.isSafeInteger(a.seed) || !Number.isSafeInteger(a.inputs) || a.inputs < 1 || !Number.isSafeInteger(a.from) || a.from < 0) {
    throw new Error('--seed, --inputs and --from take whole numbers');
  }
  const targets = a.target === 'all' ? TARGETS : a.target.split(',');
  for (const [t, n] of Object.entries(a.per)) if (!targets.includes(t) || !Number.isSafeInteger(n) || n < 1) throw new Error(`--inputs-for: ${t}=${n}`);
  for (const t of targets) if (!TARGETS.includes(t)) throw new Error(`no target ${t}: ${TARGETS.join(', ')} or all`);
  a.targets = targets;
  return a;
}

/** Runs inputs [from, from + inputs) of a target in a worker thread, watched: a worker whose
 *  input runs past hangS is stopped, the input counted as a finding and the rest run on. */
function runWatched(a, target, from, inputs) {
  return new Promise((resolve) => {
    const progress = new Int32Array(new SharedArrayBuffer(4));
    const w = new Worker(fileURLToPath(import.meta.url), { workerData: { target, seed: a.seed, from, inputs, progress, skipKnown: a.skipKnown } });
    let last = 0;
    let since = performance.now();
    const timer = setInterval(() => {
      const p = Atomics.load(progress, 0);
      if (p !== last) {
        last = p;
        since = performance.now();
      } else if (performance.now() - since > a.hangS * 1000) {
        clearInterval(timer);
        const input = from + Math.max(0, p - 1);
        w.terminate().then(() => resolve({ hung: input, done: Math.max(0, p - 1), elapsed: 0 }));
      }
    }, 250);
    w.on('message', (m) => {
      clearInterval(timer);
      resolve(m);
    });
    w.on('error', (e) => {
      clearInterval(timer);
      const input = from + Math.max(0, Atomics.load(progress, 0) - 1);
      resolve({ crashed: input, message: String(e?.stack ?? e).slice(0, 1000) });
    });
  });
}

async function fuzzTarget(a, target) {
  const total = { target, inputs: 0, seconds: 0, calls: 0, ok: 0, errors: 0, findings: [], instances: 0, wasmMemory: 0, slowest: [] };
  let from = a.from;
  const end = a.from + (a.per[target] ?? a.inputs);
  const t0 = performance.now();
  while (from < end) {
    const r = await runWatched(a, target, from, end - from);
    if (r.hung !== undefined || r.crashed !== undefined) {
      const input = r.hung ?? r.crashed;
      total.findings.push({
        target, input, episode: input - (input % EPISODE), kind: r.hung !== undefined ? 'hang' : 'harness',
        message: r.hung !== undefined ? `input ran past ${a.hangS} s (the worker was stopped)` : r.message,
      });
      total.inputs += input - from + 1;
      from = input + 1;
      continue;
    }
    total.inputs += r.inputs;
    total.calls += r.calls;
    total.ok += r.ok;
    total.errors += r.errors;
    total.findings.push(...r.findings);
    total.instances += r.instances;
    total.wasmMemory = Math.max(total.wasmMemory, r.wasmMemory);
    total.slowest.push(...r.slowest);
    from = end;
  }
  total.seconds = (performance.now() - t0) / 1000;
  total.slowest = total.slowest.sort((x, y) => y.ms - x.ms).slice(0, 3);
  if (a.slowMs > 0) {
    for (const s of total.slowest) {
      if (s.ms > a.slowMs) total.findings.push({ target, input: s.input, episode: s.input - (s.input % EPISODE), kind: 'slow', message: `${s.call} took ${s.ms} ms` });
    }
  }
  total.rss = process.resourceUsage().maxRSS * 1024;
  return total;
}

async function main() {
  const a = parseArgs(process.argv.slice(2));
  const cpu = (readText('/proc/cpuinfo').match(/model name\s*:\s*(.*)/) ?? [])[1] ?? 'unknown CPU';
  console.log(`walkreach wasm fuzz: seed ${a.seed}, ${a.inputs} inputs a target from ${a.from}, targets ${a.targets.join(', ')}`);
  console.log(`machine: ${(await import('node:os')).availableParallelism()} cores, ${cpu}; node ${process.version}; wasm ${fs.statSync(path.join(PKG, 'walkreach_wasm_bg.wasm')).size} bytes`);
  if (a.skipKnown) console.log(`skipping the inputs of the open findings ${Object.keys(KNOWN).join(', ')} (KNOWN in scripts/fuzz-wasm.mjs)`);
  const rows = [];
  const all = [];
  const queue = [...a.targets];
  const results = new Map();
  await Promise.all(Array.from({ length: Math.max(1, Math.min(a.jobs, queue.length)) }, async () => {
    for (let t = queue.shift(); t !== undefined; t = queue.shift()) results.set(t, await fuzzTarget(a, t));
  }));
  for (const target of a.targets) {
    const total = results.get(target);
    const line = `${target}: ${total.inputs} inputs in ${total.seconds.toFixed(1)} s (${Math.round(total.inputs / total.seconds)} inputs/s), ` +
      `${total.calls} calls (${total.ok} returned, ${total.errors} refused in words), ${total.findings.length} findings, ` +
      `wasm memory ${(total.wasmMemory / 2 ** 20).toFixed(0)} MiB, peak RSS of the process so far ${(total.rss / 2 ** 20).toFixed(0)} MiB, ` +
      `slowest ${total.slowest.map((s) => `${s.call} ${s.ms} ms (input ${s.input})`).join(', ')}`;
    console.log(line);
    rows.push(total);
    for (const f of total.findings.slice(0, a.quiet ? 3 : 20)) {
      console.log(`  FINDING [${f.kind}] ${f.target} input ${f.input}: ${f.message.slice(0, 600)}`);
      console.log(`    replay: node scripts/fuzz-wasm.mjs --seed ${a.seed} --target ${f.target} --from ${f.episode} --inputs ${f.input - f.episode + 1}${a.skipKnown ? ' --skip-known' : ''}`);
    }
    if (total.findings.length > 20) console.log(`  … and ${total.findings.length - 20} more`);
    all.push(...total.findings);
  }
  const n = rows.reduce((s, r) => s + r.inputs, 0);
  const secs = rows.reduce((s, r) => s + r.seconds, 0);
  console.log(`total: ${n} inputs in ${secs.toFixed(1)} s (${Math.round(n / secs)} inputs/s), ${all.length} findings`);
  if (process.env.FUZZ_WASM_JSON) fs.writeFileSync(process.env.FUZZ_WASM_JSON, JSON.stringify({ args: a, rows }, null, 1));
  process.exit(all.length ? 1 : 0);
}
