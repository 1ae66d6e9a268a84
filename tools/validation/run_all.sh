#!/usr/bin/env bash
# Every measurement of docs/VALIDATION.md with one build, into OUT (default /tmp/val2: a new
# or empty folder, or one an earlier run_all.sh made, which is emptied first); about
# 8 minutes on 2 cores. Run from the repository root after
#   cargo build --release && cargo build --release -p jump-report --example validate
set -euxo pipefail
O=${1:-/tmp/val2}
# OUT is emptied only if this script made it (its marker file is there): a folder given by
# mistake (the repository, a home folder) is refused, not removed.
MARK=.made-by-run_all
if [ -e "$O" ] && [ -n "$(ls -A "$O")" ] && [ ! -e "$O/$MARK" ]; then
  echo "run_all.sh: $O exists, is not empty and was not made by run_all.sh (no $O/$MARK); give a new or empty folder" >&2
  exit 2
fi
rm -rf "$O"; mkdir -p "$O"; touch "$O/$MARK"
J=${J:-./target/release/jump}; V=${V:-./target/release/examples/validate}
A=${A:-python3 tools/validation/analyze_run.py}

# opt NAME ARGS...: `jump optimize ARGS` into $O/NAME and its analysis into $O/NAME.json.
opt() {
  local name=$1; shift
  $J optimize "$@" --out "$O/$name" --quiet
  $A "$O/$name" > "$O/$name.json"
}

# ablation NAME MODEL: the upright jump and the squat jump of a variant model.
ablation() {
  python3 tools/validation/make_variants.py "$O/$1" "$2"
  opt "s_$1" "$2"
  opt "s_$1_squat" "$O/$1/val_human_squat.json" --initial-mean 0.5
}

python3 tools/validation/make_variants.py "$O"
$V moment-arms models/human-calibrated.json docs/validation/human_moment_arms.csv > "$O/moment_arms.txt"
$V static > "$O/static.txt"
$V energy > "$O/energy.txt"
opt s_human human-calibrated
opt s_human_hat_top human-calibrated --measure hat_top
opt s_human_squat "$O/val_human_squat.json" --initial-mean 0.5
$V convergence "$O/s_human" > "$O/conv_human.txt"
$V convergence "$O/s_human_hat_top" > "$O/conv_hat_top.txt"
opt s_human_massless "$O/val_human_massless.json"
opt s_human_light "$O/val_human_lightmass.json"
python3 -c "import json; json.dump(json.load(open('$O/s_human/result.json'))['best_params'], open('$O/p_human.json', 'w'))"
$J simulate "$O/val_human_massless.json" --params "$O/p_human.json" --out "$O/sim_massless_with_human"
for s in 2 3; do
  opt "s_human_seed$s" human-calibrated --seed "$s"
  opt "s_squat_seed$s" "$O/val_human_squat.json" --initial-mean 0.5 --seed "$s"
done
opt s_squat_big "$O/val_human_squat.json" --initial-mean 0.5 --generations 480 --run-generations 60
opt s_human_big human-calibrated --generations 480 --run-generations 60
opt s_human_huge human-calibrated --generations 960 --run-generations 120
opt s_human_knots10 human-calibrated --knots 10
opt s_human_duration10knots8 human-calibrated --duration 1.0 --knots 8
for r in s_human s_human_hat_top s_human_squat s_human_massless s_human_light; do
  $V audit "$O/$r" 200 > "$O/audit_$r.txt"
done
# The human of Rajagopal et al. 2016's muscles (models/human.json): its squat jump
# and its upright jump, neutral and from a relaxed start (docs/VALIDATION.md, issue 29).
python3 tools/validation/make_variants.py "$O/rajagopal" models/human.json
for s in 1 2 3; do
  opt "s_rajagopal_squat_seed$s" "$O/rajagopal/val_human_squat.json" --initial-mean 0.5 --seed "$s"
done
opt s_rajagopal models/human.json --no-curriculum
opt s_rajagopal_relaxed models/human.json --no-curriculum --initial-mean 0.1
opt s_ostrich_B ostrich --measure B
opt s_ostrich_A ostrich --measure A
opt s_ostrich_A_land3 ostrich --measure A --landings 3
opt s_fish fish
opt s_fish_gen1 fish --generations 1
# Row 8a: the standing long jump (--objective distance), seeds 1-3 and 4x the budget.
for s in 1 2 3; do
  $J optimize human-calibrated --objective distance --seed "$s" --out "$O/s_human_distance_seed$s" --quiet
done
$J optimize human-calibrated --objective distance --generations 480 --run-generations 60 --out "$O/s_human_distance_big" --quiet
# The same human with the rigid-tendon fit (effective fibres, tools/models/make_models.py
# finish_functional): the ablation of the compliant tendon.
mkdir -p "$O/rigid"
python3 -c "import sys; sys.path.insert(0, 'tools/models'); import make_models as mm; open('$O/rigid/human_rigid.json', 'w').write(mm.dumps(mm.human(compliant=False)) + '\n')"
ablation rigid "$O/rigid/human_rigid.json"
# A wider active force-length curve for the plantarflexors (fl_min 0.4).
mkdir -p "$O/wide"
python3 -c "import json; m = json.load(open('models/human-calibrated.json')); [u.update(fl_min=0.4) for u in m['muscles'] if u['name'] in ('SOL', 'GAS', 'OPF')]; json.dump(m, open('$O/wide/human_pf_wide.json', 'w'), indent=1)"
ablation wide "$O/wide/human_pf_wide.json"
echo "all measurements in $O"
