"""docs/PYTHON.md's worked example: a run folder's best jump, the centre of mass and the
activations, drawn with matplotlib. Writes docs/img/python_fish.png:

    jump optimize fish --out runs/fish-head-seed1      # or jump.optimize(..., out=...)
    python tools/docs/python_example.py runs/fish-head-seed1 docs/img/python_fish.png
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import jump  # noqa: E402

folder, png = sys.argv[1], sys.argv[2]

# --- the example, as docs/PYTHON.md shows it ---
run = jump.RunFolder(folder)
t = run.trajectory()  # the best rollout replayed: numpy arrays, one row per state
measure = run.settings["jump"]["measure"]

fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.4))
top.plot(t.time, t.com[:, 1], label="centre of mass")
top.plot(t.time, t.measure[:, 1], label=f"measured point ({measure})")
top.fill_between(t.time, 0, 1, where=t.phase != "stance", transform=top.get_xaxis_transform(),
                 color="tab:green", alpha=0.15, label="off the ground")
top.set_ylabel("height (m)")
top.legend(loc="upper left")
top.set_title(f"{run.model.name}: flight height {run.result['flight_height_m']:.3f} m, "
              f"takeoff at {run.result['takeoff_time_s']:.3f} s")
for k, muscle in enumerate(t.muscles):
    bottom.plot(t.time, t.activations[:, k], label=muscle)
bottom.set_xlabel("time (s)")
bottom.set_ylabel("activation")
bottom.legend(ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.3), fontsize="small", frameon=False)
fig.tight_layout()
fig.savefig(png, dpi=72)
