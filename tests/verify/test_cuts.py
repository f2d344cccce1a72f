"""A load model's cuts: one per link below a module's body (a joint, or a rigid link) and one per
connection, made when first asked for, each the same object every time it is asked for."""

from __future__ import annotations

import importlib

import pytest

import modcad.loading as loading

force = importlib.import_module("modcad.verify.force")


@pytest.mark.parametrize("design", ["walkbot", "centaur"])
def test_there_is_a_cut_for_every_link_below_a_body_and_for_every_connection(design: str) -> None:
    config = loading.load(design)
    cuts = force.LoadModel(config).cuts
    below_bodies = sum(len(t.link_names) - 1 for t in config.module_types)
    assert len(cuts) == below_bodies + len(config.connections)
    kinds = [cut.kind for cut in cuts]
    assert kinds == cuts.kinds.tolist()
    assert kinds.count("connector") == len(config.connections)
    # Every connection is cut once, named as it prints; every joint is cut once, named by its path.
    assert sorted(c.name for c in cuts if c.kind == "connector") == sorted(str(c) for c in config.connections)
    assert sorted(c.joint for c in cuts if c.joint) == sorted(config.joints)
    for cut in cuts:
        if cut.kind == "connector":
            assert len(cut.modules) == 2 and cut.face is not None and cut.axis is None
        else:
            assert len(cut.modules) == 1 and cut.face is None and cut.axis is not None


def test_cuts_index_like_a_tuple() -> None:
    cuts = force.LoadModel(loading.load("walkbot")).cuts
    count = len(cuts)
    assert cuts[0] is cuts[0] and cuts[-1] is cuts[count - 1]
    assert cuts[1:4] == (cuts[1], cuts[2], cuts[3])
    assert list(cuts)[5] is cuts[5]
    with pytest.raises(IndexError):
        cuts[count]
    with pytest.raises(IndexError):
        cuts[-count - 1]
