#!/usr/bin/env bash
# Every measurement of docs/VALIDATION.md with one build, into OUT (default /tmp/val2); about
# 8 minutes on 2 cores. Run from the repository root after
#   cargo build --release && cargo build --release -p jump-opt --example validate
set -euxo pipefail
O=${1:-/tmp/val2}; rm -rf "$O"; mkdir -p "$O"
J=./target/release/jump; V=./target/release/examples/validate; A="python3 tools/validation/analyze_run.py"
python3 tools/validation/make_variants.py $O
$V moment-arms models/human.json docs/validation/human_moment_arms.csv > $O/moment_arms.txt
$V static > $O/static.txt
$V energy > $O/energy.txt
$J optimize human --out $O/s_human --quiet
$A $O/s_human > $O/s_human.json
$J optimize human --measure hat_top --out $O/s_human_hat_top --quiet
$A $O/s_human_hat_top > $O/s_human_hat_top.json
$J optimize $O/val_human_squat.json --initial-mean 0.5 --out $O/s_human_squat --quiet
$A $O/s_human_squat > $O/s_human_squat.json
$V convergence $O/s_human > $O/conv_human.txt
$V convergence $O/s_human_hat_top > $O/conv_hat_top.txt
$J optimize $O/val_human_massless.json --out $O/s_human_massless --quiet
$A $O/s_human_massless > $O/s_human_massless.json
$J optimize $O/val_human_lightmass.json --out $O/s_human_light --quiet
$A $O/s_human_light > $O/s_human_light.json
python3 -c "import json;json.dump(json.load(open('$O/s_human/result.json'))['best_params'],open('$O/p_human.json','w'))"
$J simulate $O/val_human_massless.json --params $O/p_human.json --out $O/sim_massless_with_human
for s in 2 3; do
  $J optimize human --seed $s --out $O/s_human_seed$s --quiet
  $A $O/s_human_seed$s > $O/s_human_seed$s.json
  $J optimize $O/val_human_squat.json --initial-mean 0.5 --seed $s --out $O/s_squat_seed$s --quiet
  $A $O/s_squat_seed$s > $O/s_squat_seed$s.json
done
$J optimize $O/val_human_squat.json --initial-mean 0.5 --generations 480 --run-generations 60 --out $O/s_squat_big --quiet
$A $O/s_squat_big > $O/s_squat_big.json
$J optimize human --generations 480 --run-generations 60 --out $O/s_human_big --quiet
$A $O/s_human_big > $O/s_human_big.json
$J optimize human --generations 960 --run-generations 120 --out $O/s_human_huge --quiet
$A $O/s_human_huge > $O/s_human_huge.json
$J optimize human --knots 10 --out $O/s_human_knots10 --quiet
$A $O/s_human_knots10 > $O/s_human_knots10.json
$J optimize human --duration 1.0 --knots 8 --out $O/s_human_duration10knots8 --quiet
$A $O/s_human_duration10knots8 > $O/s_human_duration10knots8.json
for r in s_human s_human_hat_top s_human_squat s_human_massless s_human_light; do $V audit $O/$r 200 > $O/audit_$r.txt; done
$J optimize ostrich --measure B --out $O/s_ostrich_B --quiet
$A $O/s_ostrich_B > $O/s_ostrich_B.json
$J optimize ostrich --measure A --out $O/s_ostrich_A --quiet
$A $O/s_ostrich_A > $O/s_ostrich_A.json
$J optimize ostrich --measure A --landings 3 --out $O/s_ostrich_A_land3 --quiet
$A $O/s_ostrich_A_land3 > $O/s_ostrich_A_land3.json
$J optimize fish --out $O/s_fish --quiet
$A $O/s_fish > $O/s_fish.json
$J optimize fish --generations 1 --out $O/s_fish_gen1 --quiet
$A $O/s_fish_gen1 > $O/s_fish_gen1.json
# The same human with the rigid-tendon fit (effective fibres, tools/models/make_models.py
# finish_functional): the ablation of the compliant tendon.
mkdir -p $O/rigid
python3 -c "import sys; sys.path.insert(0, 'tools/models'); import make_models as mm; open('$O/rigid/human_rigid.json', 'w').write(mm.dumps(mm.human(compliant=False)) + '\n')"
python3 tools/validation/make_variants.py $O/rigid $O/rigid/human_rigid.json
$J optimize $O/rigid/human_rigid.json --out $O/s_rigid --quiet
$A $O/s_rigid > $O/s_rigid.json
$J optimize $O/rigid/val_human_squat.json --initial-mean 0.5 --out $O/s_rigid_squat --quiet
$A $O/s_rigid_squat > $O/s_rigid_squat.json
# A wider active force-length curve for the plantarflexors (fl_min 0.4): an ablation.
mkdir -p $O/wide
python3 -c "import json; m = json.load(open('models/human.json')); [u.update(fl_min=0.4) for u in m['muscles'] if u['name'] in ('SOL', 'GAS', 'OPF')]; json.dump(m, open('$O/wide/human_pf_wide.json', 'w'), indent=1)"
python3 tools/validation/make_variants.py $O/wide $O/wide/human_pf_wide.json
$J optimize $O/wide/human_pf_wide.json --out $O/s_wide --quiet
$A $O/s_wide > $O/s_wide.json
$J optimize $O/wide/val_human_squat.json --initial-mean 0.5 --out $O/s_wide_squat --quiet
$A $O/s_wide_squat > $O/s_wide_squat.json
echo "all measurements in $O"
