"""The designs made by rule: their modules, connections and loops counted by hand."""

from __future__ import annotations

from modcad.configuration.generated import chain, lattice


def test_a_chain_joins_each_module_to_the_next() -> None:
    design = chain(4)
    assert design.modules == ("m0", "m1", "m2", "m3")
    assert [(c.face_a, c.face_b, c.offset_deg) for c in design.connections] == [
        ("m0.front", "m1.back", 0),
        ("m1.front", "m2.back", 0),
        ("m2.front", "m3.back", 0),
    ]
    assert not design.kinematics.loop_edges


def test_a_lattice_joins_rows_side_by_side_and_columns_front_to_back() -> None:
    design = lattice(2)
    assert design.modules == ("m0_0", "m0_1", "m1_0", "m1_1")
    assert sorted((c.face_a, c.face_b, c.offset_deg) for c in design.connections) == [
        ("m0_0.front", "m1_0.back", 0),
        ("m0_0.right", "m0_1.left", 0),
        ("m0_1.front", "m1_1.back", 0),
        ("m1_0.right", "m1_1.left", 0),
    ]
    assert len(design.kinematics.loop_edges) == 1


def test_a_lattice_closes_a_loop_in_every_square() -> None:
    design = lattice(3)  # 9 modules, 2 × 3 joins in the rows and as many in the columns: 12 − 8 = 4 loops
    assert design.module_count == 9
    assert len(design.connections) == 12
    assert len(design.kinematics.loop_edges) == 4
