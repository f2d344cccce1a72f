"""Algebraic facts, checked by hypothesis.

Composing then computing kinematics equals computing the kinematics of the
parts and joining them at the connection; and a design saved then loaded is
the same design.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import modcad.loading as loading
from modcad import compose
from modcad.transforms import joining_transform, rigid_inverse

SMALL = ["module", "chain3", "car", "puma", "grasper"]


@st.composite
def joined_pairs(draw: st.DrawFn) -> tuple:
    a, b = loading.load(draw(st.sampled_from(SMALL))), loading.load(draw(st.sampled_from(SMALL)))
    face_a = draw(st.sampled_from(a.free_faces))
    face_b = draw(st.sampled_from(b.free_faces))
    offset = draw(st.sampled_from([0, 90, 180, 270]))
    angles = st.floats(-1.5, 1.5, allow_nan=False)
    state_a = np.array(draw(st.lists(angles, min_size=a.joint_count, max_size=a.joint_count)))
    state_b = np.array(draw(st.lists(angles, min_size=b.joint_count, max_size=b.joint_count)))
    return a, b, face_a, face_b, offset, state_a, state_b


def _prefixed(config, instance: str, path: str) -> str:  # noqa: ANN001
    from modcad.configuration.configuration import rename_into

    return rename_into(instance, config, path)


@settings(max_examples=60, deadline=None)
@given(joined_pairs())
def test_compose_then_kinematics_equals_kinematics_then_join(case: tuple) -> None:
    a, b, face_a, face_b, offset, state_a, state_b = case
    whole = compose(
        {"p": a, "q": b},
        [(_prefixed(a, "p", face_a), _prefixed(b, "q", face_b), offset)],
        root=_prefixed(a, "p", a.root),
    )
    fk = whole.forward_kinematics(np.concatenate([state_a, state_b]), placement="root")
    fk_a = a.forward_kinematics(state_a, placement="root")
    fk_b = b.forward_kinematics(state_b, placement="root")
    # Part a is untouched; part b hangs from a's face, flipped and turned by the offset.
    for module, pose in fk_a.items():
        np.testing.assert_allclose(fk[_prefixed(a, "p", module)], pose, atol=1e-9)
    face_in_world = a.face_frames(state_a, placement="root")[face_a]
    face_in_b = b.face_frames(state_b, placement="root")[face_b]
    place_b = face_in_world @ joining_transform(np.deg2rad(offset)) @ rigid_inverse(face_in_b)
    for module, pose in fk_b.items():
        np.testing.assert_allclose(fk[_prefixed(b, "q", module)], place_b @ pose, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(joined_pairs())
def test_saved_and_loaded_is_the_same_design(case: tuple) -> None:
    a, b, face_a, face_b, offset, state_a, _ = case
    state = {f"p.{j}" if not a.is_module else j.replace(a.name, "p", 1): float(v) for j, v in zip(a.joints, state_a)}
    whole = compose({"p": a, "q": b}, [(_prefixed(a, "p", face_a), _prefixed(b, "q", face_b), offset)], name="pair", state=state)
    again = loading.loads(loading.dumps(whole))
    assert again.modules == whole.modules and again.connections == whole.connections
    np.testing.assert_array_equal(again.default_state, whole.default_state)
    assert loading.dumps(again) == loading.dumps(whole)
