#!/usr/bin/env bash
# The readers' fuzz run (issue 14 §3): a million seeded, structure-aware mutations of real files
# for each reader (ASF, AMC, BVH, path, scene), built with overflow checks on; prints inputs,
# throughput, the slowest input and the largest allocation per reader, and exits non-zero on a
# finding (kept under target/fuzz-findings/). Arguments go to the harness, e.g.
#   bash scripts/fuzz.sh --inputs 100000 --target bvh --seed 7
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2 | sed 's/^ //')"
cargo run --quiet --profile fuzz -p walkreach --example fuzz_readers -- "$@"
