"""Plot a learned walk's joint targets with matplotlib, notebook style.

    python examples/python/plot_joints.py [GAIT] [OUT.png]

GAIT is a preset or a gait file (default learned:robonova-open); the figure shows one gait period
and a bit, every joint of the left leg and arm, as the walk commands them (after the start-up
ramp), and is written to OUT.png (default joints.png).
"""

import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402

import tfswalk  # noqa: E402

name = sys.argv[1] if len(sys.argv) > 1 else "learned:robonova-open"
out = sys.argv[2] if len(sys.argv) > 2 else "joints.png"

g = tfswalk.gait.load(name)
# Past the start-up ramp (3 half-periods), 1.5 periods of the steady walk.
t, q = g.sample(duration=3.0 * g.period, rate=200.0)
steady = t >= 1.5 * g.period
joints = tfswalk.gait.joints()

fig, ax = plt.subplots(figsize=(8, 4.5))
for k, j in enumerate(joints):
    if j.startswith("left_"):
        ax.plot(t[steady], q[steady, k], label=j.removeprefix("left_").replace("_", " "))
ax.set_xlabel("time (s)")
ax.set_ylabel("target (rad)")
ax.set_title(f"{name}: {g.model.upper()} walk, T = {g.period:.3f} s (left side)")
ax.legend(ncol=3, fontsize=8)
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}: {len(joints)} joints, {steady.sum()} samples")
