"""Static stability: the support polygon, the margin, and where the body may sway.

The support polygon is the convex hull of the stance feet's horizontal
projection (gravity acts along the world z axis); the static stability
margin is the signed distance of the centre of mass' projection to its edge,
positive inside. The centre of mass is the body origin.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._config import JIT, LEAF_JIT
from .._core._frames import rotation_rows, to_world

__all__ = ["convex_hull", "support_margin"]

# Array types of the kernels' arguments (Numba compiles them for these dtypes).
_F = NDArray[np.float64]
_B = NDArray[np.bool_]


@njit(**LEAF_JIT)
def hull_kernel(feet: _F, stance: _B, hx: _F, hy: _F, xs: _F, ys: _F) -> int:
    """Convex hull (monotone chain, counter-clockwise) of the stance feet's ``(x, y)``.

    Writes the corners to ``hx, hy`` (at least ``2 n`` long) and returns how
    many there are (1 for a single point or all points equal); ``xs, ys``
    (at least ``n``) are scratch for the sorted feet.
    """
    n = feet.shape[0]
    m = 0
    for leg in range(n):
        if stance[leg]:
            # insertion sort by (x, y) for the monotone chain
            j = m
            while j > 0 and (xs[j - 1] > feet[leg, 0]
                             or (xs[j - 1] == feet[leg, 0] and ys[j - 1] > feet[leg, 1])):
                xs[j] = xs[j - 1]
                ys[j] = ys[j - 1]
                j -= 1
            xs[j] = feet[leg, 0]
            ys[j] = feet[leg, 1]
            m += 1
    if m == 0:
        return 0
    h = 0
    for sweep in range(2):
        start = h
        for i in range(m):
            k = i if sweep == 0 else m - 1 - i
            while h >= start + 2 and (
                (hx[h - 1] - hx[h - 2]) * (ys[k] - hy[h - 2])
                - (hy[h - 1] - hy[h - 2]) * (xs[k] - hx[h - 2])
            ) <= 0.0:
                h -= 1
            hx[h] = xs[k]
            hy[h] = ys[k]
            h += 1
        h -= 1  # the last point of each sweep starts the other
    return max(h, 1)


@njit(**JIT)
def margin(feet: _F, stance: _B, cx: float, cy: float) -> float:
    """Signed distance of ``(cx, cy)`` to the hull of the stance feet, positive inside."""
    return margin_into(feet, stance, cx, cy, np.empty((4, 2 * feet.shape[0])))


@njit(**LEAF_JIT)
def margin_into(feet: _F, stance: _B, cx: float, cy: float, scratch: _F) -> float:
    """:func:`margin` with the caller's ``scratch`` ``(4, 2 n)``: no array made.

    For the kernels that take the margin many times a tick (the body
    motion's bisection): an array made is an allocation and a free.
    """
    hx, hy = scratch[0], scratch[1]
    h = hull_kernel(feet, stance, hx, hy, scratch[2], scratch[3])
    if h == 0:
        return -math.inf
    inside = h >= 3
    best = math.inf
    for i in range(h):
        ax, ay = hx[i], hy[i]
        bx, by = hx[(i + 1) % h], hy[(i + 1) % h]
        ex, ey = bx - ax, by - ay
        length2 = ex * ex + ey * ey
        if (ex * (cy - ay) - ey * (cx - ax)) < 0.0:
            inside = False
        s = 0.0 if length2 == 0.0 else ((cx - ax) * ex + (cy - ay) * ey) / length2
        s = min(max(s, 0.0), 1.0)
        d = math.hypot(cx - ax - s * ex, cy - ay - s * ey)
        best = min(best, d)
    return best if inside else -best


@njit(**JIT)
def margin_batch(feet: _F, stance: _B, com: _F, out: _F) -> None:
    """:func:`margin` of each of ``K`` poses: feet (K, n, 2+), stance (K, n), com (K, 2)."""
    for k in range(feet.shape[0]):
        out[k] = margin(feet[k], stance[k], com[k, 0], com[k, 1])


@njit(**LEAF_JIT)
def landed_feet(pose: _F, feet: _F, stance: _B, target_body: _F, out: _F) -> None:
    """World feet once every swing has landed: swing targets are carried by the body."""
    r = rotation_rows(pose[3], pose[4], pose[5])
    for leg in range(feet.shape[0]):
        if stance[leg]:
            out[leg, 0] = feet[leg, 0]
            out[leg, 1] = feet[leg, 1]
            out[leg, 2] = feet[leg, 2]
        else:
            x, y, z = to_world(r, pose, target_body[leg, 0], target_body[leg, 1],
                               target_body[leg, 2])
            out[leg, 0] = x
            out[leg, 1] = y
            out[leg, 2] = z


@njit(**LEAF_JIT)
def due_margins(landed: _F, stance: _B, due: _B, active: _B, cx: float, cy: float,
                out: _F, scratch: _F, others: _B) -> None:
    """For each due stance leg, the margin left if it lifts once the swings land.

    Only ``active`` legs (not disabled) ever support the body; other legs get inf.
    ``scratch`` is :func:`margin_into`'s, ``others`` ``(n,)`` bool scratch.
    """
    n = landed.shape[0]
    for leg in range(n):
        others[leg] = active[leg]
    for leg in range(n):
        out[leg] = math.inf
        if due[leg] and stance[leg]:
            others[leg] = False
            out[leg] = margin_into(landed, others, cx, cy, scratch)
            others[leg] = True


@njit(**JIT)
def nearest_inside(points: _F, px: float, py: float,
                   need: float) -> tuple[float, float, bool]:
    """Nearest point to ``(px, py)`` at least ``need`` inside the hull of ``points`` (K, 2).

    Searched over the triangles of the points (each lies inside the hull, so a
    point that far inside one is that far inside the hull): exact for three,
    conservative for more. Where no point is that far inside any, the incentre
    of the triangle with the largest inradius (the deepest point found).
    Returns ``(x, y, found)``.
    """
    k = points.shape[0]
    corners = np.empty((3, 2))
    best, bx, by, found = math.inf, px, py, False
    deepest = -math.inf
    for i in range(k):
        for j in range(i + 1, k):
            for m in range(j + 1, k):
                corners[0] = points[i]
                corners[1] = points[j]
                corners[2] = points[m]
                x, y, inradius = nearest_in_triangle(corners, px, py, need)
                if inradius > need:
                    d = math.hypot(x - px, y - py)
                    if d < best:
                        best, bx, by, found = d, x, y, True
                elif not found and inradius > deepest:
                    deepest, bx, by = inradius, x, y
    return bx, by, found


@njit(**JIT)
def nearest_in_triangle(corners: _F, px: float, py: float,
                        need: float) -> tuple[float, float, float]:
    """Nearest point to ``(px, py)`` at least ``need`` inside the triangle ``corners`` (3, 2).

    Returns ``(x, y, inradius)``; where ``need`` is not below the inradius,
    ``(x, y)`` is the incentre (the point deepest inside).
    """
    vx = corners[:, 0].copy()
    vy = corners[:, 1].copy()
    if (vx[1] - vx[0]) * (vy[2] - vy[0]) - (vy[1] - vy[0]) * (vx[2] - vx[0]) < 0.0:
        vx[1], vx[2] = vx[2], vx[1]
        vy[1], vy[2] = vy[2], vy[1]
    ex = np.empty(3)
    ey = np.empty(3)
    lengths = np.empty(3)
    for i in range(3):
        ex[i] = vx[(i + 1) % 3] - vx[i]
        ey[i] = vy[(i + 1) % 3] - vy[i]
        lengths[i] = math.hypot(ex[i], ey[i])
    perimeter = lengths.sum()
    if perimeter == 0.0:
        return vx[0], vy[0], 0.0
    inradius = abs(ex[0] * ey[1] - ey[0] * ex[1]) / perimeter
    if need >= inradius:
        # at least the inradius: the incentre, each corner weighted by the opposite side
        return ((lengths[1] * vx[0] + lengths[2] * vx[1] + lengths[0] * vx[2]) / perimeter,
                (lengths[1] * vy[0] + lengths[2] * vy[1] + lengths[0] * vy[2]) / perimeter,
                inradius)
    # each edge moved inwards by need (inradius > need: no edge has length 0);
    # the shrunk corners where they meet
    ox = np.empty(3)
    oy = np.empty(3)
    for i in range(3):
        ox[i] = vx[i] - need * ey[i] / lengths[i]
        oy[i] = vy[i] + need * ex[i] / lengths[i]
    sx = np.empty(3)
    sy = np.empty(3)
    for i in range(3):
        j = (i + 2) % 3  # the edge before corner i
        cross = ex[j] * ey[i] - ey[j] * ex[i]
        t = ((ox[i] - ox[j]) * ey[i] - (oy[i] - oy[j]) * ex[i]) / cross
        sx[i] = ox[j] + t * ex[j]
        sy[i] = oy[j] + t * ey[j]
    inside = True
    best, bx, by = math.inf, px, py
    for i in range(3):
        dx = sx[(i + 1) % 3] - sx[i]
        dy = sy[(i + 1) % 3] - sy[i]
        if dx * (py - sy[i]) - dy * (px - sx[i]) < 0.0:
            inside = False
        u = min(max(((px - sx[i]) * dx + (py - sy[i]) * dy) / (dx * dx + dy * dy), 0.0), 1.0)
        qx, qy = sx[i] + u * dx, sy[i] + u * dy
        d = math.hypot(px - qx, py - qy)
        if d < best:
            best, bx, by = d, qx, qy
    if inside:
        return px, py, inradius
    return bx, by, inradius


def convex_hull(points: Any) -> np.ndarray:
    """Corners of the convex hull of 2-D points, counter-clockwise.

    Parameters
    ----------
    points : array-like, shape (K, 2) or (K, 3)
        Points; only x and y are used.

    Returns
    -------
    ndarray, shape (H, 2)
        The corners, counter-clockwise from the lowest x (then y); one point
        for coincident points, empty for none.

    Raises
    ------
    ValueError
        If ``points`` is not ``(K, 2)`` or ``(K, 3)``.

    Examples
    --------
    >>> convex_hull([[0, 0], [1, 0], [0.2, 0.2], [0, 1]])
    array([[0., 0.],
           [1., 0.],
           [0., 1.]])
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (K, 2) or (K, 3), got shape {p.shape}")
    hx, hy = np.empty(2 * p.shape[0]), np.empty(2 * p.shape[0])
    h = hull_kernel(np.ascontiguousarray(p[:, :2]), np.ones(p.shape[0], dtype=np.bool_), hx, hy,
                    np.empty(p.shape[0]), np.empty(p.shape[0]))
    return np.stack([hx[:h], hy[:h]], axis=1)


def support_margin(feet: Any, contact: Any, com: Any) -> np.ndarray:
    """Compute the static stability margin of the centre of mass over the stance feet.

    Parameters
    ----------
    feet : array-like, shape (..., n_legs, 2) or (..., n_legs, 3)
        Foot positions in the world frame, metres; only x and y are used
        (the horizontal projection).
    contact : array-like of bool, shape (..., n_legs)
        Which feet are on the ground.
    com : array-like, shape (..., 2) or (..., 3)
        Centre of mass (world frame); only x and y are used.

    Returns
    -------
    margin : ndarray, shape (...)
        Signed distance from the centre of mass to the boundary of the convex
        hull of the stance feet, metres, positive inside; ``-inf`` with no
        foot down, and at most 0 with fewer than three (or collinear) feet.

    Raises
    ------
    ValueError
        If the shapes do not fit together or an array is not numeric.
    """
    f = np.asarray(feet, dtype=np.float64)
    c = np.asarray(contact)
    g = np.asarray(com, dtype=np.float64)
    if f.ndim < 2 or f.shape[-1] not in (2, 3):
        raise ValueError(f"feet must have shape (..., n_legs, 2 or 3), got shape {f.shape}")
    if c.dtype != np.bool_ or c.shape != f.shape[:-1]:
        raise ValueError(f"contact must be bool of shape {f.shape[:-1]}, got "
                         f"{c.dtype} of shape {c.shape}")
    if g.shape[-1:] not in ((2,), (3,)) or g.shape[:-1] != f.shape[:-2]:
        raise ValueError(f"com must have shape {(*f.shape[:-2], 2)}, got shape {g.shape}")
    batch = f.shape[:-2]
    out = np.empty(batch)
    margin_batch(
        np.ascontiguousarray(f[..., :2]).reshape(-1, f.shape[-2], 2),
        np.ascontiguousarray(c).reshape(-1, f.shape[-2]),
        np.ascontiguousarray(g[..., :2]).reshape(-1, 2),
        out.reshape(-1),
    )
    return out
