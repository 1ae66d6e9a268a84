#!/usr/bin/env bash
# docs/img/viewer.png and docs/img/human_cmj_filmstrip.svg: the countermovement jump that
# `jump optimize human --seed 1` finds (its curriculum; the last stage's knots, 9 over 1.2 s, in
# docs/experiments/human-cmj-params.json): the viewer at the apex of its flight, with
# the gluteus maximus highlighted, taken by headless chromium, and the run's filmstrip. Run from
# the repository root after `cargo build --release`; needs Debian's chromium (apt-get install
# chromium).
set -euo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/jump simulate human --duration 1.2 \
  --params docs/experiments/human-cmj-params.json --out "$tmp/run" >/dev/null
mkdir -p docs/img
cp "$tmp/run/filmstrip.svg" docs/img/human_cmj_filmstrip.svg
apex=$(python3 -c "import json, sys; print(round(json.load(open(sys.argv[1]))['apex_time_s'], 3))" "$tmp/run/result.json")
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --hide-scrollbars --user-data-dir="$tmp/profile" --virtual-time-budget=3000 \
  --window-size=1000,1090 --screenshot="$PWD/docs/img/viewer.png" \
  "file://$tmp/run/viewer.html#t=$apex&highlight=GMAX" 2>/dev/null
echo "wrote docs/img/viewer.png (t = $apex s) and docs/img/human_cmj_filmstrip.svg"
