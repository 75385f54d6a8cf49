"""Offscreen animations of a physics run through MuJoCo's renderer (OSMesa or EGL): GIF or MP4.

Without a display set ``MUJOCO_GL=osmesa`` (Debian: ``libosmesa6``) or
``MUJOCO_GL=egl`` before MuJoCo is first imported. GIFs are written with
Pillow; MP4s (H.264, ``yuv420p``, so any player reads them) with
``imageio-ffmpeg``, whose wheel bundles an ffmpeg binary: nothing to install
beside the ``physics`` extra. An MP4 is streamed to ffmpeg a frame at a time,
so a long run is never held in memory, and is about a twentieth the size of
the GIF (see :doc:`/physics`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .._scalars import positive
from ..robot import Robot
from ..terrain import Terrain
from .results import PhysicsRun
from .scene import build_scene

__all__ = ["ANIMATION_SUFFIXES", "render_animation", "render_frames", "render_gif"]

#: File suffixes :func:`render_animation` writes, and the format each stands for.
ANIMATION_SUFFIXES = {".gif": "GIF (Pillow)", ".mp4": "MP4, H.264 (imageio-ffmpeg)"}

Progress = Callable[[int, int], None]


def _frames(run: PhysicsRun, robot: Robot, terrain: Terrain | None, fps: float, width: int,
            height: int, progress: Progress | None) -> Iterator[np.ndarray]:
    """Yield the frames of :func:`render_frames` one at a time (each a fresh array)."""
    import mujoco

    scene = build_scene(robot, terrain=terrain)
    model, data = scene.model, scene.data
    rows = np.unique(np.round(np.arange(0.0, run.t[-1] + 1e-9, 1.0 / fps) / run.dt).astype(int))
    rows = rows[rows < run.t.size]
    camera = mujoco.MjvCamera()
    camera.distance, camera.azimuth, camera.elevation = 0.8, 135.0, -28.0
    renderer = mujoco.Renderer(model, height=height, width=width)
    try:
        for done, k in enumerate(rows):
            data.qpos[:] = run.qpos[k]
            mujoco.mj_forward(model, data)
            camera.lookat[:] = (run.body[k, 0], run.body[k, 1], 0.5 * robot.stand_height)
            renderer.update_scene(data, camera=camera)
            yield renderer.render().copy()
            if progress is not None:
                progress(done, rows.size)
    finally:
        renderer.close()


def render_frames(run: PhysicsRun, robot: Robot, *, terrain: Terrain | None = None,
                  fps: float = 15.0, width: int = 480, height: int = 360,
                  progress: Progress | None = None) -> list[np.ndarray]:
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

    Raises
    ------
    ValueError
        If ``fps`` is not positive.
    """
    fps = positive(fps, "fps")
    return list(_frames(run, robot, terrain, fps, width, height, progress))


def _write_gif(frames: Iterator[np.ndarray], path: str, fps: float) -> int:
    from PIL import Image

    images: list[Any] = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps),
                   loop=0)
    return len(images)


def _write_mp4(frames: Iterator[np.ndarray], path: str, fps: float, width: int,
               height: int) -> int:
    import imageio_ffmpeg

    # macro_block_size=1: the frame is encoded at its own size (even, checked)
    writer = imageio_ffmpeg.write_frames(path, (width, height), fps=fps, codec="libx264",
                                         pix_fmt_out="yuv420p", macro_block_size=1,
                                         ffmpeg_log_level="error")
    writer.send(None)  # start ffmpeg
    count = 0
    try:
        for frame in frames:
            writer.send(np.ascontiguousarray(frame))
            count += 1
    except BrokenPipeError as exc:
        raise OSError(f"ffmpeg could not write {path}") from exc
    finally:
        writer.close()
    return count


def render_animation(run: PhysicsRun, robot: Robot, path: str, *,
                     terrain: Terrain | None = None, fps: float = 15.0, width: int = 480,
                     height: int = 360, progress: Progress | None = None) -> int:
    """Write a run as an animation, its format chosen by the suffix of ``path``.

    ``.gif``: an animated GIF (Pillow), looping; ``.mp4``: H.264 video in
    ``yuv420p`` (imageio-ffmpeg's bundled ffmpeg), played at ``fps``.

    Parameters are those of :func:`render_frames`, and ``path`` the file to write.

    Returns
    -------
    int
        The number of frames written.

    Raises
    ------
    ValueError
        If the suffix of ``path`` is not one of :data:`ANIMATION_SUFFIXES`
        (either case), ``fps`` is not positive, or for an MP4 ``width`` or
        ``height`` is odd (``yuv420p`` halves both).
    OSError
        If ``path`` cannot be written.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise ValueError(f"path must end in {' or '.join(ANIMATION_SUFFIXES)}, got {path!r:.120}")
    fps = positive(fps, "fps")
    if suffix == ".mp4" and (width % 2 or height % 2):
        raise ValueError(f"an MP4's width and height must be even, got {width!r} x {height!r}")
    frames = _frames(run, robot, terrain, fps, width, height, progress)
    if suffix == ".gif":
        return _write_gif(frames, path, fps)
    return _write_mp4(frames, path, fps, width, height)


def render_gif(run: PhysicsRun, robot: Robot, path: str, *, terrain: Terrain | None = None,
               fps: float = 15.0, width: int = 480, height: int = 360,
               progress: Progress | None = None) -> int:
    """Write a run as an animated GIF (Pillow), whatever the suffix; returns the number of frames.

    Parameters are those of :func:`render_frames`, and ``path`` the file to write
    (:func:`render_animation` chooses GIF or MP4 by the suffix).

    Raises
    ------
    ValueError
        If ``fps`` is not positive.
    OSError
        If ``path`` cannot be written.
    """
    fps = positive(fps, "fps")
    return _write_gif(_frames(run, robot, terrain, fps, width, height, progress), path, fps)
