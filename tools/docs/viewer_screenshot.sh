#!/usr/bin/env bash
# docs/img/viewer.png: the viewer of the human's best jump (docs/experiments/human-result.json)
# at 0.70 s (in flight) with the vasti highlighted, taken by headless chromium. Run from the repository
# root after `cargo build --release`; needs Debian's chromium (apt-get install chromium).
set -euo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/jump simulate human --params docs/experiments/human-result.json \
  --out "$tmp/run" >/dev/null
mkdir -p docs/img
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --hide-scrollbars --user-data-dir="$tmp/profile" --virtual-time-budget=3000 \
  --window-size=1000,1090 --screenshot="$PWD/docs/img/viewer.png" \
  "file://$tmp/run/viewer.html#t=0.70&highlight=VAS" 2>/dev/null
echo "wrote docs/img/viewer.png"
