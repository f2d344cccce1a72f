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
    faces = {str(c): (c.face_a, c.face_b) for c in config.connections}
    moving = {}  # each joint's moving link, as a global link index
    first_link = 0
    for module, module_type in zip(config.modules, config.module_types, strict=True):
        for number, link in enumerate(module_type.spec.links):
            if link.joint:
                moving[f"{module}.{link.joint}"] = first_link + number
        first_link += len(module_type.link_names)
    for cut in cuts:
        if cut.kind == "connector":
            assert len(cut.modules) == 2 and cut.axis is None
            assert config.faces[cut.face] in faces[cut.name]  # the far side's face is one of the connection's
            assert {config.faces[cut.face].rsplit(".", 1)[0]} <= set(cut.modules)
        else:
            assert len(cut.modules) == 1 and cut.face is None and cut.axis is not None
            if cut.joint:
                assert cut.link == moving[cut.joint] and cut.joint.startswith(cut.modules[0] + ".")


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
