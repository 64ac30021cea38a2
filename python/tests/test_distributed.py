"""tfswalk.distributed on a real Dask LocalCluster of 2 workers on 127.0.0.1."""

import json
import os
import signal
import sys
import threading
import time

import tfswalk
import tfswalk.distributed as td
from conftest import CLI
import subprocess

RUN = dict(evals=80, runs=3, seed=4, report_trials=0)


def same_run(a, b):
    assert (a / "checkpoint.json").read_text() == (b / "checkpoint.json").read_text()
    assert (a / "history.csv").read_text() == (b / "history.csv").read_text()


def test_a_run_on_the_cluster_equals_the_local_run(cluster, tmp_path):
    _, client = cluster
    local = tfswalk.optimize(**RUN, out=tmp_path / "local")
    seen = []
    o = td.optimize(**RUN, out=tmp_path / "dask", client=client,
                    on_generation=lambda g, n, best: seen.append((g, n, best)))
    assert o["best_fitness"] == local["best_fitness"]
    assert seen[-1][1] == o["evaluations"] and len(seen) == o["generations"]
    same_run(tmp_path / "local", tmp_path / "dask")


def test_killing_a_worker_in_the_middle_changes_nothing(cluster, tmp_path):
    _, client = cluster
    local = tfswalk.optimize(**RUN, out=tmp_path / "local")
    config = tfswalk.run_config(**RUN, out=str(tmp_path / "dask"))
    inner = td.batch_evaluator(client, config)
    calls, killed = [0], []

    def killer(pids):
        deadline = time.time() + 20
        while time.time() < deadline and not killed:
            busy = [w for w, tasks in client.processing().items() if tasks]
            if busy and busy[0] in pids:
                os.kill(pids[busy[0]], signal.SIGKILL)
                killed.append(busy[0])
                return
            time.sleep(0.001)

    def evaluate(x, first):
        calls[0] += 1
        if calls[0] != 2:
            return inner(x, first)
        t = threading.Thread(target=killer, args=(client.run(os.getpid),))
        t.start()
        try:
            return inner(x, first)
        finally:
            t.join()

    o = tfswalk.optimize(config, evaluate=evaluate)
    assert killed, "no worker was busy to be killed"
    assert killed[0] not in client.scheduler_info()["workers"]
    assert o["best_fitness"] == local["best_fitness"]
    same_run(tmp_path / "local", tmp_path / "dask")
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it for the next tests


def test_an_interrupted_cluster_run_resumes_bit_for_bit(cluster, tmp_path):
    _, client = cluster
    straight = tfswalk.optimize(**RUN, out=tmp_path / "straight")
    half = dict(RUN, evals=40)
    td.optimize(**half, out=tmp_path / "dask", client=client)
    o = td.optimize(**RUN, out=tmp_path / "dask", client=client, resume=True)
    assert o["best_fitness"] == straight["best_fitness"]
    same_run(tmp_path / "straight", tmp_path / "dask")


def test_the_command_line_runs_on_the_cluster_with_dask(cluster, tmp_path):
    c, _ = cluster
    local = tfswalk.optimize(**RUN, out=tmp_path / "local")
    env = dict(os.environ, TFSWALK_PYTHON=sys.executable)
    p = subprocess.run(
        [str(CLI), "optimize", "--evals", "80", "--runs", "3", "--seed", "4", "--report-trials", "0",
         "--out", str(tmp_path / "cli"), "--dask", c.scheduler_address, "--json"],
        capture_output=True, text=True, env=env, timeout=300,
    )
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout.strip().splitlines()[-1])["best_fitness"] == local["best_fitness"]
    same_run(tmp_path / "local", tmp_path / "cli")


def test_the_command_line_names_a_missing_scheduler(tmp_path):
    env = dict(os.environ, TFSWALK_PYTHON=sys.executable)
    p = subprocess.run(
        [str(CLI), "optimize", "--evals", "20", "--out", str(tmp_path / "x"),
         "--dask", "tcp://127.0.0.1:9", "--json"],
        capture_output=True, text=True, env=env, timeout=120,
    )
    assert p.returncode != 0
    assert "cannot connect to a Dask scheduler at tcp://127.0.0.1:9" in p.stderr
    assert not (tmp_path / "x" / "checkpoint.json").exists()


def test_league_evaluation_of_a_population_runs_on_the_workers(cluster):
    """Each worker runs its own rcssservermj (tfswalk rcss evaluate), one walk per task."""
    _, client = cluster
    r = td.rcss_evaluate(["learned:t1", "learned:t1"], client=client, robot="t1", trials=1,
                         program=str(CLI))
    p = subprocess.run([str(CLI), "rcss", "evaluate", "--robot", "t1", "--gait", "learned:t1",
                        "--trials", "1", "--json"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    local = json.loads(p.stdout.strip().splitlines()[-1])
    # The league server is not bit-for-bit across fresh starts (a few millimetres over seconds,
    # a few centimetres over a 20 s walk), so the three plays agree within that scatter.
    for a in (r[0], r[1]):
        assert (a["trials"], a["falls"], a["time_mean"]) == (local["trials"], local["falls"],
                                                             local["time_mean"]), (a, local)
        assert abs(a["x_mean"] - local["x_mean"]) < 0.25, (a, local)
        assert abs(a["y_abs_mean"] - local["y_abs_mean"]) < 0.15, (a, local)
    assert local["falls"] == 0 and local["x_mean"] > 5.0
