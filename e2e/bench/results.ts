// What the browser benchmarks share: the median they report, and writing their results to
// bench-results/NAME (git-ignored) with the date and the machine they were measured on.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const resultsDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../bench-results');

export const median = (values: number[]): number => {
  const s = [...values].sort((a, b) => a - b);
  const m = Math.floor(s.length / 2);
  return s.length % 2 ? s[m]! : (s[m - 1]! + s[m]!) / 2;
};

/** Writes `{date, machine, ...fields}` as bench-results/`name`. */
export function writeResults(name: string, fields: Record<string, unknown>): void {
  fs.mkdirSync(resultsDir, { recursive: true });
  fs.writeFileSync(
    path.join(resultsDir, name),
    `${JSON.stringify(
      {
        date: new Date().toISOString(),
        machine: { cores: os.cpus().length, cpu: os.cpus()[0]?.model ?? '?' },
        ...fields,
      },
      null,
      2,
    )}\n`,
  );
}
