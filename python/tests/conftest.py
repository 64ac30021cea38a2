"""Shared fixtures: the checkout, the command line built from it, a Dask LocalCluster."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CLI = Path(os.environ.get("TFSWALK_BIN", ROOT / "target" / "release" / "tfswalk"))


def cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    """Runs the tfswalk binary; fails the test loudly when it is missing."""
    if not CLI.exists():
        pytest.fail(f"{CLI} is missing: build it first (cargo build --release -p tfswalk)")
    return subprocess.run([str(CLI), *args], capture_output=True, text=True, cwd=cwd)


def cli_json(*args: str) -> dict:
    p = cli(*args, "--json")
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of 2 worker processes (1 thread each) bound to 127.0.0.1."""
    from dask.distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
        processes=True,
    ) as c, Client(c) as client:
        client.wait_for_workers(2, timeout=60)
        yield c, client
