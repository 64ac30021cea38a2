"""The package's objects against the command line and against bad input."""

import json
import threading

import numpy as np
import pytest

import tfswalk
from conftest import ROOT, cli, cli_json


def random_points(robot, model, n, seed=0):
    lo, hi = robot.bounds(model)
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, len(lo)))


def test_robot_load_and_its_figures():
    r = tfswalk.Robot.load("robonova")
    assert r.name == "robonova" and r.dof > 12 and r.mass > 0
    assert r.control_period > 0 and len(r.joints) == 12
    assert set(tfswalk.bundled_robots()) >= {"robonova", "nao", "t1", "k1"}
    lo, hi = r.bounds("am")
    assert len(lo) == len(tfswalk.gait.model_params("am")) and (lo < hi).all()
    desc = tfswalk.Robot.load(str(ROOT / "robots" / "robonova" / "robonova.toml"))
    assert desc.dof == r.dof


def test_gait_sample_equals_the_command_lines(tmp_path):
    g = tfswalk.gait.load("learned:robonova-open")
    t, q = tfswalk.gait.sample(g, duration=1.0, rate=50.0)
    out = tmp_path / "j.csv"
    p = cli("gait", "sample", "learned:robonova-open", "--duration", "1", "--rate", "50", "--out", str(out))
    assert p.returncode == 0, p.stderr
    lines = out.read_text().splitlines()
    assert lines[0].split(",")[1:] == tfswalk.gait.joints()
    table = np.array([[float(v) for v in row.split(",")] for row in lines[1:]])
    assert table.shape == (len(t), 13)
    np.testing.assert_allclose(table[:, 0], t, atol=5e-7)
    np.testing.assert_allclose(table[:, 1:], q, atol=5e-7)
    assert g.model == "am" and g.period > 0
    x = g.to_vector()
    assert tfswalk.gait.from_vector("am", x, knee=g.knee).params == g.params


def test_evaluate_equals_tfswalk_evaluate():
    ev = tfswalk.Evaluator("robonova")
    s = ev.evaluate("learned:robonova-open", trials=4, seed=2)
    c = cli_json("evaluate", "--robot", "robonova", "--gait", "learned:robonova-open", "--trials", "4", "--seed", "2")
    stats = c.get("stats", c)
    assert s["x_mean"] == stats["x_mean"] and s["falls"] == stats["falls"]
    assert s["fitness_mean"] == stats["fitness_mean"]
    assert s["x"].shape == (4,)


def test_ask_tell_and_optimize_equal_tfswalk_optimize_bit_for_bit(tmp_path):
    """The same seed and noise indices give the command line's best fitness exactly."""
    c = cli_json("optimize", "--evals", "60", "--runs", "1", "--seed", "3", "--report-trials", "0",
                 "--out", str(tmp_path / "cli"))
    o = tfswalk.optimize(evals=60, runs=1, seed=3, report_trials=0, out=tmp_path / "py")
    assert o["best_fitness"] == c["best_fitness"]
    assert (tmp_path / "cli" / "checkpoint.json").read_text() == (tmp_path / "py" / "checkpoint.json").read_text()
    robot = tfswalk.Robot.load("robonova")
    ev = tfswalk.Evaluator(robot, runs=1, threads=1)
    opt = tfswalk.Optimizer.for_robot(robot, "am", algo="pso", seed=3)
    n = 0
    while n < 60:
        x = opt.ask()
        opt.tell(x, ev.evaluate_batch(x, "am", seed=3, first_index=n))
        n += len(x)
    assert opt.best[1] == c["best_fitness"]


def test_the_nao_gets_the_command_lines_optimizer_settings(tmp_path):
    c = tfswalk.run_config(robot="nao", model="cm")
    assert c["optimizer"]["algo"] == "pso"
    assert c["optimizer"]["particles"] == json.loads(tfswalk.Robot.load("nao").optimizer_settings("pso"))["particles"]
    c = tfswalk.run_config(robot="robonova", algo="cmaes", optimizer={"algo": "cmaes", "sigma0": 0.1})
    assert c["optimizer"] == {"algo": "cmaes", "sigma0": 0.1}


def test_optimizer_state_round_trips_and_continues_bit_for_bit():
    robot = tfswalk.Robot.load("robonova")
    ev = tfswalk.Evaluator(robot, runs=1)
    a = tfswalk.Optimizer.for_robot(robot, "am", algo="cmaes", seed=5)
    x = a.ask()
    a.tell(x, ev.evaluate_batch(x, "am", seed=5))
    b = tfswalk.Optimizer.from_json(a.to_json())
    assert (a.ask() == b.ask()).all()
    assert a.best[1] == b.best[1] and a.algo == "cmaes"


def test_statistics_per_run():
    robot = tfswalk.Robot.load("robonova")
    ev = tfswalk.Evaluator(robot, runs=2)
    x = np.vstack([tfswalk.gait.load("learned:robonova-open").to_vector(), random_points(robot, "am", 1)])
    f, st = ev.evaluate_batch(x, "am", seed=1, first_index=0, knee="smooth", statistics=True)
    assert st["x"].shape == (2, 2) and st["fell"].shape == (2, 2)
    assert (f == ev.evaluate_batch(x, "am", 1, 0, knee="smooth")).all()
    assert (f != ev.evaluate_batch(x, "am", 1, 0)).any()  # the printed knee plays differently
    assert st["x"][0].mean() > 1.0


def test_the_gil_is_released_while_walks_run():
    robot = tfswalk.Robot.load("robonova")
    ev = tfswalk.Evaluator(robot, runs=3, threads=1)
    x = np.tile(tfswalk.gait.load("learned:robonova-open").to_vector(), (8, 1))
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        before = count[0]
        ev.evaluate_batch(x, "am", knee="smooth")
        during = count[0] - before
    finally:
        stop.set()
        t.join()
    # With the GIL held for the whole call the other thread would not run at all.
    assert during > 10_000, during


@pytest.mark.parametrize(
    "x, message",
    [
        (np.zeros(9), "must be 2-D"),
        (np.zeros((2, 3)), "needs 9 columns"),
        (np.array([[0.0] * 8 + [np.nan]]), "coordinate 8 = NaN"),
        ([["a"] * 9], "not an array of numbers"),
    ],
)
def test_bad_batches_raise_value_errors(x, message):
    ev = tfswalk.Evaluator("robonova", runs=1)
    with pytest.raises(ValueError, match=message):
        ev.evaluate_batch(x, "am")


def test_bad_input_raises_the_command_lines_messages(tmp_path):
    with pytest.raises(ValueError, match="unknown robot 'nosuch'"):
        tfswalk.Robot.load("nosuch")
    p = cli("evaluate", "--robot", "nosuch", "--gait", "learned:robonova-open")
    assert p.returncode != 0 and "unknown robot 'nosuch'" in p.stderr
    with pytest.raises(ValueError, match="unknown walking model 'zz'"):
        tfswalk.Evaluator("robonova").evaluate_batch(np.zeros((1, 9)), "zz")
    with pytest.raises(ValueError, match="sigma0 = -1: must be a positive number"):
        tfswalk.Optimizer("cmaes", np.zeros(2), np.ones(2), settings='{"sigma0": -1}')
    with pytest.raises(ValueError, match="unknown field `evalz`"):
        tfswalk.optimize(evalz=3, out=tmp_path / "x")
    with pytest.raises(ValueError, match="runs"):
        tfswalk.Evaluator("robonova", runs=0)
    with pytest.raises(ValueError, match="is neither a file nor a preset"):
        tfswalk.gait.load("nosuch:walk")
    ev = tfswalk.Evaluator("robonova", runs=1)
    opt = tfswalk.Optimizer("pso", np.zeros(9), np.ones(9))
    with pytest.raises(ValueError, match="fitness: 1 values for 20 points"):
        opt.tell(opt.ask(), np.zeros(1))
    with pytest.raises(ValueError, match="NaN"):
        x = opt.ask()
        opt.tell(x, np.full(len(x), np.nan))
    del ev


def test_a_python_exception_in_evaluate_comes_back_as_itself(tmp_path):
    class Boom(RuntimeError):
        pass

    def evaluate(x, first):
        raise Boom("cluster gone")

    with pytest.raises(Boom, match="cluster gone"):
        tfswalk.optimize(evals=40, runs=1, report_trials=0, out=tmp_path / "r", evaluate=evaluate)
    # Nothing was told: the run resumes from its (empty) start.
    o = tfswalk.optimize(evals=40, runs=1, report_trials=0, out=tmp_path / "fresh")
    assert o["evaluations"] == 40


def test_replay_writes_a_page(tmp_path):
    r = tfswalk.replay("learned:robonova-open", tmp_path / "w.html", seconds=2.0)
    assert (tmp_path / "w.html").stat().st_size > 10_000
    assert r["lanes"][0]["gait"] and not r["lanes"][0]["fell"]
    with pytest.raises(ValueError, match="must end in .html, .gif or .mp4"):
        tfswalk.replay("learned:robonova-open", tmp_path / "w.txt")


def test_a_course_from_python_equals_the_command_lines():
    path = str(ROOT / "courses" / "mixed.toml")
    r = tfswalk.course(path, robot="nao", walk="omni:nao", trials=2)
    c = cli_json("course", "--robot", "nao", "--walk", "omni:nao", "--course", path, "--trials", "2")
    assert r["summary"] == c["summary"]
    assert r["summary"]["completed"] == 2
    assert len(r["trials"][0]["path"]) > 100
    with pytest.raises(ValueError, match="neither an omni walk file nor a preset"):
        tfswalk.course(path, robot="nao", walk="omni:nosuch")
