"""Sweeps over a grid of designs, in-process or on Dask, and their Pareto front.

A sweep varies fields of a base :class:`~pentapod_kin.Robot` over a grid and
measures each design with :func:`~pentapod_kin.design.design_metrics`. On
Dask, chunks of designs go to the workers through :func:`_evaluate`, a
module-level function so that it pickles by reference.
"""

from __future__ import annotations

import itertools
import math
import sys
from collections.abc import Mapping, Sequence
from typing import Any, TextIO

import numpy as np
from numpy.typing import ArrayLike
from tqdm import tqdm

from .._arrays import check_robot
from .._scalars import integer
from ..limits import MAX_SWEEP_DESIGNS
from ..robot import Robot
from .metrics import (
    DEFAULT_DT,
    DEFAULT_DURATION,
    DEFAULT_HEADINGS,
    DEFAULT_SPEEDS,
    _vector,
    _walk_options,
    design_metrics,
)
from .results import _DTYPE, METRIC_FIELDS, SWEEP_FIELDS

__all__ = ["pareto_front", "sweep"]


def _grid(axes: Mapping[str, Any]) -> list[dict[str, float]]:
    """List the designs of a sweep as changes to the base, one dict per grid point.

    The grid is the Cartesian product of the swept fields' values, the last
    field in :data:`SWEEP_FIELDS` order varying fastest.
    """
    unknown = set(axes) - set(SWEEP_FIELDS)
    if unknown:
        raise ValueError(f"cannot sweep {sorted(unknown)}; sweepable fields: {list(SWEEP_FIELDS)}")
    names = [name for name in SWEEP_FIELDS if name in axes]
    values = [_vector(axes[name], name, "values", positive_values=True).tolist() for name in names]
    size = math.prod(len(v) for v in values)
    if size > MAX_SWEEP_DESIGNS:
        raise ValueError(f"axes must span at most {MAX_SWEEP_DESIGNS} designs, got "
                         f"{' x '.join(str(len(v)) for v in values)} = {size}")
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values)]


def _evaluate(base: Robot, changes: Sequence[Mapping[str, float]],
              options: Mapping[str, Any]) -> np.ndarray:
    """Evaluate the designs ``base.replace(**c)``; one the Robot refuses is infeasible.

    One task of a sweep, on Dask or here: module-level, so that it pickles by
    reference. ``options`` are :func:`_walk_options`'s.
    """
    out = np.zeros(len(changes), dtype=_DTYPE)
    for i, change in enumerate(changes):
        try:
            robot = base.replace(**change)
        except ValueError:
            for name in SWEEP_FIELDS:
                out[name][i] = change.get(name, getattr(base, name))
            if "stand_height" not in change:
                out["stand_height"][i] = np.nan  # no stance exists to be chosen
            for name in METRIC_FIELDS[1:]:
                out[name][i] = np.nan
            continue
        out[i] = design_metrics(robot, **options)
    return out


def _progress_bar(total: int, stream: TextIO) -> tqdm:
    """Make a tqdm bar of ``total`` designs on ``stream``, redrawn after every chunk."""
    return tqdm(total=total, file=stream, desc="sweep", unit="design", mininterval=0.0,
                leave=True)


def _run_here(base: Robot, chunks: list[list[dict[str, float]]], options: dict[str, Any],
              bar: tqdm | None) -> list[np.ndarray]:
    """Evaluate the chunks one after the other in this process."""
    parts = []
    for chunk in chunks:
        parts.append(_evaluate(base, chunk, options))
        if bar is not None:
            bar.update(len(chunk))
    return parts


def _run_on_dask(client: Any, base: Robot, chunks: list[list[dict[str, float]]],
                 options: dict[str, Any], bar: tqdm | None) -> list[np.ndarray]:
    """Evaluate the chunks as tasks on a Dask client; the parts come back in chunk order."""
    from distributed import as_completed

    futures = client.map(_evaluate, [base] * len(chunks), chunks, [options] * len(chunks))
    for future in as_completed(futures):
        if bar is not None:
            bar.update(len(future.result()))
    return client.gather(futures)


def sweep(
    base: Robot | None = None,
    *,
    axes: Mapping[str, Any],
    headings: Any = DEFAULT_HEADINGS,
    speeds: Any = DEFAULT_SPEEDS,
    duration: float = DEFAULT_DURATION,
    dt: float = DEFAULT_DT,
    progress: bool | TextIO = False,
    client: Any = None,
    chunk_size: int = 4,
) -> np.ndarray:
    """Metrics of every design on a grid, in-process or chunked on Dask.

    Parameters
    ----------
    base : Robot, optional
        The design the grid varies; default ``Robot()``.
    axes : mapping of str to array-like
        Values of each swept field (a subset of :data:`SWEEP_FIELDS`), 1-D and
        positive; the grid is their Cartesian product, the last field in
        :data:`SWEEP_FIELDS` order varying fastest. A field not swept keeps the
        base's value, except the stance: without ``stand_height`` each design
        gets the standing height and neutral feet :class:`~pentapod_kin.Robot`
        chooses for its lengths (the base's are dropped, see
        :meth:`~pentapod_kin.Robot.replace`).
    headings, speeds, duration, dt
        As :func:`~pentapod_kin.design.design_metrics`; checked before any
        design is evaluated.
    progress : bool or text stream, default False
        Draw a progress bar (tqdm) on stderr (True) or on the given stream.
    client : dask.distributed.Client, optional
        Evaluate chunks of designs on this client's workers instead of here.
        The results are the same numbers, in the same order.
    chunk_size : int, default 4
        Designs per task on Dask (and per progress update).

    Returns
    -------
    results : ndarray, shape (n_designs,), structured
        One :func:`design_metrics` record per design. A design the
        :class:`~pentapod_kin.Robot` refuses (no stance reachable) has
        ``feasible`` False and NaN metrics. Save it with :func:`save_csv`.

    Raises
    ------
    ValueError
        If an axis is unknown, empty, not 1-D or not positive, the axes span
        more than :data:`~pentapod_kin.limits.MAX_SWEEP_DESIGNS` designs, a
        walking option is malformed, or ``chunk_size`` is not a positive integer.

    Notes
    -----
    The kernels take one robot's constants per call, so the work is batched
    over the poses, headings and rays of a design and looped over designs;
    Dask spreads the designs over workers. Each design is computed on its own
    by the same code either way, so the two paths agree exactly.

    Examples
    --------
    >>> from pentapod_kin.design import sweep
    >>> results = sweep(axes={"femur": [0.07, 0.08]}, headings=[0.0], duration=1.0)
    >>> results["max_speed"].shape
    (2,)
    """
    base = Robot() if base is None else check_robot(base)
    chunk_size = integer(chunk_size, "chunk_size", low=1)
    options = _walk_options(headings, speeds, duration, dt)
    designs = _grid(axes)
    chunks = [designs[i:i + chunk_size] for i in range(0, len(designs), chunk_size)]
    bar = None
    if progress:
        bar = _progress_bar(len(designs), sys.stderr if progress is True else progress)
    try:
        if client is None:
            parts = _run_here(base, chunks, options, bar)
        else:
            parts = _run_on_dask(client, base, chunks, options, bar)
    finally:
        if bar is not None:
            bar.close()  # ends the bar's line
    if not parts:
        return np.zeros(0, dtype=_DTYPE)
    return np.concatenate(parts)


def pareto_front(speed: ArrayLike, torque: ArrayLike) -> np.ndarray:
    """Designs no other design beats on both speed (higher) and torque (lower).

    Parameters
    ----------
    speed, torque : array-like, shape (n,)
        Maximum speed and peak torque of each design; NaN rows are never on
        the front.

    Returns
    -------
    on_front : ndarray of bool, shape (n,)
        True for a design that no other is at least as fast as with at most
        its torque and strictly better in one of the two.
    """
    v = np.asarray(speed, dtype=np.float64)
    t = np.asarray(torque, dtype=np.float64)
    if v.ndim != 1 or v.shape != t.shape:
        raise ValueError(f"speed and torque must be 1-D of one length, got shapes "
                         f"{v.shape} and {t.shape}")
    valid = np.isfinite(v) & np.isfinite(t)
    at_least = (v[None, :] >= v[:, None]) & (t[None, :] <= t[:, None])
    better = (v[None, :] > v[:, None]) | (t[None, :] < t[:, None])
    dominated = (at_least & better & valid[None, :]).any(axis=1)
    return valid & ~dominated
