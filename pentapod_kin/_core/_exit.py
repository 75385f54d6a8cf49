"""First exit of a foot from its leg's workspace along a horizontal ray, by its boundaries.

At a constant height the leg's workspace is bounded by curves with closed
forms, so the first exit is found among them instead of by marching. In the
leg's vertical plane (``E_x`` = radial reach past the coxa, ``E_y`` = depth
below the hip, as in :func:`._leg.solve_leg_reach`) every limit but the coxa
angle's is a circle: the reach limits ``|E| = |B - C|`` and ``B + C`` and the
knee limits ``|E| = D(alpha)`` about the femur joint, and the femur limits
``|E - K(phi)| = C`` about the knee ``K(phi) = B (sin psi, cos psi)`` with
``psi = 3 pi / 2 - phi``. At the fixed ``E_y`` of a horizontal ray each circle
gives at most two ``E_x``, so two radii ``A + E_x`` about the hip, and each
radius at most two points of the ray. The computed ``phi`` jumps by 2 pi where
``E_x`` changes sign above the femur joint, so ``E_x = 0`` is a radius too.
The coxa limits are lines through the hip, as is the line where ``theta``
jumps by 2 pi (``atan2`` of the leg frame's ``-y`` axis); each meets the ray
once at most.

Between two consecutive such points the ``ok`` of :func:`._leg.solve_leg` is
constant, so one test at each gap's midpoint tells whether the foot is still
inside (:func:`._inside.leg_inside`: that ``ok`` to the bit, the joint limits
read off signs rather than three ``atan2``); the first gap that is not ends
the search, and the point before it is the exit (a first gap that is not
holds the foot itself: it is outside, or on the boundary, and the distance is
0). Crossings that cannot be limits are left out: the femur-limit circles'
arcs where the solve folds the knee the other way, ``E_x = 0`` below the
femur joint. The answer is then checked with the same test, ``tol`` inside
the exit; where rounding has moved the boundary a little (the acos clamp of
:data:`._config.ACOS_CLAMP`), a bisection between the last inside point and
that one finds it.

Only the robot's own parameter array (``Robot._params``) is taken: a posed
one (the gait's, :func:`._boundary.solve_foot`) turns the ray into a line that
changes depth, whose crossings have no such closed form.
"""

import math

import numpy as np
from numba import njit, types

from ._config import JIT, LEAF_JIT, POSE_JIT
from ._inside import leg_inside
from ._leg import ik_constants
from ._params import (
    BOUNDARY_COXA,
    BOUNDARY_KNEE_REACH,
    BOUNDARY_KNEES,
    BOUNDARY_REACH,
    PARAM_A,
    PARAM_C,
    PARAM_COS,
    PARAM_HIP_X,
    PARAM_HIP_Y,
    PARAM_HIP_Z,
    PARAM_SIN,
)
from ._pose import pose_signatures

#: Crossings of one ray with the boundary curves: 2 radii for each of six
#: circles and for ``E_x = 0`` one (two points each), three half-lines; and
#: three NaN to make a multiple of four.
MAX_EVENTS = 2 * (2 * 6 + 1) + 3 + 3


#: ``E x K`` (m**2) up to which a foot on a femur-limit circle counts as on the
#: solve's fold: rounding at the straight and folded knee must not drop a crossing.
_FOLD_SLACK = 1e-9

#: A first crossing nearer than this, metres, gets the foot itself checked.
_NEAR = 1e-6

#: The sine of ``theta = pi`` as rounded (the line where the coxa angle jumps).
_SIN_PI = math.sin(math.pi)


@njit(inline="always", **JIT)
def _root(x):
    """``sqrt(x)``, NaN for a negative or NaN ``x`` (a select, not a branch, when compiled)."""
    return math.sqrt(x) if x >= 0.0 else math.nan


@njit(inline="always", **JIT)
def _radius(events, i, radius, along, h2):
    """Write the points of the ray ``h + t u`` at ``radius`` from the hip at ``events[i:i+2]``.

    NaN where there are none (``radius`` negative or out of the ray's reach):
    :func:`_next_event` skips them, so no branch depends on the geometry.
    """
    disc = along * along - h2 + radius * radius
    root = _root(disc if radius >= 0.0 else math.nan)
    events[i] = -along - root
    events[i + 1] = -along + root


@njit(inline="always", **JIT)
def _circle(events, i, radius, ey, a, along, h2):
    """Write the ray's points on ``|E| = radius`` at ``events[i:i+4]``."""
    w = _root(radius * radius - ey * ey)  # NaN when the circle misses the depth
    _radius(events, i, a - w, along, h2)
    _radius(events, i + 2, a + w, along, h2)


@njit(inline="always", **JIT)
def _knee_circle(events, i, kx, ky, c, ey, a, along, h2):
    """Write the ray's points on ``|E - K| = C`` with the knee at ``K`` at ``events[i:i+4]``.

    Only where the solve folds the knee that way: the knee above the line
    from the femur joint to the foot, ``E x K <= 0``; the others (another
    femur angle for the same foot) are NaN.
    """
    w = _root(c * c - (ey - ky) * (ey - ky))
    for j, ex in ((0, kx - w), (2, kx + w)):
        up = ex * ky - ey * kx <= _FOLD_SLACK
        _radius(events, i + j, a + ex if up else math.nan, along, h2)


@njit(inline="always", **JIT)
def _line(events, i, s, c, x, y, ux, uy):
    """Write where the ray crosses the half-line from the hip at coxa angle ``atan2(s, c)``.

    NaN where it does not (parallel, or on the opposite half-line).
    """
    t = (y * s - x * c) / (ux * c - uy * s)
    on = (x + t * ux) * s + (y + t * uy) * c >= 0.0
    events[i] = t if on else math.nan


@njit(**JIT)
def ray_events(events, x, y, ux, uy, ey, p, q, leg):
    """Fill ``events`` (:data:`MAX_EVENTS`) with the ray's crossings of every boundary curve.

    ``(x, y)`` is the foot and ``(ux, uy)`` the unit direction in the leg
    frame (hip at the origin), ``ey`` the depth below the hip; ``q`` is the
    robot's boundary table (:func:`._params.pack_boundary_params`). Entries
    with no crossing are NaN.
    """
    a, c = p[leg, PARAM_A], p[leg, PARAM_C]
    along = x * ux + y * uy
    h2 = x * x + y * y
    _circle(events, 0, q[leg, BOUNDARY_REACH], ey, a, along, h2)
    _circle(events, 4, q[leg, BOUNDARY_REACH + 1], ey, a, along, h2)
    for i in range(2):
        _circle(events, 8 + 4 * i, q[leg, BOUNDARY_KNEE_REACH + i], ey, a, along, h2)
        knee = BOUNDARY_KNEES + 2 * i
        _knee_circle(events, 16 + 4 * i, q[leg, knee], q[leg, knee + 1], c, ey, a, along, h2)
        coxa = BOUNDARY_COXA + 2 * i
        _line(events, 26 + i, q[leg, coxa], q[leg, coxa + 1], x, y, ux, uy)
    # phi jumps where E_x changes sign only above the femur joint
    _radius(events, 24, a if ey <= 0.0 else math.nan, along, h2)
    _line(events, 28, _SIN_PI, -1.0, x, y, ux, uy)
    events[29] = events[30] = events[31] = math.nan


@njit(inline="always", **JIT)
def _next_event(events, t):
    """Smallest of ``events`` beyond ``t`` (inf when none; NaN entries never are).

    Four running minima, so the compares do not wait on each other, each a
    ``min`` of a select: the chained ``t < e < b`` compiles to branches,
    which the geometry makes unpredictable (2.2x the time of ten calls,
    measured on the one-pose exit).
    """
    b0 = b1 = b2 = b3 = math.inf
    for i in range(0, MAX_EVENTS, 4):
        e0, e1, e2, e3 = events[i], events[i + 1], events[i + 2], events[i + 3]
        b0 = min(b0, e0 if t < e0 else math.inf)
        b1 = min(b1, e1 if t < e1 else math.inf)
        b2 = min(b2, e2 if t < e2 else math.inf)
        b3 = min(b3, e3 if t < e3 else math.inf)
    return min(min(b0, b1), min(b2, b3))


@njit(**LEAF_JIT)
def _inside(px, py, pz, ux, uy, t, p, q, leg):
    """Whether the foot ``t`` along the ray is in the workspace (not inlined: one copy)."""
    return leg_inside(px + t * ux, py + t * uy, pz, ik_constants(p, leg), q, leg)


@njit(**LEAF_JIT)
def _inside_both(px, py, pz, ux, uy, t1, t2, p, q, leg):
    """:func:`_inside` at ``t1`` and at ``t2``: two tests that do not wait on each other."""
    k = ik_constants(p, leg)
    return (leg_inside(px + t1 * ux, py + t1 * uy, pz, k, q, leg),
            leg_inside(px + t2 * ux, py + t2 * uy, pz, k, q, leg))


@njit(**LEAF_JIT)
def _bisect(px, py, pz, ux, uy, inside, outside, p, q, leg, tol):
    """Return the last inside point, within ``tol``, between an inside and an outside one."""
    while outside - inside > tol:
        half = 0.5 * (inside + outside)
        if _inside(px, py, pz, ux, uy, half, p, q, leg):
            inside = half
        else:
            outside = half
    return inside


@njit(**LEAF_JIT)
def _exit_beyond(px, py, pz, ux, uy, p, q, leg, tol, events, t, last_in):
    """Go on with the search of :func:`exit_distance` from the crossing ``t``.

    The gap before ``t`` is inside, ``last_in`` its midpoint. One gap at a
    time: the gap after ``t``, and (should that gap be outside) the answer
    before ``t``, solved together.
    """
    while True:
        after = _next_event(events, t)
        if after == math.inf:  # past every boundary: cannot be inside, but stop
            return t
        mid = 0.5 * (t + after)
        inside = max(t - tol, last_in)
        gap_in, answer_in = _inside_both(px, py, pz, ux, uy, mid, inside, p, q, leg)
        if not gap_in:
            break
        last_in, t = mid, after
    if answer_in:
        return inside
    # rounding put the boundary before t - tol: bisect for it
    return _bisect(px, py, pz, ux, uy, last_in, inside, p, q, leg, tol)


@njit(**LEAF_JIT)
def exit_distance(px, py, pz, dx, dy, p, q, leg, tol, events):
    """How far the foot ``(px, py, pz)`` moves along ``(dx, dy)`` inside the workspace.

    The same answer as :func:`._boundary.boundary_distance_leg` (0 outside,
    NaN for a zero or non-finite direction or a non-finite foot, otherwise
    within ``tol`` inside the boundary), with no part of the workspace
    stepped over. ``q`` is the robot's boundary table, ``events`` scratch of
    :data:`MAX_EVENTS` floats.

    Most rays leave at their first crossing, so the second gap and the
    answer before the first crossing are solved together, not one gap after
    the other, and the answer, being in the first gap, stands for it: the
    decisions are those of a gap-by-gap search wherever the ``ok`` of each
    gap is one (which the crossings are there to make so).
    """
    fit, ux, uy = _ray_events(px, py, pz, dx, dy, p, q, leg, events)
    if not fit:
        return math.nan
    return _exit_along(px, py, pz, ux, uy, p, q, leg, tol, events)


@njit(**LEAF_JIT)
def exit_distances_both_ways(px, py, pz, dx, dy, p, q, leg, tol, events, reverse):
    """:func:`exit_distance` along ``(dx, dy)`` and along ``(-dx, -dy)``: the crossings once.

    Every crossing of the reverse ray is the forward one's negated, bit for
    bit: each closed form of :func:`ray_events` is odd in the direction
    (``along`` changes sign, ``h2`` and the radii do not, a coxa line's
    ``t`` is a quotient whose denominator changes sign), and IEEE negation
    and the sign rules of products and quotients are exact. So the reverse
    search runs on ``reverse`` (scratch of :data:`MAX_EVENTS`) = ``-events``
    with the direction negated, and returns what its own call would.
    """
    fit, ux, uy = _ray_events(px, py, pz, dx, dy, p, q, leg, events)
    if not fit:
        return math.nan, math.nan
    for i in range(MAX_EVENTS):
        reverse[i] = -events[i]
    return (_exit_along(px, py, pz, ux, uy, p, q, leg, tol, events),
            _exit_along(px, py, pz, -ux, -uy, p, q, leg, tol, reverse))


@njit(inline="always", **JIT)
def _ray_events(px, py, pz, dx, dy, p, q, leg, events):
    """Fill ``events`` for the foot and the direction (any length); return ``fit, ux, uy``.

    ``ux, uy`` is the unit direction; not ``fit`` (nothing written): a zero
    or non-finite direction, or a non-finite foot (the distance is NaN).
    """
    norm = math.sqrt(dx * dx + dy * dy)
    if not (norm > 0.0 and norm < math.inf):
        return False, 0.0, 0.0
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(pz)):
        return False, 0.0, 0.0
    ux, uy = dx / norm, dy / norm
    hx, hy, hz = p[leg, PARAM_HIP_X], p[leg, PARAM_HIP_Y], p[leg, PARAM_HIP_Z]
    cg, sg = p[leg, PARAM_COS], p[leg, PARAM_SIN]
    x = cg * (px - hx) + sg * (py - hy)  # leg frame, as solve_leg_reach
    y = cg * (py - hy) - sg * (px - hx)
    ray_events(events, x, y, cg * ux + sg * uy, cg * uy - sg * ux, hz - pz, p, q, leg)
    return True, ux, uy


@njit(inline="always", **JIT)
def _exit_along(px, py, pz, ux, uy, p, q, leg, tol, events):
    """Search the unit ray ``(ux, uy)`` as :func:`exit_distance` does, its ``events`` filled."""
    first = _next_event(events, 0.0)
    # the gap before the first crossing holds the foot itself, unless the
    # crossing is so near that rounding could have put it on the wrong side
    if first < _NEAR and not _inside(px, py, pz, ux, uy, 0.0, p, q, leg):
        return 0.0
    if first == math.inf:  # past every boundary: cannot be inside, but stop
        return 0.0
    second = _next_event(events, first)
    mid, after = 0.5 * first, 0.5 * (first + second)
    inside = max(first - tol, mid)
    answer_in, next_in = _inside_both(px, py, pz, ux, uy, inside, after, p, q, leg)
    # the answer is in the first gap, whose ok is the foot's: only where it is
    # outside is the gap's midpoint solved, to tell a foot outside (0) from a
    # boundary that rounding put before the answer (a bisection)
    if not (answer_in or _inside(px, py, pz, ux, uy, mid, p, q, leg)):
        return 0.0
    if second == math.inf:
        return first
    if next_in:
        return _exit_beyond(px, py, pz, ux, uy, p, q, leg, tol, events, second, after)
    if answer_in:
        return inside
    return _bisect(px, py, pz, ux, uy, mid, inside, p, q, leg, tol)


@njit(**JIT)
def exit_distance_kernel(feet, directions, p, q, tol, out):
    """Distances ``(M, n)`` for feet ``(M, n, 3)`` and directions ``(M, n, 2)``."""
    events = np.empty(MAX_EVENTS)
    for k in range(feet.shape[0]):
        for leg in range(feet.shape[1]):
            out[k, leg] = exit_distance(feet[k, leg, 0], feet[k, leg, 1], feet[k, leg, 2],
                                        directions[k, leg, 0], directions[k, leg, 1], p, q,
                                        leg, tol, events)


@njit(pose_signatures(2, types.Array(types.float64, 1, "A"), types.float64,
                      types.Array(types.float64, 1, "C"), tables=2), **POSE_JIT)
def exit_distance_pose_kernel(feet, directions, p, q, out, tol, events):
    """:func:`exit_distance_kernel` for one pose: feet ``(n, 3)``, directions ``(n, 2)``.

    Compiled as the kernels of :mod:`._pose` (any strides; anything else is a
    TypeError), allocating nothing: ``events`` is the crossings' scratch, at
    least :data:`MAX_EVENTS` floats. Returns False, writing nothing, unless
    the shapes fit the robot and the scratch is long enough.
    """
    n = p.shape[0]
    if not (feet.shape[0] == n and feet.shape[1] == 3 and directions.shape[0] == n
            and directions.shape[1] == 2 and out.shape[0] == n and events.size >= MAX_EVENTS):
        return False
    for leg in range(n):
        out[leg] = exit_distance(feet[leg, 0], feet[leg, 1], feet[leg, 2], directions[leg, 0],
                                 directions[leg, 1], p, q, leg, tol, events)
    return True
