"""Shared fixtures: the SMORES module type and small hand-built configurations."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # off-screen rendering for the video tests; set before MuJoCo loads

import pytest  # noqa: E402

from modcad import Configuration, compose, module_configuration  # noqa: E402
from modcad.modules import ModuleType, load_module_type  # noqa: E402


@pytest.fixture(scope="session")
def smores() -> ModuleType:
    return load_module_type("smores")


@pytest.fixture(scope="session")
def module(smores: ModuleType) -> Configuration:
    return module_configuration(smores)


@pytest.fixture(scope="session")
def pair(module: Configuration) -> Configuration:
    """Two modules, front face of ``a`` to back face of ``b``."""
    return compose({"a": module, "b": module}, [("a.front", "b.back", 0)], name="pair")


@pytest.fixture(scope="session")
def ring(module: Configuration) -> Configuration:
    """Four modules in a square: a loop that closes at zero joint angles."""
    return compose(
        {"m1": module, "m2": module, "m3": module, "m4": module},
        [
            ("m1.right", "m2.left", 0),
            ("m2.front", "m3.back", 0),
            ("m3.left", "m4.right", 0),
            ("m4.back", "m1.front", 0),
        ],
        name="ring",
    )


@pytest.fixture(scope="session", autouse=True)
def _own_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """The studio's thumbnails go to a folder of the test run's, not the user's cache."""
    import os

    os.environ["MODCAD_CACHE"] = str(tmp_path_factory.mktemp("cache"))
