#!/bin/sh
# Instructions per step (callgrind, load-independent) of the run_model example on the built-in
# models and the benchmark's generated chains, under 0.3 excitation on every muscle:
#
#   tools/perf/callgrind_steps.sh RUN_MODEL MODELS_DIR OUT_DIR
#
# RUN_MODEL is a build of crates/strand-sim/examples/run_model; MODELS_DIR holds the chains
# written by `STRAND_BENCH_DUMP=MODELS_DIR cargo bench -p strand-sim --bench step -- --test
# scaling`. Prints one line per model: name, steps, instructions of strand_sim::step::step
# (inclusive) per step, and of the whole run (loading included) per step.
set -eu
run_model=$1 models=$2 out=$3
mkdir -p "$out"
here=$(dirname "$0")
for spec in models/human-calibrated.json:0.5 models/ostrich.json:0.3 models/fish.json:0.3 \
    "$models"/chain_4b_6m.json:0.2 "$models"/chain_8b_14m.json:0.2 "$models"/chain_16b_30m.json:0.2 \
    "$models"/chain_32b_62m.json:0.2 "$models"/fish_4s.json:0.2 "$models"/fish_8s.json:0.2 \
    "$models"/fish_16s.json:0.2 "$models"/fish_32s.json:0.2; do
    file=${spec%:*} secs=${spec##*:}
    name=$(basename "$file" .json)
    cg="$out/$name.cg"
    steps=$(valgrind --tool=callgrind --callgrind-out-file="$cg" "$run_model" "$file" "$secs" 0.3 2>/dev/null \
        | sed -n 's/^\([0-9]*\) steps in.*/\1/p')
    python3 "$here/cg_step_cost.py" "$cg" "$steps" "$name"
done
