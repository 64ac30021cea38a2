"""The examples of examples/python run end to end (small budgets)."""

import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def run(name, *args, cwd):
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)],
                       capture_output=True, text=True, cwd=cwd, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_pycma_drives_evaluate_batch(tmp_path):
    out = run("pycma_robonova.py", 60, tmp_path / "best.json", cwd=tmp_path)
    assert "best fitness" in out and (tmp_path / "best.json").exists()
    import tfswalk

    assert tfswalk.gait.load(str(tmp_path / "best.json")).model == "am"


def test_optuna_drives_evaluate_batch(tmp_path):
    assert "best fitness" in run("optuna_robonova.py", 32, 16, cwd=tmp_path)


def test_the_joint_plot(tmp_path):
    run("plot_joints.py", "learned:robonova-open", tmp_path / "j.png", cwd=tmp_path)
    assert (tmp_path / "j.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_dask_example(tmp_path):
    out = run("dask_local.py", 2, 60, tmp_path / "run", cwd=tmp_path)
    assert "best fitness" in out and (tmp_path / "run" / "best_gait.json").exists()
