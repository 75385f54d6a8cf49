"""An offscreen animation of a physics run through MuJoCo's renderer (OSMesa or EGL).

Without a display set ``MUJOCO_GL=osmesa`` (Debian: ``libosmesa6``) or
``MUJOCO_GL=egl`` before MuJoCo is first imported.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .._scalars import positive
from ..robot import Robot
from ..terrain import Terrain
from .results import PhysicsRun
from .scene import build_scene

__all__ = ["render_frames", "render_gif"]


def render_frames(run: PhysicsRun, robot: Robot, *, terrain: Terrain | None = None,
                  fps: float = 15.0, width: int = 480, height: int = 360,
                  progress: Callable[[int, int], None] | None = None) -> list[np.ndarray]:
    """Render a run's ``qpos`` rows as RGB frames, the camera following the body.

    Parameters
    ----------
    run : PhysicsRun
    robot : Robot
        The robot simulated.
    terrain : callable, optional
        The ground simulated on.
    fps : float, default 15
        Frames per second of simulated time.
    width, height : int, default 480, 360
        Frame size, pixels.
    progress : callable ``(done, total)``, optional
        Called after each frame (``done`` from 0).

    Returns
    -------
    list of ndarray, each shape (height, width, 3), uint8
    """
    import mujoco

    fps = positive(fps, "fps")
    scene = build_scene(robot, terrain=terrain)
    model, data = scene.model, scene.data
    rows = np.unique(np.round(np.arange(0.0, run.t[-1] + 1e-9, 1.0 / fps) / run.dt).astype(int))
    rows = rows[rows < run.t.size]
    camera = mujoco.MjvCamera()
    camera.distance, camera.azimuth, camera.elevation = 0.8, 135.0, -28.0
    renderer = mujoco.Renderer(model, height=height, width=width)
    frames = []
    try:
        for done, k in enumerate(rows):
            data.qpos[:] = run.qpos[k]
            mujoco.mj_forward(model, data)
            camera.lookat[:] = (run.body[k, 0], run.body[k, 1], 0.5 * robot.stand_height)
            renderer.update_scene(data, camera=camera)
            frames.append(renderer.render().copy())
            if progress is not None:
                progress(done, rows.size)
    finally:
        renderer.close()
    return frames


def render_gif(run: PhysicsRun, robot: Robot, path: str, *, terrain: Terrain | None = None,
               fps: float = 15.0, width: int = 480, height: int = 360,
               progress: Callable[[int, int], None] | None = None) -> int:
    """Write a run as an animated GIF (Pillow); returns the number of frames.

    Parameters are those of :func:`render_frames`, and ``path`` the file to write.

    Raises
    ------
    OSError
        If ``path`` cannot be written.
    """
    from PIL import Image

    frames: list[Any] = [Image.fromarray(f) for f in render_frames(
        run, robot, terrain=terrain, fps=fps, width=width, height=height, progress=progress)]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(1000 / fps),
                   loop=0)
    return len(frames)
