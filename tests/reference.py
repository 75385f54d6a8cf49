"""Slow plain-Python references of every kernel.

Written independently of the package, from the report's equations as stated
(eqs. 1-14) with the repairs listed in docs/design.md, one leg at a time with the math
module, so the kernels can be checked against something simple.
"""

import itertools
import math

import numpy as np

import pentapod_kin as pk

ACOS_CLAMP = 1e-12


def _leg_constants(robot, leg):
    return (
        [float(v) for v in robot.hip_positions[leg]],
        float(robot.mount_angles[leg]),
        robot.coxa,
        robot.femur,
        robot.tibia,
        [[float(v) for v in row] for row in robot.joint_limits[leg]],
    )


def _acos(value):
    if abs(value) > 1.0 + ACOS_CLAMP or math.isnan(value):
        return None
    return math.acos(min(1.0, max(-1.0, value)))


def ik_leg(robot, leg, foot):
    """(theta, phi, alpha) or None for an unreachable foot (ignores limits)."""
    (hx, hy, hz), gamma, a, b, c, _ = _leg_constants(robot, leg)
    px, py, pz = (float(v) for v in foot)
    if not all(math.isfinite(v) for v in (px, py, pz)):
        return None
    # eq. 13 rotated by -gamma: body frame -> leg frame, hip at the origin
    x = (px - hx) * math.cos(-gamma) - (py - hy) * math.sin(-gamma)
    y = (px - hx) * math.sin(-gamma) + (py - hy) * math.cos(-gamma)
    theta = math.atan2(x, y)  # eq. 1 (atan2)
    reach = math.sqrt(x * x + y * y)  # eq. 2
    a_x, a_y = a * math.sin(theta), a * math.cos(theta)  # eqs. 5, 6
    e_x = math.hypot(x - a_x, y - a_y)  # eq. 7 as written: a distance
    if reach < a:  # ... signed: the foot is inside the coxa tip
        e_x = -e_x
    e_y = hz - pz
    d = math.hypot(e_x, e_y)
    alpha = _acos((b * b + c * c - d * d) / (2 * b * c))  # eq. 4
    if alpha is None or d == 0.0:
        return None
    c_ang = _acos((b * b + d * d - c * c) / (2 * b * d))  # law of cosines, not eq. 10
    if c_ang is None:
        return None
    e = math.atan2(e_x, e_y)  # eq. 11 (atan2)
    phi = 1.5 * math.pi - c_ang - e  # eq. 12
    return theta, phi, alpha


def within_limits(robot, leg, angles):
    limits = _leg_constants(robot, leg)[5]
    return all(lo <= q <= hi for q, (lo, hi) in zip(angles, limits, strict=True))


def inverse(robot, feet):
    """Angles and mask for feet (..., n_legs, 3), by a Python loop over legs."""
    feet = np.asarray(feet, dtype=float)
    angles = np.full(feet.shape, np.nan)
    ok = np.zeros(feet.shape[:-1], dtype=bool)
    for index in np.ndindex(feet.shape[:-1]):
        q = ik_leg(robot, index[-1], feet[index])
        if q is not None and within_limits(robot, index[-1], q):
            angles[index] = q
            ok[index] = True
    return angles, ok


def in_workspace(robot, feet):
    """Reach-and-joint-limits check, the mask of :func:`inverse`."""
    return inverse(robot, feet)[1]


def leg_points_leg(robot, leg, q):
    """Hip, femur joint, knee and foot of one leg, by chained rotations."""
    (hx, hy, hz), gamma, a, b, c, _ = _leg_constants(robot, leg)
    theta, phi, alpha = (float(v) for v in q)
    # unit vector of the coxa in the body frame: theta from the leg's y axis
    heading = gamma + math.pi / 2 - theta
    ux, uy = math.cos(heading), math.sin(heading)
    femur_elevation = math.pi - phi
    tibia_elevation = femur_elevation - (math.pi - alpha)  # knee bends down
    radial = [0.0, a]
    height = [0.0, 0.0]
    radial.append(radial[-1] + b * math.cos(femur_elevation))
    height.append(b * math.sin(femur_elevation))
    radial.append(radial[-1] + c * math.cos(tibia_elevation))
    height.append(height[-1] + c * math.sin(tibia_elevation))
    pairs = zip(radial, height, strict=True)
    return np.array([[hx + r * ux, hy + r * uy, hz + z] for r, z in pairs])


def forward(robot, angles):
    """Feet for angles (..., n_legs, 3), by a Python loop over legs."""
    angles = np.asarray(angles, dtype=float)
    feet = np.empty(angles.shape)
    for index in np.ndindex(angles.shape[:-1]):
        feet[index] = leg_points_leg(robot, index[-1], angles[index])[-1]
    return feet


def inverse_posed(robot, body_pose, feet_world):
    """Angles and mask for world feet (..., n_legs, 3) under body poses (..., 6):
    each foot taken into the body frame, R^T (w - p), then :func:`inverse`."""
    pose = np.asarray(body_pose, dtype=float)
    feet = np.asarray(feet_world, dtype=float)
    batch = np.broadcast_shapes(pose.shape[:-1], feet.shape[:-2])
    pose = np.broadcast_to(pose, (*batch, 6))
    feet = np.broadcast_to(feet, (*batch, robot.n_legs, 3))
    body = np.empty(feet.shape)
    for index in np.ndindex(batch):
        r = rotation(pose[index])
        body[index] = (feet[index] - pose[index][:3]) @ r
    return inverse(robot, body)


def forward_posed(robot, body_pose, angles):
    """World feet for angles (..., n_legs, 3) under body poses (..., 6): p + R b."""
    pose = np.asarray(body_pose, dtype=float)
    angles = np.asarray(angles, dtype=float)
    batch = np.broadcast_shapes(pose.shape[:-1], angles.shape[:-2])
    pose = np.broadcast_to(pose, (*batch, 6))
    body = forward(robot, np.broadcast_to(angles, (*batch, robot.n_legs, 3)))
    world = np.empty(body.shape)
    for index in np.ndindex(batch):
        world[index] = pose[index][:3] + body[index] @ rotation(pose[index]).T
    return world


def leg_points(robot, angles):
    angles = np.asarray(angles, dtype=float)
    points = np.empty((*angles.shape[:-1], 4, 3))
    for index in np.ndindex(angles.shape[:-1]):
        points[index] = leg_points_leg(robot, index[-1], angles[index])
    return points


# --- workspace and gait kernels (plain NumPy; the dense scan leans on in_workspace,
# itself checked against the references above) ---

#: Resolution of the dense scan along a ray, metres.
DENSE_STEP = 1e-5


def boundary_distance_dense(robot, foot, direction, leg, length=0.6):
    """First exit along a ray by a dense scan of ``in_workspace`` (one foot of one leg)."""
    u = np.asarray(direction, float) / np.hypot(*direction)
    t = np.arange(0.0, length, DENSE_STEP)
    feet = np.repeat(robot.neutral_feet[None], t.size, axis=0)
    feet[:, leg, :2] = foot[:2] + t[:, None] * u
    feet[:, leg, 2] = foot[2]
    ok = pk.in_workspace(robot, feet)[:, leg]
    if not ok[0]:
        return 0.0
    return t[np.argmin(ok) - 1] if not ok.all() else t[-1]


def _foot_ok(robot, leg, foot):
    q = ik_leg(robot, leg, foot)
    return q is not None and within_limits(robot, leg, q)


def boundary_crossings(robot, leg, foot, u):
    """Every ``t > 0`` where the ray ``foot + t u`` (horizontal, unit ``u``) may cross a limit.

    In the leg's vertical plane at the ray's depth: the circles about the femur
    joint of the reach and knee limits, the circles of radius C about the knee
    at each femur limit (both arcs), and ``E_x = 0``; about the hip, the
    vertical planes of the coxa limits and of ``theta = pi`` (both halves).
    """
    (hx, hy, hz), gamma, a, b, c, limits = _leg_constants(robot, leg)
    cg, sg = math.cos(gamma), math.sin(gamma)
    x, y = cg * (foot[0] - hx) + sg * (foot[1] - hy), cg * (foot[1] - hy) - sg * (foot[0] - hx)
    ux, uy = cg * u[0] + sg * u[1], cg * u[1] - sg * u[0]
    ey = hz - foot[2]
    centres = [((0.0, 0.0), abs(b - c)), ((0.0, 0.0), b + c)]
    centres += [((0.0, 0.0), math.sqrt(b * b + c * c - 2 * b * c * math.cos(al)))
                for al in limits[2]]
    centres += [((b * math.sin(1.5 * math.pi - ph), b * math.cos(1.5 * math.pi - ph)), c)
                for ph in limits[1]]
    reaches = [0.0]  # E_x = 0
    for (kx, ky), radius in centres:
        if radius * radius >= (ey - ky) ** 2:
            w = math.sqrt(radius * radius - (ey - ky) ** 2)
            reaches += [kx - w, kx + w]
    ts = []
    for ex in reaches:
        r = a + ex
        # |(x, y) + t (ux, uy)| = r
        half_b, cc = x * ux + y * uy, x * x + y * y - r * r
        if r >= 0.0 and half_b * half_b >= cc:
            root = math.sqrt(half_b * half_b - cc)
            ts += [-half_b - root, -half_b + root]
    for theta in (*limits[0], math.pi):
        # (x + t ux, y + t uy) parallel to (sin theta, cos theta)
        s, co = math.sin(theta), math.cos(theta)
        if ux * co - uy * s != 0.0:
            ts.append((y * s - x * co) / (ux * co - uy * s))
    return sorted(t for t in ts if t > 0.0)


def boundary_distance_exact(robot, foot, direction, leg, tol=1e-10):
    """First exit along a ray from the limits' closed forms, checked by :func:`ik_leg`.

    The ``ok`` of the reference solve is constant between consecutive
    :func:`boundary_crossings`; the first gap whose midpoint is outside holds
    the exit at its start, which a bisection with the reference solve pins to
    ``tol`` (from the inside).
    """
    u = np.asarray(direction, float) / math.hypot(*direction)
    foot = [float(v) for v in foot]

    def ok(t):
        return _foot_ok(robot, leg, (foot[0] + t * u[0], foot[1] + t * u[1], foot[2]))

    if not ok(0.0):
        return 0.0
    last_in = t = 0.0
    for after in boundary_crossings(robot, leg, foot, u):
        if not ok(0.5 * (t + after)):
            break
        last_in, t = 0.5 * (t + after), after
    outside = 0.5 * (t + after)
    while outside - last_in > tol:
        mid = 0.5 * (last_in + outside)
        last_in, outside = (mid, outside) if ok(mid) else (last_in, mid)
    return last_in


def support_margin(points_xy, com_xy):
    """Signed distance of ``com_xy`` to the convex hull of ``points_xy``, positive inside."""
    pts = np.unique(np.asarray(points_xy, float), axis=0)
    com = np.asarray(com_xy, float)
    if len(pts) == 0:
        return -np.inf
    if len(pts) == 1:
        return -float(np.hypot(*(com - pts[0])))
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    hull = []
    for sweep in (pts, pts[::-1]):
        part = []
        for q in sweep:
            while len(part) >= 2 and cross(part[-2], part[-1], q) <= 0:
                part.pop()
            part.append(q)
        hull.extend(part[:-1])
    hull = np.array(hull)

    def segment_distance(a, b):
        ab = b - a
        length2 = np.dot(ab, ab)  # 0 for corners that coincide, as far as float64 sees
        s = 0.0 if length2 == 0.0 else np.clip(np.dot(com - a, ab) / length2, 0.0, 1.0)
        return float(np.hypot(*(com - (a + s * ab))))

    edges = list(zip(hull, np.roll(hull, -1, axis=0), strict=True))
    distance = min(segment_distance(a, b) for a, b in edges)
    if len(hull) < 3:
        return -distance
    inside = all(cross(a, b, com) >= 0 for a, b in edges)
    return distance if inside else -distance


def _cross2(u, v):
    return u[0] * v[1] - u[1] * v[0]


def nearest_in_triangle(corners, point, margin):
    """Nearest point to ``point`` at least ``margin`` inside a triangle, by vectors, and
    the triangle's inradius (twice the area over the perimeter).

    The inward-shifted edges are intersected for the shrunk triangle; the point
    itself if inside it, else the nearest point of its edges. If ``margin``
    reaches the inradius, the incentre.
    """
    corners = np.asarray(corners, float)
    a, b, c = corners
    if _cross2(b - a, c - a) < 0:
        b, c = c, b
    ring = [a, b, c]
    edges = list(zip(ring, ring[1:] + ring[:1], strict=True))
    lengths = [math.hypot(*(q - p)) for p, q in edges]  # no underflow of the squares
    perimeter = sum(lengths)
    if perimeter == 0.0:  # one point three times: no inside
        return a, 0.0
    inradius = abs(_cross2(b - a, c - a)) / perimeter
    if margin >= inradius:
        # incentre: corners weighted by their opposite sides (|bc|, |ca|, |ab|)
        return (lengths[1] * a + lengths[2] * b + lengths[0] * c) / perimeter, inradius
    lines = [(p + margin * np.array([-(q - p)[1], (q - p)[0]]) / np.linalg.norm(q - p), q - p)
             for p, q in edges]
    shrunk = []
    for (p1, e1), (p2, e2) in zip(lines[-1:] + lines[:-1], lines, strict=True):
        shrunk.append(p1 + _cross2(p2 - p1, e2) / _cross2(e1, e2) * e1)
    point = np.asarray(point, float)
    sides = list(zip(shrunk, shrunk[1:] + shrunk[:1], strict=True))
    if all(_cross2(q - p, point - p) >= 0 for p, q in sides):
        return point, inradius
    candidates = [p + np.clip(np.dot(point - p, q - p) / np.dot(q - p, q - p), 0, 1) * (q - p)
                  for p, q in sides]
    return min(candidates, key=lambda x: np.linalg.norm(point - x)), inradius


def nearest_inside(points, point, margin):
    """Over every triangle of ``points``: the nearest point to ``point`` at least
    ``margin`` inside one, and True; else the incentre of the widest one, and False."""
    found = []
    widest = None
    for i, j, k in itertools.combinations(range(len(points)), 3):
        x, inradius = nearest_in_triangle(points[[i, j, k]], point, margin)
        if inradius > margin:
            found.append(x)
        elif widest is None or inradius > widest[1]:
            widest = (x, inradius)
    if found:
        return min(found, key=lambda x: np.linalg.norm(point - x)), True
    return widest[0], False


def rotation(body):
    """Rz(yaw) Ry(pitch) Rx(roll) of each row of body (..., 6)."""
    roll, pitch, yaw = body[..., 3], body[..., 4], body[..., 5]
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
        np.stack([-sp, cp * sr, cp * cr], -1),
    ], -2)


def first_lift_pose(robot, pose, feet, stance, leg, offsets, need, lift, com=(0.0, 0.0)):
    """First body offset from which ``leg`` lifts with ``need`` of margin (about the
    centre of mass, ``com`` from the body origin in the world) and every stance foot
    is in reach where it stands and ``lift`` above; -1 if none."""
    r = rotation(np.asarray(pose, float))
    others = np.asarray(stance, bool).copy()
    others[leg] = False
    for k, (dx, dy) in enumerate(offsets):
        centre = np.array([pose[0] + dx, pose[1] + dy, pose[2]])
        if support_margin(feet[others, :2], centre[:2] + com) < need:
            continue
        reachable = True
        for dz in (0.0, lift):
            body = (feet + [0.0, 0.0, dz] - centre) @ r  # R^T (p - c), row by row
            ok = in_workspace(robot, body)
            reachable &= bool(ok[stance].all())
        if reachable:
            return k
    return -1


def _smoothstep_profile(u, rise):
    """Horizontal progress (quintic ease) and height fraction (cubic) at swing phase u."""
    s = min(max((u - rise) / (1.0 - 2.0 * rise), 0.0), 1.0)
    r = min(min(u, 1.0 - u) / rise, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5, 3 * r**2 - 2 * r**3


def swing_point(u0, u1, foot, target, z0, lift, rise):
    """Swing foot at phase u1 from ``foot`` at u0: the fraction of the way left to the
    target that the ease covers, the height line plus lift, the offset at u0 fading out."""
    (x, y, z), (tx, ty, tz) = foot, target
    s0, h0 = _smoothstep_profile(u0, rise)
    s1, h1 = _smoothstep_profile(u1, rise)
    f = (s1 - s0) / (1.0 - s0) if s0 < 1.0 else 1.0
    path0 = z0 + (tz - z0) * s0 + lift * h0
    fade = (1.0 - u1) / (1.0 - u0) if u0 < 1.0 else 0.0
    z1 = z0 + (tz - z0) * s1 + lift * h1 + (z - path0) * fade
    if s0 >= 1.0 and u1 < 1.0:
        z1 = max(z1, tz)
    return x + (tx - x) * f, y + (ty - y) * f, z1


def swing_time(robot, leg, foot, target, lift, servo_speed, min_time, samples, rise):
    """Sum over the path samples of the largest joint change, over the servo speed
    (at least min_time); -1 if a sample is out of reach."""
    foot, target = np.asarray(foot, float), np.asarray(target, float)
    previous, total = None, 0.0
    for i in range(samples + 1):
        s, h = _smoothstep_profile(i / samples, rise)
        point = foot + (target - foot) * s + [0.0, 0.0, lift * h]
        q = ik_leg(robot, leg, point)
        if q is None or not within_limits(robot, leg, q):
            return -1.0
        if previous is not None:
            total += max(abs(a - b) for a, b in zip(q, previous, strict=True))
        previous = q
    return max(total / servo_speed, min_time)


def _integrate(pose, twist, duration):
    """Body pose after ``duration`` at a constant body-frame twist (an exact arc)."""
    vx, vy, wz = twist
    yaw = pose[5]
    if abs(wz * duration) > 1e-9:
        dx = (math.sin(yaw + wz * duration) - math.sin(yaw)) / wz
        dy = (math.cos(yaw) - math.cos(yaw + wz * duration)) / wz
        moved = (vx * dx - vy * dy, vx * dy + vy * dx)
    else:
        moved = (duration * (vx * math.cos(yaw) - vy * math.sin(yaw)),
                 duration * (vx * math.sin(yaw) + vy * math.cos(yaw)))
    out = np.array(pose, float)
    out[:2] += moved
    out[5] += wz * duration
    return out


def body_scale(robot, pose, twist, dt, feet, stance, prev, max_step, min_margin, lift,
               bisections):
    """Largest scale of ``twist`` (bisection, as the planner's) keeping every stance foot
    in limits, within max_step of ``prev``, liftable (if it was) and the margin; no swings
    held or legs due."""
    feet = np.asarray(feet, float)

    def reachable(i, body_pose, dz=0.0):
        q = ik_leg(robot, i, (feet[i] + [0.0, 0.0, dz] - body_pose[:3]) @ rotation(body_pose))
        return q if q is not None and within_limits(robot, i, q) else None

    liftable = [bool(stance[i]) and reachable(i, pose, lift) is not None
                for i in range(len(feet))]
    floor = min(min_margin, support_margin(feet[stance, :2], pose[:2]))

    def fits(scale):
        new = _integrate(pose, np.asarray(twist) * scale, dt)
        for i in np.flatnonzero(stance):
            q = reachable(i, new)
            if q is None or max(abs(a - b) for a, b in zip(q, prev[i], strict=True)) > max_step:
                return False
            if liftable[i] and reachable(i, new, lift) is None:
                return False
        return support_margin(feet[stance, :2], new[:2]) >= floor

    if fits(1.0):
        return 1.0
    low, high = 0.0, 1.0
    for _ in range(bisections):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if fits(mid) else (low, mid)
    return low


# --- bound kernels (bench only: the divisions, square roots and bytes of the solve) ---


def bound_divsqrt(src):
    """``(dst, ok, mask)`` of the divsqrt bound kernels for flat ``src`` (3 L,), one leg at a time.

    Leg ``j`` is ``src[j], src[L + j], src[2 L + j]``.
    """
    n = len(src) // 3
    dst, ok, mask = np.empty(3 * n), np.empty(n, dtype=bool), np.empty(n, dtype=bool)
    for j in range(n):
        x, y, z = (float(v) for v in (src[j], src[n + j], src[2 * n + j]))
        q1, q2, q3 = x / y, y / z, z / x
        r1, r2 = math.sqrt(x * x + y * y), math.sqrt(y * y + z * z)
        dst[j], dst[n + j], dst[2 * n + j] = q1 + r1, q2 + r2, q3
        ok[j] = r1 > r2
        mask[j] = q1 + q2 + r1 > q3 + r2
    return dst, ok, mask


def bound_stream(src):
    """``(dst, ok, mask)`` of the stream bound kernels for flat ``src`` (3 L,)."""
    n = len(src) // 3
    x, y, z = (np.asarray(src[k * n:(k + 1) * n], dtype=float) for k in range(3))
    return np.concatenate([x + 1.0, y + 1.0, z + 1.0]), x > y, x + y > z


# --- servo kernels: pulse widths and the two-timer events of one frame ---


def channel_pulses(servo_map, angles):
    """Pulse widths in channel order of one pose, from the calibration formula, or None."""
    robot = servo_map.robot
    out = [0.0] * (3 * robot.n_legs)
    for leg in range(robot.n_legs):
        for j in range(3):
            q = float(angles[leg][j])
            lo, hi = (float(v) for v in robot.joint_limits[leg, j])
            if not lo <= q <= hi:
                return None
            scale = (float(servo_map.at_180_us[leg, j]) - float(servo_map.at_0_us[leg, j]))
            gain = float(servo_map.directions[leg, j]) * scale / math.pi
            bias = (float(servo_map.at_0_us[leg, j]) + scale * float(servo_map.offsets[leg, j])
                    / math.pi + float(servo_map.trim_us[leg, j]))
            low, high = (float(v) for v in servo_map.pulse_range_us[leg, j])
            out[int(servo_map.channels[leg, j])] = min(max(q * gain + bias, low), high)
    return out


def two_timer_events(pulses, tick, gap):
    """``(times, pins)`` of the two-timer schedule of ``pulses``: rounded to the tick,
    sorted, ticks closer than ``max(1, gap / tick)`` merged in chains at their
    middle (rounded down) when ``gap > tick``."""
    by_tick = sorted((round(p / tick), channel) for channel, p in enumerate(pulses))
    groups = [[by_tick[0]]]
    for entry in by_tick[1:]:
        if entry[0] - groups[-1][-1][0] >= max(1.0, gap / tick):
            groups.append([])
        groups[-1].append(entry)
    times, pins = [], []
    for group in groups:
        first, last = group[0][0], group[-1][0]
        times.append((first if gap <= tick else math.floor(0.5 * (first + last))) * tick)
        pins.append(tuple(sorted(channel for _, channel in group)))
    return times, pins


# --- gait glue kernels: look-ahead, foothold search, swing masks ---


def stance_times(robot, feet_body, command, only, lift, margin):
    """Seconds each stance foot (body frame) has left under ``command``: the nearer
    boundary (ground, ``lift`` above) less ``margin``, over its speed; inf if still."""
    vx, vy, wz = command
    out = []
    for leg, (x, y, z) in enumerate(feet_body):
        moving = only < 0 or leg == only
        mx, my = (-vx + wz * y, -vy - wz * x) if moving else (0.0, 0.0)
        speed = math.hypot(mx, my)
        if speed <= 1e-9:
            out.append(math.inf)
            continue
        room = min(boundary_distance_exact(robot, (x, y, z + h), (mx, my), leg)
                   for h in (0.0, lift))
        out.append(max(room - margin, 0.0) / speed)
    return out


def chord_halves(robot, leg, neutral, along, offsets, span, lift, margin):
    """Bases and half-stances of the chords of a foothold band (see the kernel)."""
    across = (-along[1], along[0])
    bases, halves = [], []
    for o in offsets:
        base = (neutral[0] + span * o * across[0], neutral[1] + span * o * across[1])
        rooms = [boundary_distance_exact(robot, (base[0], base[1], neutral[2] + h),
                                         (sign * along[0], sign * along[1]), leg)
                 for h in (0.0, lift) for sign in (1.0, -1.0)]
        bases.append(base)
        halves.append(min(rooms) - margin)
    return bases, halves


def best_duty(halves, touch, swing, level, command):
    """Index of the fit candidate with the largest stance / (stance + swing), or -1."""
    vx, vy, wz = command
    best, best_duty = -1, -math.inf
    for i, (h, (x, y, _), s, ok) in enumerate(zip(halves, touch, swing, level, strict=True)):
        if h > 0 and s > 0 and ok:
            stance = 2.0 * h / max(math.hypot(-vx + wz * y, -vy - wz * x), 1e-9)
            if stance / (stance + s) > best_duty:
                best, best_duty = i, stance / (stance + s)
    return best


def swing_masks(contact, active, phase, rise):
    """Rows swing, lowered, held (rising or lowered), moving across, per foot."""
    swing = [not c and a for c, a in zip(contact, active, strict=True)]
    lowered = [s and u >= 1.0 - rise for s, u in zip(swing, phase, strict=True)]
    rising = [s and u <= rise for s, u in zip(swing, phase, strict=True)]
    return [swing, lowered, [r or d for r, d in zip(rising, lowered, strict=True)],
            [s and not d for s, d in zip(swing, lowered, strict=True)]]


def acceleration_scale(twist, velocity, linear, angular, samples=20001):
    """Largest sampled s in [0, 1] with |s (vx, vy) - v| <= linear and |s wz - w| <= angular.

    Where no s keeps a limit, the s that changes that part least (sampled).
    """
    s = np.linspace(0.0, 1.0, samples)
    best = 1.0
    for part, limit in (([0, 1], linear), ([2], angular)):
        t, v = np.asarray(twist)[part], np.asarray(velocity)[part]
        if not np.any(t):
            continue
        change = np.linalg.norm(s[:, None] * t - v, axis=1)
        ok = change <= limit
        best = min(best, s[ok].max() if ok.any() else s[np.argmin(change)])
    return best


def roll_feet(robot, pose0, angles0, pose1, angles1, rolling, radius, normal, feet):
    """Stance ball feet rolled: each centre moved by ``radius (w x normal)``.

    ``w`` is the exact rotation vector (angle times axis) of the shank from
    the first pose and angles to the second, its frame built from the leg's
    points: the shank from knee to foot, the leg plane's normal ``z x u``
    (``u`` from hip to femur joint) and their cross product, in the world.
    """
    def frame(pose, q, leg):
        hip, femur, knee, foot = leg_points_leg(robot, leg, q)
        d = (foot - knee) / np.linalg.norm(foot - knee)
        u = (femur - hip) / np.linalg.norm(femur - hip)
        a = np.cross([0.0, 0.0, 1.0], u)
        return rotation(np.asarray(pose, dtype=float)) @ np.column_stack([d, a, np.cross(d, a)])

    out = np.array(feet, dtype=float)
    for leg in np.flatnonzero(rolling):
        turn = frame(pose1, angles1[leg], leg) @ frame(pose0, angles0[leg], leg).T
        angle = math.acos(min(1.0, max(-1.0, (np.trace(turn) - 1.0) / 2.0)))
        axial = np.array([turn[2, 1] - turn[1, 2], turn[0, 2] - turn[2, 0],
                          turn[1, 0] - turn[0, 1]]) / 2.0
        w = axial * (angle / math.sin(angle)) if angle > 1e-12 else axial
        out[leg] += radius * np.cross(w, normal)
    return out
