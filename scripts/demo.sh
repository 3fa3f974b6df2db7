#!/usr/bin/env bash
# Sets up, builds the wasm core and the page, and serves the built page locally.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build-wasm.sh
npm run build
echo
echo "walkreach demo: http://127.0.0.1:4173/   (Ctrl-C stops it)"
exec npx vite preview --host 127.0.0.1 --port 4173 --strictPort
