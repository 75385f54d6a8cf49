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

from numba import njit

from ._config import JIT, LEAF_JIT, LLVM_INLINE_JIT
from ._inside import leg_inside
from ._leg import ik_constants
from ._params import (
    BOUNDARY_COXA,
    BOUNDARY_KNEE_REACH,
    BOUNDARY_KNEES,
    BOUNDARY_REACH,
    PARAM_A,
    PARAM_C,
)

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
def _radius(events, at, step, radius, along, h2):
    """Write the points of the ray ``h + t u`` at ``radius`` from the hip at slots 0 and 1.

    Slot ``k`` of ``events`` is ``events[at + k * step]`` (see
    :func:`ray_events`). NaN where there are none (``radius`` negative or out
    of the ray's reach): :func:`_next_event` skips them, so no branch depends
    on the geometry.
    """
    disc = along * along - h2 + radius * radius
    root = _root(disc if radius >= 0.0 else math.nan)
    events[at] = -along - root
    events[at + step] = -along + root


@njit(inline="always", **JIT)
def _circle(events, at, step, radius, ey, a, along, h2):
    """Write the ray's points on ``|E| = radius`` at slots 0 to 3."""
    w = _root(radius * radius - ey * ey)  # NaN when the circle misses the depth
    _radius(events, at, step, a - w, along, h2)
    _radius(events, at + 2 * step, step, a + w, along, h2)


@njit(inline="always", **JIT)
def _knee_circle(events, at, step, kx, ky, c, ey, a, along, h2):
    """Write the ray's points on ``|E - K| = C`` with the knee at ``K`` at slots 0 to 3.

    Only where the solve folds the knee that way: the knee above the line
    from the femur joint to the foot, ``E x K <= 0``; the others (another
    femur angle for the same foot) are NaN.
    """
    w = _root(c * c - (ey - ky) * (ey - ky))
    _fold_radius(events, at, step, kx - w, kx, ky, ey, a, along, h2)
    _fold_radius(events, at + 2 * step, step, kx + w, kx, ky, ey, a, along, h2)


@njit(inline="always", **JIT)
def _fold_radius(events, at, step, ex, kx, ky, ey, a, along, h2):
    """:func:`_radius` of ``a + ex`` where the knee folds the solve's way, else NaN."""
    up = ex * ky - ey * kx <= _FOLD_SLACK
    _radius(events, at, step, a + ex if up else math.nan, along, h2)


@njit(inline="always", **JIT)
def _line(events, at, s, c, x, y, ux, uy):
    """Write where the ray crosses the half-line from the hip at coxa angle ``atan2(s, c)``.

    NaN where it does not (parallel, or on the opposite half-line).
    """
    t = (y * s - x * c) / (ux * c - uy * s)
    on = (x + t * ux) * s + (y + t * uy) * c >= 0.0
    events[at] = t if on else math.nan


#: How many numbers :func:`ray_constants` gives for a leg.
N_RAY_CONSTANTS = 14


@njit(inline="always", **JIT)
def ray_constants(p, q, leg):
    """Return the leg's constants that :func:`ray_events` takes (:data:`N_RAY_CONSTANTS`).

    ``A`` and ``C``, the two reach and the two knee-reach radii, the two
    knees of the femur limits, the sine and cosine of the two coxa limits;
    ``q`` is the robot's boundary table (:func:`._params.pack_boundary_params`).
    """
    return (p[leg, PARAM_A], p[leg, PARAM_C],
            q[leg, BOUNDARY_REACH], q[leg, BOUNDARY_REACH + 1],
            q[leg, BOUNDARY_KNEE_REACH], q[leg, BOUNDARY_KNEE_REACH + 1],
            q[leg, BOUNDARY_KNEES], q[leg, BOUNDARY_KNEES + 1],
            q[leg, BOUNDARY_KNEES + 2], q[leg, BOUNDARY_KNEES + 3],
            q[leg, BOUNDARY_COXA], q[leg, BOUNDARY_COXA + 1],
            q[leg, BOUNDARY_COXA + 2], q[leg, BOUNDARY_COXA + 3])


@njit(**LLVM_INLINE_JIT)
def ray_events(events, at, step, x, y, ux, uy, ey, k):
    """Fill the :data:`MAX_EVENTS` slots of one ray with its crossings of every boundary curve.

    Slot ``i`` is ``events[at + i * step]``: ``step`` 1 for one ray's own
    scratch, ``RAY_LANES`` for rays side by side (:mod:`._exit_lanes`).
    ``(x, y)`` is the foot and ``(ux, uy)`` the unit direction in the leg
    frame (hip at the origin), ``ey`` the depth below the hip, ``k`` the
    leg's :func:`ray_constants`. Slots with no crossing are NaN. No loops:
    a loop over rays of this vectorises only without.
    """
    a, c = k[0], k[1]
    along = x * ux + y * uy
    h2 = x * x + y * y
    _circle(events, at, step, k[2], ey, a, along, h2)
    _circle(events, at + 4 * step, step, k[3], ey, a, along, h2)
    _circle(events, at + 8 * step, step, k[4], ey, a, along, h2)
    _circle(events, at + 12 * step, step, k[5], ey, a, along, h2)
    _knee_circle(events, at + 16 * step, step, k[6], k[7], c, ey, a, along, h2)
    _knee_circle(events, at + 20 * step, step, k[8], k[9], c, ey, a, along, h2)
    # phi jumps where E_x changes sign only above the femur joint
    _radius(events, at + 24 * step, step, a if ey <= 0.0 else math.nan, along, h2)
    _line(events, at + 26 * step, k[10], k[11], x, y, ux, uy)
    _line(events, at + 27 * step, k[12], k[13], x, y, ux, uy)
    _line(events, at + 28 * step, _SIN_PI, -1.0, x, y, ux, uy)
    events[at + 29 * step] = events[at + 30 * step] = events[at + 31 * step] = math.nan


@njit(**LLVM_INLINE_JIT)
def _next_event(events, at, step, t):
    """Smallest of the ray's slots (``events[at + i * step]``) beyond ``t``: inf when none.

    NaN slots never are. Four running minima, so the compares do not wait
    on each other, each a ``min`` of a select: the chained ``t < e < b``
    compiles to branches, which the geometry makes unpredictable (2.2x the
    time of ten calls, measured on the one-pose exit). Written out, four
    slots at a time, with no loop: a loop over rays of it then vectorises.
    """
    b = (math.inf, math.inf, math.inf, math.inf)
    b = _min_beyond(events, at, step, t, b)
    b = _min_beyond(events, at + 4 * step, step, t, b)
    b = _min_beyond(events, at + 8 * step, step, t, b)
    b = _min_beyond(events, at + 12 * step, step, t, b)
    b = _min_beyond(events, at + 16 * step, step, t, b)
    b = _min_beyond(events, at + 20 * step, step, t, b)
    b = _min_beyond(events, at + 24 * step, step, t, b)
    b = _min_beyond(events, at + 28 * step, step, t, b)  # MAX_EVENTS = 32 slots
    return min(min(b[0], b[1]), min(b[2], b[3]))


@njit(**LLVM_INLINE_JIT)
def _min_beyond(events, at, step, t, b):
    """Return the four running minima ``b`` of :func:`_next_event` after four more slots."""
    e0, e1 = events[at], events[at + step]
    e2, e3 = events[at + 2 * step], events[at + 3 * step]
    return (min(b[0], e0 if t < e0 else math.inf), min(b[1], e1 if t < e1 else math.inf),
            min(b[2], e2 if t < e2 else math.inf), min(b[3], e3 if t < e3 else math.inf))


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
def _exit_beyond(px, py, pz, ux, uy, p, q, leg, tol, events, at, step, t, last_in):
    """Go on with the search of :func:`exit_distance` from the crossing ``t``.

    The gap before ``t`` is inside, ``last_in`` its midpoint. One gap at a
    time: the gap after ``t``, and (should that gap be outside) the answer
    before ``t``, solved together.
    """
    while True:
        after = _next_event(events, at, step, t)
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


@njit(inline="always", **JIT)
def test_points(first, second, tol):
    """Where the search tests first: the answer before ``first``, and past it.

    The answer ``tol`` inside the first crossing (no nearer the foot than the
    first gap's midpoint), and the midpoint of the second gap.
    """
    return max(first - tol, 0.5 * first), 0.5 * (first + second)


@njit(inline="always", **JIT)
def _exit_along(px, py, pz, ux, uy, p, q, leg, tol, events, at, step):
    """Search the unit ray ``(ux, uy)`` as :func:`exit_distance` does, its slots filled."""
    first = _next_event(events, at, step, 0.0)
    if ends_at_foot(px, py, pz, ux, uy, p, q, leg, first):
        return 0.0
    second = _next_event(events, at, step, first)
    inside, after = test_points(first, second, tol)
    answer_in, next_in = _inside_both(px, py, pz, ux, uy, inside, after, p, q, leg)
    return exit_decided(px, py, pz, ux, uy, p, q, leg, tol, events, at, step, first, second,
                        inside, after, answer_in, next_in)


@njit(inline="always", **JIT)
def ends_at_foot(px, py, pz, ux, uy, p, q, leg, first):
    """Whether the search's answer is 0 from the first crossing alone.

    The gap before the first crossing holds the foot itself, unless the
    crossing is so near that rounding could have put it on the wrong side:
    then the foot is solved. Past every boundary (no crossing) it cannot be
    inside, but the search stops.
    """
    return (first < _NEAR and not _inside(px, py, pz, ux, uy, 0.0, p, q, leg)) or first == math.inf


@njit(inline="always", **JIT)
def exit_decided(px, py, pz, ux, uy, p, q, leg, tol, events, at, step, first, second,
                 inside, after, answer_in, next_in):
    """Return the search's answer past :func:`ends_at_foot`, given its crossings and tests.

    ``inside, after``: the two :func:`test_points`; ``answer_in`` and
    ``next_in``: whether the foot is inside at them. Most rays leave at their first crossing, so the
    second gap and the answer before the first crossing are solved together,
    not one gap after the other, and the answer, being in the first gap,
    stands for it: the decisions are those of a gap-by-gap search wherever
    the ``ok`` of each gap is one (which the crossings are there to make so).
    """
    mid = 0.5 * first
    # the answer is in the first gap, whose ok is the foot's: only where it is
    # outside is the gap's midpoint solved, to tell a foot outside (0) from a
    # boundary that rounding put before the answer (a bisection)
    if not (answer_in or _inside(px, py, pz, ux, uy, mid, p, q, leg)):
        return 0.0
    if second == math.inf:
        return first
    if next_in:
        return _exit_beyond(px, py, pz, ux, uy, p, q, leg, tol, events, at, step, second, after)
    if answer_in:
        return inside
    return _bisect(px, py, pz, ux, uy, mid, inside, p, q, leg, tol)


@njit(inline="always", **JIT)
def ray_frame(px, py, pz, dx, dy, k):
    """Return the ray in the leg's frame: ``fit, ux, uy, x, y, leg_ux, leg_uy, ey``.

    ``k`` is the leg's :func:`._leg.ik_constants` (its hip and mount angle
    come first). ``ux, uy`` is the unit direction in the body frame,
    ``(x, y)`` the foot and ``(leg_ux, leg_uy)`` the direction in the leg
    frame (hip at the origin, as :func:`._leg.solve_leg_reach`), ``ey`` the
    depth below the hip. Not ``fit`` (the rest are then not numbers to read):
    a zero or non-finite direction, or a non-finite foot, whose distance is
    NaN. No branch: a loop over rays of it vectorises.
    """
    norm = math.sqrt(dx * dx + dy * dy)
    fit = ((norm > 0.0) & (norm < math.inf) & math.isfinite(px) & math.isfinite(py)
           & math.isfinite(pz))
    ux, uy = dx / norm, dy / norm
    hx, hy, hz, cg, sg = k[0], k[1], k[2], k[3], k[4]
    x = cg * (px - hx) + sg * (py - hy)
    y = cg * (py - hy) - sg * (px - hx)
    return fit, ux, uy, x, y, cg * ux + sg * uy, cg * uy - sg * ux, hz - pz


@njit(inline="always", **JIT)
def _one_ray(px, py, pz, dx, dy, p, q, leg, events):
    """Fill ``events`` (its own, step 1) with the ray's crossings where it fits.

    Returns ``fit, ux, uy`` of :func:`ray_frame`; nothing is written where it
    does not fit.
    """
    fit, ux, uy, x, y, leg_ux, leg_uy, ey = ray_frame(px, py, pz, dx, dy,
                                                       ik_constants(p, leg))
    if fit:
        ray_events(events, 0, 1, x, y, leg_ux, leg_uy, ey, ray_constants(p, q, leg))
    return fit, ux, uy


@njit(**LEAF_JIT)
def exit_distance(px, py, pz, dx, dy, p, q, leg, tol, events):
    """How far the foot ``(px, py, pz)`` moves along ``(dx, dy)`` inside the workspace.

    The same answer as :func:`._boundary.boundary_distance_leg` (0 outside,
    NaN for a zero or non-finite direction or a non-finite foot, otherwise
    within ``tol`` inside the boundary), with no part of the workspace
    stepped over. ``q`` is the robot's boundary table, ``events`` scratch of
    :data:`MAX_EVENTS` floats.
    """
    fit, ux, uy = _one_ray(px, py, pz, dx, dy, p, q, leg, events)
    if not fit:
        return math.nan
    return _exit_along(px, py, pz, ux, uy, p, q, leg, tol, events, 0, 1)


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
    fit, ux, uy = _one_ray(px, py, pz, dx, dy, p, q, leg, events)
    if not fit:
        return math.nan, math.nan
    for i in range(MAX_EVENTS):
        reverse[i] = -events[i]
    return (_exit_along(px, py, pz, ux, uy, p, q, leg, tol, events, 0, 1),
            _exit_along(px, py, pz, -ux, -uy, p, q, leg, tol, reverse, 0, 1))
