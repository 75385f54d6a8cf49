"""Ground height models for the gait planner and the simulation.

A terrain is any vectorised callable ``height(x, y) -> z`` in the world frame
(metres): ``x`` and ``y`` are arrays of one shape (or broadcastable), the result
has their broadcast shape. The helpers here build the common ones; a user's own
function of the same form works anywhere a terrain is taken.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._scalars import integer, non_negative, positive, real
from .limits import MAX_GRID_POINTS

__all__ = ["Terrain", "flat", "heightfield", "incline", "is_flat", "random_blocks"]

#: The type of a terrain: ``height(x, y) -> z``, vectorised.
Terrain = Callable[[Any, Any], np.ndarray]


class _Flat:
    def __init__(self, height: float) -> None:
        self.height = height

    def __call__(self, x: Any, y: Any) -> np.ndarray:
        return np.full(np.broadcast_shapes(np.shape(x), np.shape(y)), self.height)

    def __repr__(self) -> str:
        return f"flat(height={self.height})"


class _Incline:
    def __init__(self, grade: float, direction: float, height: float) -> None:
        self.grade, self.direction, self.height = grade, direction, height
        self._gx = grade * math.cos(direction)
        self._gy = grade * math.sin(direction)

    def __call__(self, x: Any, y: Any) -> np.ndarray:
        return self.height + self._gx * np.asarray(x, dtype=float) + self._gy * np.asarray(
            y, dtype=float
        )

    def __repr__(self) -> str:
        return f"incline(grade={self.grade}, direction={self.direction})"


class _Heightfield:
    def __init__(self, heights: np.ndarray, cell: float, origin: tuple[float, float]) -> None:
        self.heights, self.cell, self.origin = heights, cell, origin

    def __call__(self, x: Any, y: Any) -> np.ndarray:
        nx, ny = self.heights.shape
        # nearest cell, the grid's edge cells beyond it; floor keeps block tops flat
        fi = np.floor((np.asarray(x, dtype=float) - self.origin[0]) / self.cell)
        fj = np.floor((np.asarray(y, dtype=float) - self.origin[1]) / self.cell)
        unknown = np.isnan(fi) | np.isnan(fj)
        i = np.clip(np.where(unknown, 0.0, fi), 0, nx - 1).astype(np.intp)
        j = np.clip(np.where(unknown, 0.0, fj), 0, ny - 1).astype(np.intp)
        return np.where(unknown, np.nan, self.heights[i, j])

    def __repr__(self) -> str:
        return (f"heightfield(<{self.heights.shape[0]}x{self.heights.shape[1]}>, "
                f"cell={self.cell}, origin={self.origin})")


def flat(height: float = 0.0) -> Terrain:
    """Build level ground.

    Parameters
    ----------
    height : float, default 0.0
        Ground height, metres.

    Returns
    -------
    terrain : callable ``height(x, y) -> z``
    """
    return _Flat(real(height, "height"))


def is_flat(terrain: Any, height: float | None = 0.0) -> bool:
    """Whether ``terrain`` is :func:`flat` ground (at ``height``, or any with None).

    The gait planner takes a short path on flat ground at ``z = 0``; a user's
    own callable is never taken to be flat, even if it returns a constant.

    Examples
    --------
    >>> from pentapod_kin import terrain
    >>> terrain.is_flat(terrain.flat()), terrain.is_flat(terrain.flat(0.1))
    (True, False)
    """
    return isinstance(terrain, _Flat) and (height is None or terrain.height == height)


def incline(grade: float, direction: float = 0.0, height: float = 0.0) -> Terrain:
    """Build a plane rising ``grade`` metres per metre towards ``direction``.

    Parameters
    ----------
    grade : float
        Rise over run: 0.10 is the report's 10% incline.
    direction : float, default 0.0
        Heading of steepest ascent, radians from the world x axis.
    height : float, default 0.0
        Ground height at the world origin, metres.

    Returns
    -------
    terrain : callable ``height(x, y) -> z``
    """
    return _Incline(real(grade, "grade"), real(direction, "direction"),
                    real(height, "height"))


def heightfield(heights: ArrayLike, cell: float, origin: Sequence[float] = (0.0, 0.0)) -> Terrain:
    """Build ground of flat-topped square cells on a grid (blocks, steps, rough ground).

    Parameters
    ----------
    heights : array-like, shape (nx, ny)
        ``heights[i, j]`` is the height of the cell whose x index is ``i`` and y
        index is ``j``, metres.
    cell : float
        Side of each square cell, metres.
    origin : (float, float), default (0, 0)
        World ``(x, y)`` of the outer corner of cell ``(0, 0)``.

    Returns
    -------
    terrain : callable ``height(x, y) -> z``
        The height of the cell a point falls in; outside the grid, that of the
        nearest edge cell.
    """
    try:
        h = np.array(heights, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"heights must be a 2-D real array, got {heights!r:.60}") from None
    if h.ndim != 2 or h.size == 0:
        raise ValueError(f"heights must be a non-empty 2-D array, got shape {h.shape}")
    if not np.isfinite(h).all():
        raise ValueError("heights must be finite")
    side = real(cell, "cell")
    if side <= 0:
        raise ValueError(f"cell must be positive, got {cell!r}")
    try:
        ox, oy = (real(v, "origin") for v in origin)
    except TypeError:
        raise ValueError(f"origin must be a pair (x, y), got {origin!r}") from None
    h.flags.writeable = False
    return _Heightfield(h, side, (ox, oy))


def random_blocks(
    max_height: float = 0.02,
    cell: float = 0.05,
    extent: float = 2.0,
    fill: float = 0.5,
    seed: int = 0,
) -> Terrain:
    """Build rough ground: randomly placed flat-topped blocks on level ground.

    Parameters
    ----------
    max_height : float, default 0.02
        Tallest block, metres (heights are uniform in ``[0, max_height]``).
    cell : float, default 0.05
        Side of each block, metres.
    extent : float, default 2.0
        The grid covers ``[-extent, extent]`` in x and y, metres.
    fill : float, default 0.5
        Fraction of the cells that hold a block.
    seed : int, default 0
        Seed of the random generator, so a terrain can be rebuilt exactly.

    Returns
    -------
    terrain : callable ``height(x, y) -> z``
        A :func:`heightfield`.

    Raises
    ------
    ValueError
        If an option is not finite, out of range, or the grid would hold more
        than :data:`~pentapod_kin.limits.MAX_GRID_POINTS` cells.
    """
    max_height = non_negative(max_height, "max_height")
    cell, extent = positive(cell, "cell"), positive(extent, "extent")
    fill = real(fill, "fill", low=0.0, high=1.0)
    n = int(math.ceil(2 * extent / cell))
    if n * n > MAX_GRID_POINTS:
        raise ValueError(f"extent / cell must give at most {MAX_GRID_POINTS} cells, got "
                         f"{extent:g} / {cell:g}: {n} x {n}")
    rng = np.random.default_rng(integer(seed, "seed", low=0))
    heights = rng.uniform(0.0, max_height, size=(n, n)) * (rng.uniform(size=(n, n)) < fill)
    return heightfield(heights, cell, (-extent, -extent))
