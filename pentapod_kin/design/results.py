"""The result of a sweep: its fields, its structured dtype and its CSV file format."""

from __future__ import annotations

import numpy as np

__all__ = ["METRIC_FIELDS", "SWEEP_FIELDS", "load_csv", "save_csv"]

#: Robot fields a sweep may vary (scalars of :class:`~pentapod_kin.Robot`), metres,
#: kilograms and rad/s; every one is a column of a sweep's result.
SWEEP_FIELDS = ("coxa", "femur", "tibia", "body_radius", "stand_height", "mass", "servo_speed")

#: The metric columns of :func:`~pentapod_kin.design.design_metrics` and
#: :func:`~pentapod_kin.design.sweep`, in order.
METRIC_FIELDS = (
    "feasible",
    "workspace_area",
    "stride",
    "max_speed",
    "margin",
    "torque_theta",
    "torque_phi",
    "torque_alpha",
    "peak_torque",
)

#: The dtype of a sweep's records: the design's fields, then its metrics.
_DTYPE = np.dtype(
    [(name, np.float64) for name in SWEEP_FIELDS]
    + [("feasible", np.bool_)]
    + [(name, np.float64) for name in METRIC_FIELDS[1:]]
)
#: The column names, in order (a structured dtype always has names).
_NAMES: tuple[str, ...] = tuple(SWEEP_FIELDS) + ("feasible",) + tuple(METRIC_FIELDS[1:])
assert _DTYPE.names == _NAMES


def save_csv(results: np.ndarray, path: str) -> None:
    """Write sweep results as CSV: one header row of field names, one row per design.

    Columns are :data:`SWEEP_FIELDS` then :data:`METRIC_FIELDS`, in SI units
    (m, kg, rad/s, m**2, m/s, N m); ``feasible`` is 1 or 0, missing metrics
    are ``nan``. Floats keep 17 significant digits, so :func:`load_csv` gives
    back the same numbers.

    Parameters
    ----------
    results : ndarray, structured
        The result of :func:`~pentapod_kin.design.sweep`.
    path : str
        File to write.

    Raises
    ------
    ValueError
        If ``results`` is not an array of the sweep's dtype.
    OSError
        If the file cannot be written.
    """
    if not isinstance(results, np.ndarray) or results.dtype != _DTYPE:
        raise ValueError("results must be the structured array that sweep() returns, got "
                         f"{getattr(results, 'dtype', type(results).__name__)}")
    columns = np.column_stack([results[name].astype(np.float64) for name in _NAMES])
    fmt = ["%d" if name == "feasible" else "%.17g" for name in _NAMES]
    np.savetxt(path, columns.reshape(-1, len(_NAMES)), fmt=fmt, delimiter=",",
               header=",".join(_NAMES), comments="")


def load_csv(path: str) -> np.ndarray:
    """Read a file written by :func:`save_csv` back into a structured array.

    Parameters
    ----------
    path : str
        CSV file with the header row :func:`save_csv` writes.

    Returns
    -------
    results : ndarray, shape (n_designs,), structured
        As :func:`~pentapod_kin.design.sweep` returns.

    Raises
    ------
    ValueError
        If the header row is not the one :func:`save_csv` writes.
    OSError
        If the file cannot be read.
    """
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    if tuple(header) != _NAMES:
        raise ValueError(f"{path} is not a design sweep CSV: header {header}, "
                         f"expected {list(_NAMES)}")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    results = np.zeros(table.shape[0], dtype=_DTYPE)
    for i, name in enumerate(_NAMES):
        results[name] = table[:, i]
    return results
