#!/usr/bin/env bash
# Every test: formatting and lints, the Rust suites, the default library's freshness,
# the wasm and page builds, and the browser suite in Debian's Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
bash scripts/setup.sh --browser

echo "== format and lints"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings

echo "== Rust tests"
cargo test --workspace

echo "== the default library is what the synthesizer writes"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo run --quiet --release -p walkreach -- synth --out "$tmp/clips"
if ! diff -r "$tmp/clips" public/clips >/dev/null; then
  diff -rq "$tmp/clips" public/clips || true
  echo "public/clips is stale: run 'cargo run --release -p walkreach -- synth --out public/clips'" >&2
  exit 1
fi
echo "public/clips matches the synthesizer"

echo "== wasm and page"
bash scripts/build-wasm.sh
echo "fuzzing the wasm entry points: 400 seeded inputs a target (scripts/fuzz-wasm.mjs)" && node scripts/fuzz-wasm.mjs --inputs 400 --quiet
npm run typecheck
npm run build

echo "== browser tests"
npx playwright test
