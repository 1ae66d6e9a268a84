#!/usr/bin/env bash
# docs/img/human_rajagopal_squat_jump.png: the viewer of models/human.json's squat
# jump (seed 1; its knots in docs/experiments/human-rajagopal-squat-params.json) at the apex of
# its flight, with the vasti highlighted, taken by headless chromium. Run from the
# repository root after `cargo build --release`; needs Debian's chromium.
set -euo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 tools/validation/make_variants.py "$tmp" models/human.json >/dev/null
./target/release/jump simulate "$tmp/val_human_squat.json" \
  --params docs/experiments/human-rajagopal-squat-params.json --out "$tmp/run" >/dev/null
mkdir -p docs/img
apex=$(python3 -c "import json, sys; print(round(json.load(open(sys.argv[1]))['apex_time_s'], 3))" "$tmp/run/result.json")
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --hide-scrollbars --user-data-dir="$tmp/profile" --virtual-time-budget=3000 \
  --window-size=1000,1090 --screenshot="$PWD/docs/img/human_rajagopal_squat_jump.png" \
  "file://$tmp/run/viewer.html#t=$apex&highlight=VAS" 2>/dev/null
echo "wrote docs/img/human_rajagopal_squat_jump.png (t = $apex s)"
