"""compose(): counts and order, and every composition error with its message."""

from __future__ import annotations

import re

import pytest

from modcad import Configuration, compose
from modcad.errors import (
    CompositionError,
    DisconnectedError,
    DuplicateNameError,
    FaceInUseError,
    OffsetError,
    SelfConnectionError,
    UnknownFaceError,
    UnknownJointError,
    UnknownModuleError,
    UnknownPartError,
)


def test_counts_names_and_order(module: Configuration, pair: Configuration) -> None:
    assert module.order == 0 and module.module_count == 1 and module.joint_count == 4
    assert module.joints == ("module.left", "module.right", "module.pan", "module.tilt")
    assert pair.order == 1 and pair.modules == ("a", "b") and pair.joint_count == 8
    nested = compose({"x": pair, "y": module}, [("x.b.front", "y.back", 0)], name="nested")
    assert nested.order == 2
    assert nested.modules == ("x.a", "x.b", "y")
    assert [str(c) for c in nested.connections] == ["x.a.front : x.b.back (0 deg)", "x.b.front : y.back (0 deg)"]
    assert nested.root == "x.a"
    assert "x.a.front" not in nested.free_faces and "y.front" in nested.free_faces


def test_state_of_parts_is_renamed_and_overridden(module: Configuration) -> None:
    inner = compose({"a": module, "b": module}, [("a.front", "b.back", 0)], state={"a.tilt": 0.5, "b.pan": 0.25})
    outer = compose({"p": inner, "q": module}, [("p.b.front", "q.back", 0)], state={"p.a.tilt": 0.1})
    assert outer.state_mapping == {"p.a.tilt": 0.1, "p.b.pan": 0.25}
    assert outer.default_state[outer.joint_index["p.b.pan"]] == 0.25


def _raises(
    error: type[Exception], message: str, parts: dict[str, Configuration], connections: list, **kw: object
) -> CompositionError:
    with pytest.raises(error, match=re.escape(message)) as info:
        compose(parts, connections, name="test", **kw)
    assert isinstance(info.value, CompositionError)
    return info.value


def test_unknown_part(module: Configuration) -> None:
    error = _raises(
        UnknownPartError,
        "connection face 'c.front': 'test' has no part 'c'; parts are a, b",
        {"a": module, "b": module},
        [("a.front", "c.front", 0)],
    )
    assert error.field == ("connections", 0)


def test_unknown_module(pair: Configuration, module: Configuration) -> None:
    _raises(
        UnknownModuleError,
        "'test' has no module 'p.c' (face 'p.c.front'); modules are p.a, p.b, q",
        {"p": pair, "q": module},
        [("p.c.front", "q.back", 0)],
    )


def test_unknown_face(module: Configuration) -> None:
    _raises(
        UnknownFaceError,
        "module 'a' has no face 'top'; faces are back, front, left, right",
        {"a": module, "b": module},
        [("a.top", "b.back", 0)],
    )


def test_face_already_used_inside_a_part(pair: Configuration, module: Configuration) -> None:
    _raises(
        FaceInUseError,
        "face 'p.a.front' is already joined inside part 'p' by a.front : b.back (0 deg); "
        "free faces of 'p' are p.a.back, p.a.left, p.a.right, p.b.front, p.b.left, p.b.right",
        {"p": pair, "q": module},
        [("p.a.front", "q.back", 0)],
    )


def test_face_used_twice(module: Configuration) -> None:
    error = _raises(
        FaceInUseError,
        "face 'a.front' is used by two connections: a.front : b.back (0 deg) and a.front : c.back (0 deg)",
        {"a": module, "b": module, "c": module},
        [("a.front", "b.back", 0), ("a.front", "c.back", 0)],
    )
    assert error.field == ("connections", 1)


def test_joining_a_part_to_itself(pair: Configuration, module: Configuration) -> None:
    _raises(
        SelfConnectionError,
        "connection p.a.back : p.b.front joins part 'p' to itself",
        {"p": pair, "q": module},
        [("p.a.back", "p.b.front", 0)],
    )


def test_offset_not_allowed(module: Configuration) -> None:
    _raises(
        OffsetError,
        "connection a.front : b.back: offset 45 deg is not allowed; offsets are 0, 90, 180, 270",
        {"a": module, "b": module},
        [("a.front", "b.back", 45)],
    )


def test_offset_equal_modulo_360_is_allowed(module: Configuration) -> None:
    assert compose({"a": module, "b": module}, [("a.front", "b.back", -90)]).module_count == 2


def test_duplicate_instance_names(module: Configuration) -> None:
    _raises(
        DuplicateNameError,
        "two parts are named 'a'; instance names must be unique",
        [("a", module), ("a", module)],
        [("a.front", "a.back", 0)],
    )


def test_instance_name_must_be_an_identifier(module: Configuration) -> None:
    _raises(DuplicateNameError, "part name '1st' is not an identifier", {"1st": module}, [])


def test_disconnected_parts(module: Configuration) -> None:
    _raises(
        DisconnectedError,
        "parts c of 'test' are not connected to part 'a'; add a connection that joins them",
        {"a": module, "b": module, "c": module},
        [("a.front", "b.back", 0)],
    )


def test_unknown_joint_in_state(module: Configuration) -> None:
    error = _raises(
        UnknownJointError,
        "module 'a' has no joint 'elbow'; joints are left, pan, right, tilt",
        {"a": module, "b": module},
        [("a.front", "b.back", 0)],
        state={"a.elbow": 1.0},
    )
    assert error.field == ("state", "a.elbow")


def test_unknown_root(module: Configuration) -> None:
    _raises(
        UnknownModuleError,
        "root 'z' is not a module of 'test'; modules are a, b",
        {"a": module, "b": module},
        [("a.front", "b.back", 0)],
        root="z",
    )


def test_no_parts() -> None:
    _raises(CompositionError, "'test' needs at least one part", {}, [])


def test_a_failed_compose_changes_nothing(pair: Configuration, module: Configuration) -> None:
    before = (pair.connections, pair.used_faces.copy(), pair.modules)
    with pytest.raises(FaceInUseError):
        compose({"p": pair, "q": module}, [("p.b.front", "q.back", 0), ("p.a.front", "q.front", 0)])
    assert (pair.connections, pair.used_faces, pair.modules) == before
    assert "p.b.front" not in {f for c in pair.connections for f in (c.face_a, c.face_b)}
