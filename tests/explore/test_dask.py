"""Exploring on Dask: a cluster on loopback gives the same verdicts as this process."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from modcad.errors import ModcadError
from modcad.explore.search import Cluster

EXAMPLES = Path(__file__).parents[2] / "examples"


# Dask's client leaves threads behind in the process that used it, and a process with threads must not
# fork (modcad.parallel then runs its work in place): so the cluster and the client live in a child.
LOOPBACK = """
import json, sys
import modcad
from distributed import LocalCluster
from modcad.errors import ModcadError
from modcad.explore.search import Cluster, combinations, explore, offset_axis

if __name__ == "__main__":
    walkbot = modcad.load("walkbot")
    variants = combinations([offset_axis(walkbot, "b.palm.m1.left"), offset_axis(walkbot, "b.palm.m3.left")])
    here = {o.changes: o for o in explore(walkbot, variants)}
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None)
    try:
        there = explore(walkbot, variants, cluster=Cluster(scheduler=cluster.scheduler_address))
    finally:
        cluster.close()
    try:
        explore(walkbot, [()], cluster=Cluster(scheduler="tcp://127.0.0.1:9"))
        unreachable = None
    except ModcadError as exc:
        unreachable = str(exc)
    print(json.dumps({
        "address": cluster.scheduler_address,
        "checked": len(there),
        "same_variants": {o.changes for o in there} == set(here),
        "same_outcomes": all(o == here[o.changes] for o in there),
        "unreachable": unreachable,
    }))
"""


def test_a_loopback_cluster_gives_the_verdicts_of_this_process(tmp_path: Path) -> None:
    script = tmp_path / "loopback.py"
    script.write_text(LOOPBACK)
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, check=False, timeout=600)
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout.strip().splitlines()[-1])
    assert result["address"].startswith("tcp://127.0.0.1:")
    assert result["checked"] == 16 and result["same_variants"] and result["same_outcomes"]
    assert result["unreachable"].startswith("cannot reach the Dask scheduler at tcp://127.0.0.1:9")


def test_a_cluster_is_workers_or_a_scheduler_not_both() -> None:
    with pytest.raises(ModcadError, match="not both"):
        Cluster(workers=2, scheduler="tcp://127.0.0.1:9")
    with pytest.raises(ModcadError, match="at least 1"):
        Cluster(workers=0)


@pytest.mark.slow
def test_modcad_explore_on_a_scheduler_and_workers_started_by_dask(tmp_path: Path) -> None:
    """`dask scheduler` and two `dask worker`s on loopback. The legs-up walkbot's two finger joins, each at
    its four offsets: 16 variants, none valid (an offset only turns a straight leg about its own axis). The
    flipped walkbot's (fingers joined at 180°): 16 variants, one valid (both at 0°: both hips close)."""
    dask = shutil.which("dask", path=str(Path(sys.executable).parent))
    assert dask, "the dask command comes with distributed"
    scheduler_file = tmp_path / "scheduler.json"
    processes = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(scheduler_file)]
        )
    ]
    try:
        for _ in range(200):
            if scheduler_file.exists() and scheduler_file.read_text().strip():
                break
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        processes += [
            subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"])
            for _ in range(2)
        ]
        args = [
            "explore",
            str(EXAMPLES / "walkbot_legs_up.yaml"),
            "--offset",
            "b.palm.m1.right",
            "--offset",
            "b.palm.m3.right",
        ]
        run = subprocess.run(
            [sys.executable, "-m", "modcad", *args, "--scheduler", address, "--json"], capture_output=True, text=True, check=False
        )
        assert run.returncode == 1, run.stderr  # none valid
        result = json.loads(run.stdout)
        assert result["checked"] == 16 and result["valid"] == 0 and result["best"] is None
        offsets = ["--offset", "b.palm.m1.left", "--offset", "b.palm.m3.left"]
        turned = subprocess.run(
            [sys.executable, "-m", "modcad", "explore", str(EXAMPLES / "walkbot_flipped_legs.yaml"), *offsets]
            + ["--scheduler", address, "--json"],
            capture_output=True,
            text=True,
            check=False,
        )
        assert turned.returncode == 0, turned.stderr
        space = json.loads(turned.stdout)  # 4 × 4 offsets of b's fingers: only both at 0° close both hips
        assert space["checked"] == 16 and space["valid"] == 1
        assert space["best"]["changes"] == {"b.palm.m1.left": 0.0, "b.palm.m3.left": 0.0}
        assert [v["valid"] for v in space["variants"]].count(True) == 1
        walkbot = subprocess.run(
            [sys.executable, "-m", "modcad", "explore", "walkbot", "--offset", "b.palm.m1.left", "--offset", "b.palm.m3.left"]
            + ["--scheduler", address, "--json", "-o", str(tmp_path / "best.yaml"), "--plot", str(tmp_path / "space.png")],
            capture_output=True,
            text=True,
            check=False,
        )
        assert walkbot.returncode == 0, walkbot.stderr
        found = json.loads(walkbot.stdout)
        assert found["checked"] == 16 and found["valid"] >= 1 and found["best"]["valid"]
        assert (tmp_path / "best.yaml").is_file() and (tmp_path / "space.png").stat().st_size > 10_000
    finally:
        for process in processes:
            process.terminate()
        for process in processes:
            process.wait(timeout=30)
