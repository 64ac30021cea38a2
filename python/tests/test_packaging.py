"""The wheel's bundled MuJoCo beside the league package's own mujoco 3.5.0, in one process."""

import subprocess
import sys
from pathlib import Path

import tfswalk

SCRIPT = r"""
import sys
import mujoco                      # the league package's pin: 3.5.0
import rcsssmj                     # the league server's package itself
import tfswalk
assert mujoco.__version__ == "3.5.0", mujoco.__version__
m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
d = mujoco.MjData(m)
mujoco.mj_step(m, d)
s = tfswalk.Evaluator("robonova", runs=1).evaluate("learned:robonova-open", trials=2)
assert s["falls"] == 0 and s["x_mean"] > 1.0, s
maps = open("/proc/self/maps").read()
ours = [l.split()[-1] for l in maps.splitlines() if "libmujoco" in l and "3.17.0" in l]
theirs = [l.split()[-1] for l in maps.splitlines() if "libmujoco" in l and "3.5.0" in l]
assert ours and theirs, (ours, theirs)
print(sorted(set(ours))[0])
"""


def test_the_bundled_library_runs_beside_mujoco_3_5_0():
    p = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    # The wheel (scripts/build-wheel.sh) carries its own copy of the library.
    assert "tfswalk.libs/libmujoco-" in p.stdout, p.stdout


def test_the_package_ships_type_stubs_and_docstrings():
    pkg = Path(tfswalk.__file__).parent
    assert (pkg / "py.typed").exists() and (pkg / "_tfswalk.pyi").exists()
    for obj in (tfswalk.Robot.load, tfswalk.Evaluator.evaluate_batch, tfswalk.Optimizer.ask,
                tfswalk.optimize, tfswalk.gait.sample):
        assert obj.__doc__ and len(obj.__doc__) > 20, obj
