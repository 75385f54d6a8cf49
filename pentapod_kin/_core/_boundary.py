"""Distance from a foot to its workspace boundary along a horizontal direction.

The workspace of one leg is where :func:`solve_foot` says ``ok``. Along a ray
``foot + t * u`` (``u`` a horizontal unit vector) the first ``t`` where the foot
leaves it is found by marching in steps of ``step`` up to the outer reach bound
(solved in closed form), then bisecting the bracket down to ``tol``. Features
of the workspace narrower than ``step`` along the ray can be stepped over.

:func:`room_along` is what the gait's look-ahead and foothold search call:
:mod:`._exit`'s closed forms for the robot's own parameters (the same answer
within ``tol``, nothing stepped over, and several times fewer solves), this
march for a posed body, whose ray changes depth and has no closed form.
:func:`pentapod_kin.workspace.boundary_distance` uses :mod:`._exit` too, the rays of a
pose side by side (:mod:`._exit_lanes`).
"""

import math

from numba import njit

from ._config import JIT
from ._exit import exit_distance, exit_distances_both_ways
from ._frames import to_body
from ._leg import ik_constants, solve_leg
from ._params import N_PARAMS, PARAM_A, PARAM_B, PARAM_C, PARAM_HIP_X, PARAM_HIP_Y, PARAM_POSE


@njit(**JIT)
def solve_foot(px, py, pz, p, leg):
    """``theta, phi, alpha, ok`` of one foot (body frame) of ``leg``.

    The one place outside the IK kernels that binds :func:`solve_leg` to a
    leg's constants, for the boundary search and the gait kernels. Not
    inlined: compiled once rather than into each of its many callers.

    With a posed parameter array (columns from ``PARAM_POSE``: the gait's
    body posing) the point is given in the gait's frame and moved into the
    posed body's first, so every gait kernel plans in its own frame while
    the legs are solved where the body is.
    """
    if p.shape[1] > N_PARAMS:
        c = PARAM_POSE
        r = (p[leg, c], p[leg, c + 1], p[leg, c + 2], p[leg, c + 3], p[leg, c + 4],
             p[leg, c + 5], p[leg, c + 6], p[leg, c + 7], p[leg, c + 8])
        origin = (p[leg, c + 9], p[leg, c + 10], p[leg, c + 11])
        bx, by, bz = to_body(r, origin, float(px), float(py), float(pz))
        return solve_leg(bx, by, bz, ik_constants(p, leg))
    return solve_leg(px, py, pz, ik_constants(p, leg))


@njit(inline="always", **JIT)
def boundary_distance_leg(px, py, pz, dx, dy, p, leg, step, tol):
    """How far the foot ``(px, py, pz)`` moves along ``(dx, dy)`` inside the workspace.

    0 for a foot already outside; NaN for a zero or non-finite direction or a
    non-finite foot. The result is on the inside of the boundary, within ``tol``.
    """
    norm = math.sqrt(dx * dx + dy * dy)
    if not (norm > 0.0 and norm < math.inf):
        return math.nan
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(pz)):
        return math.nan
    if not solve_foot(px, py, pz, p, leg)[3]:
        return 0.0
    ux = dx / norm
    uy = dy / norm
    # no foot is further than A + B + C from its hip horizontally: solve
    # |h + t u| = A + B + C for the exit of that disc
    hx = px - p[leg, PARAM_HIP_X]
    hy = py - p[leg, PARAM_HIP_Y]
    reach = p[leg, PARAM_A] + p[leg, PARAM_B] + p[leg, PARAM_C]
    along = hx * ux + hy * uy
    t_max = -along + math.sqrt(max(along * along - (hx * hx + hy * hy) + reach * reach, 0.0))
    inside = 0.0
    outside = t_max
    t = step
    while t < t_max:
        if not solve_foot(px + t * ux, py + t * uy, pz, p, leg)[3]:
            outside = t
            break
        inside = t
        t += step
    while outside - inside > tol:
        mid = 0.5 * (inside + outside)
        if solve_foot(px + mid * ux, py + mid * uy, pz, p, leg)[3]:
            inside = mid
        else:
            outside = mid
    return inside


@njit(inline="always", **JIT)
def room_along(px, py, pz, dx, dy, p, q, leg, step, tol, events):
    """:func:`boundary_distance_leg`, by :func:`._exit.exit_distance` where it applies.

    The closed forms take only the robot's own parameter array (with ``q``,
    its boundary table); a posed one (more than ``N_PARAMS`` columns) is
    marched. ``events`` is the closed forms' scratch (:data:`._exit.MAX_EVENTS` floats).
    """
    if p.shape[1] > N_PARAMS:
        return boundary_distance_leg(px, py, pz, dx, dy, p, leg, step, tol)
    return exit_distance(px, py, pz, dx, dy, p, q, leg, tol, events)


@njit(inline="always", **JIT)
def room_along_both_ways(px, py, pz, dx, dy, p, q, leg, step, tol, events, reverse):
    """:func:`room_along` along ``(dx, dy)`` and along ``(-dx, -dy)``, the same two answers.

    The closed forms take the ray's crossings once for both
    (:func:`._exit.exit_distances_both_ways`; ``reverse`` is a second
    scratch of :data:`._exit.MAX_EVENTS` floats); a posed body marches each.
    """
    if p.shape[1] > N_PARAMS:
        return (boundary_distance_leg(px, py, pz, dx, dy, p, leg, step, tol),
                boundary_distance_leg(px, py, pz, -dx, -dy, p, leg, step, tol))
    return exit_distances_both_ways(px, py, pz, dx, dy, p, q, leg, tol, events, reverse)
