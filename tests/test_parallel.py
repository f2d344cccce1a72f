"""Work on a second core (:mod:`modcad.parallel`): the result is the work's, whether it ran in a forked child
or here; a failure in the child is repeated here and raises; and a long behavior's check gives the same
report with its collision sweep on the second core as without."""

from __future__ import annotations

import os
import sys
import time

import pytest

import modcad.loading as loading
from modcad.parallel import Background, can_fork
from modcad.verify import verify

needs_fork = pytest.mark.skipif(not can_fork(), reason="needs two cores and the fork start method")


@needs_fork
def test_the_child_computes_the_result_in_another_process() -> None:
    background = Background(lambda: (os.getpid(), sum(range(1000))))
    assert background.forked
    pid, total = background.result()
    assert total == 499500
    assert pid != os.getpid()


def test_without_forking_the_work_runs_here(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("modcad.parallel.can_fork", lambda: False)
    background = Background(lambda: os.getpid())
    assert not background.forked
    assert background.result() == os.getpid()


@needs_fork
def test_a_failure_in_the_child_raises_here() -> None:
    calls = []

    def work() -> int:
        calls.append(os.getpid())
        raise ValueError("no such joint")

    background = Background(work)
    with pytest.raises(ValueError, match="no such joint"):
        background.result()
    assert calls == [os.getpid()]  # only the repeat ran here (the child's append was in its own memory)


@needs_fork
def test_closing_before_the_result_stops_the_child() -> None:
    import time

    background = Background(lambda: time.sleep(60))
    background.close()
    with pytest.raises(RuntimeError, match="closed"):
        background.result()


@needs_fork
@pytest.mark.parametrize(("design", "behavior"), [("grasper", "palm.drive"), ("walkbot", "a.grasp")])
def test_a_behavior_check_with_its_sweep_on_the_second_core_is_the_same(
    design: str, behavior: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    config = loading.load(design)
    module = sys.modules["modcad.verify.verify"]
    monkeypatch.setattr(module, "PARALLEL_SAMPLES", 10**12)
    alone = verify(config, behavior, dt=0.002)
    monkeypatch.setattr(module, "PARALLEL_SAMPLES", 1)
    forked = verify(config, behavior, dt=0.002)
    assert any(f.check == "collision" for f in alone.findings)  # the sweep has something to say
    assert forked == alone


@needs_fork
def test_shares_give_every_item_once_to_a_caller_and_its_child() -> None:
    """The parent takes from the front and a child from the back until they meet: between them, every item
    once."""
    from modcad.parallel import Shares

    shares = Shares(50)

    def child() -> list[int]:
        taken = []
        while (k := shares.back()) is not None:
            taken.append(k)
        return taken

    background = Background(child)
    mine = []
    while (k := shares.front()) is not None:
        mine.append(k)
        time.sleep(0.02)  # an item takes a while here, so the child takes its share from the back meanwhile
    theirs = background.result()
    assert mine and theirs  # both took some
    assert sorted(mine + theirs) == list(range(50))
    assert mine == sorted(mine) and theirs == sorted(theirs, reverse=True)


def test_shares_take_nothing_when_the_other_process_holds_the_lock_too_long(monkeypatch: pytest.MonkeyPatch) -> None:
    """Should the other process die while taking an item, nothing more is taken here (the caller does what
    is left), rather than waiting forever."""
    from modcad import parallel

    monkeypatch.setattr(parallel, "LOCK_WAIT", 0.05)
    shares = parallel.Shares(3)
    assert shares.front() == 0
    shares._lock.acquire()  # as a process that died holding it
    assert shares.front() is None and shares.back() is None
    shares._lock.release()
    assert shares.back() == 2 and shares.front() == 1 and shares.front() is None
