"""Off-screen video of a simulation, with a camera that follows the design.

Rendering uses MuJoCo's renderer; on a machine without a display set ``MUJOCO_GL=egl`` (software
Mesa works). Frames are taken at :data:`FPS`; ``.gif`` is written with Pillow, ``.mp4`` with
imageio's bundled ffmpeg.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import mujoco
import numpy as np
from numpy.typing import NDArray

from modcad import naming
from modcad.errors import ModcadError

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration

FPS = 30
SIZE = (480, 640)  # height, width
VIDEO_SUFFIXES = (".mp4", ".gif")


def check_video_path(path: Path) -> None:
    """Refuse, before any work, a video file we could not write."""
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        raise ModcadError(f"video '{path}': choose a file ending in {' or '.join(VIDEO_SUFFIXES)}")
    if not path.resolve().parent.is_dir():
        raise ModcadError(f"video '{path}': folder '{path.resolve().parent}' does not exist")


class Filmable(Protocol):
    """What the recorder reads from a running simulation; a :class:`~modcad.sim.runner.Simulation` is one."""

    @property
    def config(self) -> Configuration: ...

    @property
    def model(self) -> mujoco.MjModel: ...  # the model being stepped (it may be replaced between frames)

    @property
    def data(self) -> mujoco.MjData: ...

    @property
    def root_body(self) -> int: ...  # the root module's body id: the camera follows it

    @property
    def geom_module(self) -> NDArray[Any]: ...  # each geom's module path, "" for the ground and props


class VideoRecorder:
    """Collects frames from a running :class:`~modcad.sim.runner.Simulation` (use as its ``on_step``)."""

    def __init__(self, simulation: Filmable, path: Path) -> None:
        check_video_path(path)
        self.simulation = simulation
        self.path = path
        self.frames: list[NDArray[np.uint8]] = []
        self.model = simulation.model
        self.renderer = mujoco.Renderer(self.model, *SIZE)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        # Frame the whole design as it is placed: far enough to see its largest extent, from a little
        # above its right side (+x; its +y is forward, so a walk crosses the picture), looking at its middle.
        config = simulation.config
        poses = config.kinematics.solve(config.default_state).module_poses[0, :, :3, 3]
        self.offset = poses.mean(axis=0) - poses[config.module_index[config.root]]
        extent = float(np.ptp(poses, axis=0).max()) + 2 * max(t.pitch for t in config.module_types)
        self.camera.distance = max(0.6, 1.4 * extent)
        self.camera.elevation = -15.0
        self.camera.azimuth = 160.0
        self.next_time = 0.0
        self._colour_parts()

    def _colour_parts(self) -> None:
        """Each top-level part in its colour (as in ``modcad render``), tyres dark, plates a shade darker."""
        from modcad.render.palette import part_colours, rgb

        config = self.simulation.config
        colours = {name: rgb(c) for name, c in part_colours(list(config.part_names) or [config.name]).items()}
        model = self.model
        model.vis.headlight.ambient[:] = 0.3  # MuJoCo's default (0.1) leaves the far side of a design black
        model.vis.headlight.diffuse[:] = 0.6
        for g, module in enumerate(self.simulation.geom_module):
            if not module or model.geom_rgba[g, 0] == model.geom_rgba[g, 1]:  # the ground, props, grey tyres
                continue
            base = np.array(colours[naming.top(module) if config.parts else config.name])
            shade = 1.0 if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER else 0.75
            model.geom_rgba[g, :3] = base * shade

    def __call__(self, simulation: object) -> None:
        data = self.simulation.data
        if data.time + 1e-9 < self.next_time:
            return
        self.next_time += 1.0 / FPS
        if self.simulation.model is not self.model:  # the simulation was given a new model (Simulation.bind)
            self.renderer.close()
            self.model = self.simulation.model
            self.renderer = mujoco.Renderer(self.model, *SIZE)
            self._colour_parts()
        self.camera.lookat[:] = data.xpos[self.simulation.root_body] + self.offset
        self.renderer.update_scene(data, self.camera)
        self.frames.append(self.renderer.render().copy())

    def write(self) -> Path:
        if not self.frames:
            raise ModcadError("no frames were recorded")
        if self.path.suffix.lower() == ".gif":
            from PIL import Image

            images = [Image.fromarray(f) for f in self.frames]
            images[0].save(self.path, save_all=True, append_images=images[1:], duration=int(1000 / FPS), loop=0)
        else:
            import imageio.v2 as imageio

            with imageio.get_writer(self.path, fps=FPS, codec="libx264", quality=7, macro_block_size=16) as writer:
                for frame in self.frames:
                    writer.append_data(frame)  # type: ignore[attr-defined]
        self.renderer.close()
        return self.path
