#!/usr/bin/env python3
"""One line for tools/perf/callgrind_steps.sh: a callgrind profile's instructions per step.

    python3 tools/perf/cg_step_cost.py CALLGRIND_OUT STEPS NAME

Prints NAME, STEPS, the inclusive instructions of strand_sim::step::sub_step per step (the step but its commit) and the
whole run's (loading included) per step; the parsing is callgrind_summary.py's.
"""

import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
import callgrind_summary  # noqa: E402

path, steps, name = sys.argv[1], int(sys.argv[2]), sys.argv[3]
total, _self_fn, incl_fn, _self_file, calls, _user_file, _stages = callgrind_summary.parse(path, "Ir")
# step() itself is inlined into its caller in a fat-LTO build; its sub_step (the whole step but
# the commit of the new state) is not.
step = [(cost, fn) for fn, cost in incl_fn.items() if fn in ("strand_sim::step::step", "strand_sim::step::sub_step")]
step_cost = max(step)[0] if step else 0
print(f"{name:16} {steps:6d} steps  step {step_cost / steps:10,.0f} Ir/step  whole run {total / steps:10,.0f} Ir/step")
