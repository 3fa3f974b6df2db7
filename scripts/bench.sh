#!/usr/bin/env bash
# Benchmarks (numbers for the README): graph construction natively (fast vs brute force) and in
# Chromium's worker. Needs ../shared/clips/cmu for the CMU sets; prints what it measured.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
bash scripts/setup.sh --browser >/dev/null
cargo build --quiet --release -p walkreach
bin=target/release/walkreach
cmu=../shared/clips/cmu
mkdir -p bench-results
{
  echo "# walkreach benchmarks, $(date -u +%Y-%m-%d), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
  echo
  lib=(--asf public/clips/walker.asf)
  for f in $(node -e "for (const c of require('./public/clips/manifest.json').clips) console.log(c.file)"); do
    lib+=(--amc "public/clips/$f")
  done
  echo "## default library"; echo
  "$bin" bench "${lib[@]}" --runs 9
  if [ -d "$cmu" ]; then
    b8=(--asf "$cmu/16.asf")
    for n in 15 16 21 22 31 32 47 58; do b8+=(--amc "$cmu/16_$n.amc"); done
    echo; echo "## B8: CMU subject 16, eight walks, 30 fps, window 10"; echo
    "$bin" bench "${b8[@]}" --window 10 --runs 9
    all=(--asf "$cmu/16.asf")
    for f in "$cmu"/16_*.amc; do all+=(--amc "$f"); done
    echo; echo "## all 49 subject-16 clips"; echo
    "$bin" bench "${all[@]}" --runs 3
  else
    echo "skipped the CMU benchmarks: $cmu not found"
  fi
  echo; echo "## graph build against library size (issue 12 §5): a synthetic library cut to each size"; echo
  "$bin" scale-bench --runs 3
  echo; echo "## locomotion planner (issue 10): the README's four paths and 50 random ones, full pruned graph at 5 cm, 30 fps"; echo
  paths=()
  for p in tools/paths/*.json; do paths+=(--path "$p"); done
  reports=("default=bench-results/plan-default.json")
  "$bin" plan-bench "${lib[@]}" "${paths[@]}" --threads 0 --out bench-results/plan-default.json
  if [ -d "$cmu" ]; then
    walks=(--asf "$cmu/16.asf")
    for n in $(seq 11 32); do walks+=(--amc "$cmu/16_$n.amc"); done
    "$bin" plan-bench "${walks[@]}" "${paths[@]}" --threads 0 --out bench-results/plan-cmu22.json
    "$bin" plan-bench "${all[@]}" "${paths[@]}" --threads 0 --out bench-results/plan-cmu49.json
    reports+=("cmu22=bench-results/plan-cmu22.json" "cmu49=bench-results/plan-cmu49.json" --scale cmu22 cmu49)
  fi
  python3 tools/plan_bench.py "${reports[@]}"
} | tee bench-results/native.md
if npm run | grep -q 'bench:web'; then
  bash scripts/build-wasm.sh >/dev/null
  npm run --silent build >/dev/null
  npm run --silent bench:web
fi
if npm run | grep -q 'bench:ik'; then
  npm run --silent bench:ik
fi
