"""The cyclic garbage collector is paused while a design is composed (or made by rule), while its models are
built and while one state of it is checked, and back as it was after them."""

from __future__ import annotations

import gc
import threading

import pytest

from modcad import compose, module_configuration
from modcad.collector import collector_paused
from modcad.errors import ModcadError
from modcad.modules import load_module_type


def test_paused_inside_nested_pauses_and_back_after_the_last() -> None:
    assert gc.isenabled()
    with collector_paused():
        assert not gc.isenabled()
        with collector_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # the outer pause is still open
    assert gc.isenabled()


def test_a_collector_that_was_off_stays_off() -> None:
    gc.disable()
    try:
        with collector_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_pauses_from_two_threads_end_with_the_last() -> None:
    inside, release = threading.Event(), threading.Event()

    def other() -> None:
        with collector_paused():
            inside.set()
            release.wait(5)

    thread = threading.Thread(target=other)
    thread.start()
    inside.wait(5)
    with collector_paused():
        pass
    assert not gc.isenabled()  # the other thread's pause is still open
    release.set()
    thread.join(5)
    assert gc.isenabled()


def test_compose_pauses_the_collector_and_restores_it_after_an_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import modcad.configuration.configuration as configuration

    module = module_configuration(load_module_type())
    seen = []
    taken = configuration.as_connection

    def noting(item):  # noqa: ANN001, ANN202  # each connection compose takes: is the collector on?
        seen.append(gc.isenabled())
        return taken(item)

    monkeypatch.setattr(configuration, "as_connection", noting)
    compose([("a", module), ("b", module)], [("a.front", "b.back", 0)])
    assert seen == [False] and gc.isenabled()
    with pytest.raises(ModcadError):
        compose([("a", module)], [("a.front", "nothing.back", 0)])
    assert gc.isenabled()


def test_a_designs_models_and_a_state_check_run_with_the_collector_paused_a_behavior_check_with_it_on(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A state's check is bounded work; a behavior's samples are not, so its check lets the collector run."""
    import importlib

    verify_module = importlib.import_module("modcad.verify.verify")
    module = module_configuration(load_module_type())
    design = compose([("a", module), ("b", module)], [("a.front", "b.back", 0)])
    seen: dict[str, bool] = {}
    built, checked, run = verify_module.CollisionModel, verify_module.collision_findings_for_state, verify_module._verify_run

    def building(config):  # noqa: ANN001, ANN202
        seen["building"] = gc.isenabled()
        return built(config)

    def checking(*args):  # noqa: ANN002, ANN202
        seen["checking"] = gc.isenabled()
        return checked(*args)

    def running(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        seen["running"] = gc.isenabled()
        return run(*args, **kwargs)

    monkeypatch.setattr(verify_module, "CollisionModel", building)
    monkeypatch.setattr(verify_module, "collision_findings_for_state", checking)
    monkeypatch.setattr(verify_module, "_verify_run", running)
    verify_module.verify(design)
    assert seen == {"building": False, "checking": False} and gc.isenabled()
    spinning = compose(  # a new design (its models not built yet) with a behavior of its own
        [("a", module), ("b", module)], [("a.front", "b.back", 0)], behaviors={"roll": "spin(a.left, 138deg/s, for=1s)"}
    )
    seen.clear()
    verify_module.verify(spinning, "roll")
    assert seen == {"building": False, "running": True} and gc.isenabled()


def test_designs_made_by_rule_are_made_with_the_collector_paused(monkeypatch: pytest.MonkeyPatch) -> None:
    import modcad.configuration.generated as generated

    seen = []
    taken = generated.compose

    def noting(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        seen.append(gc.isenabled())
        return taken(*args, **kwargs)

    monkeypatch.setattr(generated, "compose", noting)
    generated.chain(3)
    generated.lattice(2)
    assert seen == [False, False] and gc.isenabled()
