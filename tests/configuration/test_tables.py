"""A design's derived tables: the module types' numbers, per joint, link and connection, made once."""

from __future__ import annotations

import math

import numpy as np
import pytest

import modcad


def test_the_centaurs_tables_hold_the_module_numbers_per_joint_link_and_connection() -> None:
    centaur = modcad.load("centaur")
    tables = centaur.tables
    assert tables is centaur.tables  # computed once
    tilt, wheel, pan = (centaur.joint_index[j] for j in ("arm.f1.m1.tilt", "body.a.palm.m2.left", "front.pan"))
    np.testing.assert_allclose(tables.joint_limits[tilt], np.radians([-90, 90]))
    assert tables.joint_lower[wheel] == -math.inf and tables.joint_upper[wheel] == math.inf  # a wheel turns on
    assert tables.max_torque[tilt] == pytest.approx(2.3) and tables.max_torque[pan] == pytest.approx(1.4)
    assert tables.max_torque[wheel] == pytest.approx(1.2)
    assert len(tables.max_speed) == centaur.joint_count == 116
    # Links module by module: five links of a SMORES module, 0.558 kg in all.
    assert tables.link_start[-1] == 29 * 5 and tables.mass == pytest.approx(29 * 0.558)
    assert tables.module_link_masses(3).sum() == pytest.approx(0.558)
    np.testing.assert_allclose(tables.connector_limits, np.tile([89.0, 40.0, 3.0], (len(centaur.connections), 1)))
