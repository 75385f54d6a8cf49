"""Gait on real ground: terrain, body height and attitude, with every invariant of the
flat-ground walk (tests/test_gait.py's check_trajectory) checked on every row."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin import terrain
from pentapod_kin.gait import (
    GaitParams,
    Planner,
    Trajectory,
    simulate,
    sit_down,
    stand_up,
)
from pentapod_kin.gait.centre_of_mass import MassPoints
from pentapod_kin.gait.crawl import first_lift_pose, offset_grid
from pentapod_kin.gait.stability import nearest_inside

from . import reference
from .test_gait import check_trajectory

DT = 0.01
ROBOT = pk.Robot()

#: Required stability margins: on slopes and rough ground, and elsewhere (metres;
#: docs/design.md, "Test thresholds").
ROUGH_MARGIN = 0.005
FLAT_MARGIN = 0.01
#: The report's 25% rule: flat progress / terrain progress for the same commands.
MAX_TIME_RATIO = 1.25
#: Body height over the plane fitted to the stance feet, against stand_height
#: (metres): on a plane; on blocks (the planner fits the footholds once the swings
#: land, and settles at a finite speed).
PLANE_HEIGHT_M = 0.001
ROUGH_HEIGHT_M = 0.015
#: Body tilt against the ground plane with attitude="ground" (radians).
TILT_RAD = math.radians(1.0)

#: The maneuver: (seconds, (vx, vy, wz)).
MANEUVER = [
    (6.0, (0.15, 0.0, 0.0)),
    (6.0, (0.0, 0.15, 0.0)),
    (4.0, (0.0, 0.0, 0.6)),
    (6.0, (-0.1, -0.1, 0.0)),
]
COMMANDS = np.concatenate([np.tile(c, (round(s / DT), 1)) for s, c in MANEUVER])

TERRAINS = {
    **{f"incline-{d}deg": terrain.incline(0.10, math.radians(d)) for d in (0, 90, 180, 270, 45)},
    "blocks-20mm": terrain.random_blocks(max_height=0.02, seed=1),
    "blocks-20mm-b": terrain.random_blocks(max_height=0.02, seed=7),
}


def progress(traj):
    """Horizontal path length of the body centre plus body_radius times the angle turned."""
    path = np.hypot(*np.diff(traj.body[:, :2], axis=0).T).sum()
    return path + ROBOT.body_radius * np.abs(np.diff(traj.body[:, 5])).sum()


@pytest.fixture(scope="module")
def flat_walk():
    traj = simulate(ROBOT, COMMANDS, dt=DT)
    check_trajectory(ROBOT, traj, DT, FLAT_MARGIN)
    print(f"flat: progress {progress(traj):.3f} m, min margin {traj.margin.min() * 1e3:.1f} mm")
    return traj


@pytest.mark.parametrize("name", TERRAINS)
def test_maneuver_on_terrain_within_the_time_rule(name, flat_walk):
    ground = TERRAINS[name]
    traj = simulate(ROBOT, COMMANDS, dt=DT, terrain=ground, min_margin=ROUGH_MARGIN)
    check_trajectory(ROBOT, traj, DT, ROUGH_MARGIN, ground=ground)
    ratio = progress(flat_walk) / progress(traj)
    print(f"{name}: time ratio {ratio:.3f}, min margin {traj.margin.min() * 1e3:.1f} mm")
    assert ratio <= MAX_TIME_RATIO
    # level body, standing over the ground plane under its feet
    np.testing.assert_array_equal(traj.body[:, 3:5], 0.0)
    tolerance = ROUGH_HEIGHT_M if name.startswith("blocks") else PLANE_HEIGHT_M
    for i in range(0, traj.t.size, 50):
        feet = traj.feet[i, traj.contact[i]]
        design = np.column_stack([np.ones(len(feet)), feet[:, :2] - traj.body[i, :2]])
        under = np.linalg.lstsq(design, feet[:, 2], rcond=None)[0][0]
        assert abs(traj.body[i, 2] - under - ROBOT.stand_height) <= tolerance


def test_flat_terrain_matches_the_default(flat_walk):
    traj = simulate(ROBOT, COMMANDS[:300], dt=DT, terrain=terrain.flat())
    np.testing.assert_array_equal(traj.body, flat_walk.body[:301])
    np.testing.assert_array_equal(traj.angles, flat_walk.angles[:301])


def test_raised_flat_ground():
    ground = terrain.flat(0.05)
    traj = simulate(ROBOT, COMMANDS[:600], dt=DT, terrain=ground)
    check_trajectory(ROBOT, traj, DT, FLAT_MARGIN, ground=ground)
    np.testing.assert_allclose(traj.body[:, 2], 0.05 + ROBOT.stand_height, atol=1e-12)


@pytest.mark.parametrize("direction_deg", [0, 135])
def test_attitude_follows_the_ground_plane(direction_deg, flat_walk):
    direction = math.radians(direction_deg)
    ground = terrain.incline(0.10, direction)
    traj = simulate(ROBOT, COMMANDS, dt=DT, terrain=ground, min_margin=ROUGH_MARGIN,
                    attitude="ground")
    check_trajectory(ROBOT, traj, DT, ROUGH_MARGIN, ground=ground)
    ratio = progress(flat_walk) / progress(traj)
    print(f"incline-{direction_deg}deg, attitude ground: time ratio {ratio:.3f}, "
          f"min margin {traj.margin.min() * 1e3:.1f} mm")
    assert ratio <= MAX_TIME_RATIO
    normal = np.array([-0.1 * math.cos(direction), -0.1 * math.sin(direction), 1.0])
    normal /= np.linalg.norm(normal)
    roll, pitch, yaw = traj.body[:, 3], traj.body[:, 4], traj.body[:, 5]
    body_z = np.stack([np.cos(yaw) * np.sin(pitch) * np.cos(roll) + np.sin(yaw) * np.sin(roll),
                       np.sin(yaw) * np.sin(pitch) * np.cos(roll) - np.cos(yaw) * np.sin(roll),
                       np.cos(pitch) * np.cos(roll)], axis=-1)
    tilt = np.arccos(np.clip(body_z @ normal, -1.0, 1.0))
    assert tilt.max() <= TILT_RAD


def test_planner_starts_standing_on_the_terrain():
    ground = terrain.incline(0.10, 0.3, height=0.02)
    planner = Planner(ROBOT, DT, terrain=ground)
    state = planner.state
    np.testing.assert_allclose(state.feet[:, 2], ground(state.feet[:, 0], state.feet[:, 1]),
                               atol=1e-12)
    assert state.contact.all() and state.margin > FLAT_MARGIN


def test_bad_terrain_raises():
    with pytest.raises(TypeError, match="terrain must be a callable"):
        Planner(ROBOT, DT, terrain=0.1)
    with pytest.raises(ValueError, match="terrain must give finite heights of shape"):
        Planner(ROBOT, DT, terrain=lambda x, y: 0.0)
    with pytest.raises(ValueError, match="terrain must give finite heights"):
        Planner(ROBOT, DT, terrain=lambda x, y: np.full(np.shape(x), np.nan))
    with pytest.raises(ValueError, match="attitude must be one of"):
        Planner(ROBOT, DT, attitude="tilted")


# --------------------------------------------------------------------------- watchdog

#: The watchdog's promises, seconds after the last command arrived.
STILL_WITHIN_S = 0.5
FEET_DOWN_WITHIN_S = 1.0


@pytest.mark.parametrize("command", [(0.15, 0.0, 0.0), (0.05, -0.1, 0.4), (0.0, 0.0, -0.6)])
def test_watchdog_stops_the_robot_and_a_fresh_command_resumes(command):
    ticks = 400
    commands = np.tile(command, (ticks, 1))
    received = np.zeros(ticks, dtype=bool)
    received[:150:10] = True  # 10 Hz messages for 1.5 s, then none for 1.5 s
    received[300:] = True  # and back
    traj = simulate(ROBOT, commands, dt=DT, received=received)
    check_trajectory(ROBOT, traj, DT, FLAT_MARGIN)
    last = 140 * DT  # the last message before the gap
    moved = np.flatnonzero(np.abs(np.diff(traj.body[:301], axis=0)).max(axis=1) > 0)
    lifted = np.flatnonzero(~traj.contact[:301].all(axis=1))
    print(f"command {command}: body still {(moved[-1] + 1) * DT - last:.2f} s and every foot "
          f"down {max(0.0, (lifted[-1] + 1) * DT - last):.2f} s after the last message")
    # the last command goes on between messages and up to the timeout
    assert (np.abs(traj.velocity[1:166]).max(axis=1) > 0).sum() > 100
    still = round((last + STILL_WITHIN_S) / DT)
    np.testing.assert_array_equal(traj.body[still:301], np.broadcast_to(traj.body[still],
                                                                          (301 - still, 6)))
    np.testing.assert_array_equal(traj.velocity[still:301], 0.0)
    down = round((last + FEET_DOWN_WITHIN_S) / DT)
    assert traj.contact[down:301].all()
    # a fresh command resumes walking
    assert np.abs(traj.velocity[310:]).max() > 0
    assert not np.array_equal(traj.body[-1], traj.body[300])


def test_watchdog_timeout_option_and_step_none():
    planner = Planner(ROBOT, DT, command_timeout=0.05)
    planner.step((0.1, 0.0, 0.0))
    moving = [planner.step(None).velocity[0] for _ in range(10)]
    assert moving[:4] == [0.1] * 4 and moving[-1] == 0.0
    assert Planner(ROBOT, DT).step(None).contact.all()  # nothing received yet: stand


def test_simulate_rejects_a_bad_received_mask():
    with pytest.raises(ValueError, match=r"received must be bool of shape \(5,\)"):
        simulate(ROBOT, np.zeros((5, 3)), received=np.ones(4, dtype=bool))
    with pytest.raises(ValueError, match="received must be bool"):
        simulate(ROBOT, np.zeros((5, 3)), received=np.ones(5))
    with pytest.raises(ValueError, match="command_timeout must be"):
        Planner(ROBOT, DT, command_timeout=-1.0)


# --------------------------------------------------------------------------- measured contacts

#: A foot switch closes this far above the ground (metres).
SWITCH_M = 0.001
#: Stance feet from measured touchdowns: switch travel plus a tick's drop.
SENSED_GROUND_M = SWITCH_M + 0.1 * DT + 1e-9


def unknown_ground(seed):
    """Blocks and holes the planner is not told about (flat where it starts)."""
    heights = np.random.default_rng(seed).uniform(-0.01, 0.015, (80, 80))
    heights[32:48, 32:48] = 0.0
    return terrain.heightfield(heights, 0.05, (-2.0, -2.0))


def run_with_foot_switches(planner, truth, command, ticks):
    states = [planner.state]
    for _ in range(ticks):
        feet = states[-1].feet
        switches = feet[:, 2] <= truth(feet[:, 0], feet[:, 1]) + SWITCH_M
        states.append(planner.step(command, contacts=switches))
    fields = ("t", "body", "feet", "contact", "angles", "margin", "velocity", "phase")
    return Trajectory(*(np.array([getattr(s, f) for s in states]) for f in fields))


@pytest.mark.parametrize("seed", [3, 4])
def test_measured_contacts_put_feet_on_unknown_ground(seed):
    truth = unknown_ground(seed)
    planner = Planner(ROBOT, DT)  # believes the ground is flat
    traj = run_with_foot_switches(planner, truth, (0.12, 0.03, 0.1), 1200)
    check_trajectory(ROBOT, traj, DT, FLAT_MARGIN, ground=truth, ground_tol=SENSED_GROUND_M)
    # it stood on ground the planner did not know: below and above z = 0
    assert traj.feet[..., 2][traj.contact].min() < -0.005
    assert traj.feet[..., 2][traj.contact].max() > 0.005
    assert np.hypot(*traj.body[-1, :2]) > 0.8


def _lowering_drops(traj):
    """Per swing tick in the second half of a swing: the foot's drop and its height after."""
    swing = ~traj.contact[1:] & (traj.phase[1:] >= 0.5) & (traj.phase[:-1] >= 0.5)
    drop = traj.feet[:-1, :, 2] - traj.feet[1:, :, 2]
    return drop[swing], traj.feet[1:, :, 2][swing]


def test_a_touchdown_height_lowers_fast_until_near_the_foothold():
    """Known flat ground: fast down to 5 mm over it, then no faster than the touchdown speed."""
    flat = terrain.flat()
    slow_step = GaitParams().for_robot(ROBOT).touchdown_speed * DT + 1e-12
    felt = run_with_foot_switches(Planner(ROBOT, DT), flat, (0.1, 0.0, 0.0), 300)
    fast = run_with_foot_switches(Planner(ROBOT, DT, params=GaitParams(touchdown_height=0.005)),
                                  flat, (0.1, 0.0, 0.0), 300)
    drop, _ = _lowering_drops(felt)
    assert drop.max() <= slow_step  # None: felt for over the whole second half
    drop, height = _lowering_drops(fast)
    assert drop.max() > 2 * slow_step
    assert drop[height < 0.005 - 1e-12].max() <= slow_step
    assert fast.body[-1, 0] > felt.body[-1, 0] + 0.01  # the swings no longer hold the body back


def test_a_negative_touchdown_height_is_refused():
    with pytest.raises(ValueError, match=r"touchdown_height must be a non-negative finite "
                                         r"number, got -0\.001"):
        GaitParams(touchdown_height=-0.001)


def test_contacts_must_be_a_bool_mask():
    planner = Planner(ROBOT, DT)
    with pytest.raises(ValueError, match=r"contacts must be bool of shape \(5,\)"):
        planner.step((0.1, 0.0, 0.0), contacts=np.ones(5))
    with pytest.raises(ValueError, match="contacts must be bool"):
        planner.step((0.1, 0.0, 0.0), contacts=[True] * 4)
    assert planner.t == 0.0


# --------------------------------------------------------------------------- disabled legs

#: Required margin with a disabled leg, metres.
DISABLED_MARGIN = 0.005
#: The disabled-leg qualification walk: 8 s at 0.1 m/s, then 4 s at 0.5 rad/s.
CRAWL_WALK_TICKS = round(8.0 / DT)
CRAWL_TURN_TICKS = round(4.0 / DT)
#: What is required with any single leg disabled: metres walked in those 8 s
#: at 0.1 m/s, then degrees turned in the 4 s at 0.5 rad/s.
CRAWL_WALK_M = 0.4
CRAWL_TURN_DEG = 60.0
#: Rounding allowance on crawl geometry (sway targets), metres.
POSITION_TOL_M = 1e-9


#: Closest a working leg may come to the tucked one (centre lines; the hips
#: are 118 mm apart), metres: the room that lets its coxa turn into the gap.
TUCKED_CLEARANCE_M = 0.05


def along_segments(points, samples=25):
    """Points along the three segments of each leg: (..., 4, 3) joints -> (..., 3 * samples, 3)."""
    u = np.linspace(0.0, 1.0, samples)[:, None]
    return np.concatenate([points[..., i, None, :] * (1 - u) + points[..., i + 1, None, :] * u
                           for i in range(3)], axis=-2)


def crawl_commands():
    return np.concatenate([np.tile((0.1, 0.0, 0.0), (CRAWL_WALK_TICKS, 1)),
                           np.tile((0.0, 0.0, 0.5), (CRAWL_TURN_TICKS, 1))])


def walked_and_turned(traj):
    """Metres walked in the 8 s at 0.1 m/s, degrees turned in the 4 s after."""
    return (float(np.hypot(*traj.body[CRAWL_WALK_TICKS, :2])),
            math.degrees(traj.body[-1, 5] - traj.body[CRAWL_WALK_TICKS, 5]))


def tucked_com(robot, disabled):
    """The crawl's centre of mass, body frame: the mass model's standing on flat ground."""
    standing = Planner(robot, DT, disabled_legs=disabled).state.angles
    return MassPoints(robot).com_body(standing)


def check_disabled_leg(robot, traj, leg, ground=None):
    """The disabled leg is tucked clear of the ground, still, never down."""
    assert not traj.contact[:, leg].any()
    foot = traj.feet[:, leg]
    height = foot[:, 2] - (0.0 if ground is None else ground(foot[:, 0], foot[:, 1]))
    assert height.min() > 0.01  # clear of the ground from the first row
    np.testing.assert_array_equal(traj.angles[:, leg], np.broadcast_to(traj.angles[0, leg],
                                                                       (traj.t.size, 3)))


@pytest.mark.parametrize("leg", range(ROBOT.n_legs))
def test_a_disabled_leg_is_tucked_up_and_the_others_crawl_and_turn(leg):
    robot = ROBOT.for_disabled_legs((leg,))
    # no option but the disabled leg: the planner takes the crawl preset (5 mm margin)
    traj = simulate(robot, crawl_commands(), dt=DT, disabled_legs=(leg,))
    check_trajectory(robot, traj, DT, DISABLED_MARGIN, com_body=tucked_com(robot, (leg,)))
    check_disabled_leg(robot, traj, leg)
    legs = along_segments(pk.leg_points(robot, traj.angles))
    clearance = min(
        np.linalg.norm(legs[:, neighbour, :, None] - legs[:, leg, None], axis=-1).min()
        for neighbour in ((leg + 1) % robot.n_legs, (leg - 1) % robot.n_legs))
    walked, turned = walked_and_turned(traj)
    print(f"leg {leg} disabled: {walked:.3f} m in 8 s, {turned:.1f} deg in 4 s, "
          f"min margin {traj.margin.min() * 1e3:.1f} mm, neighbours "
          f"{clearance * 1e3:.0f} mm from the tucked leg")
    assert clearance >= TUCKED_CLEARANCE_M
    assert walked >= CRAWL_WALK_M
    assert turned >= CRAWL_TURN_DEG


#: Crawling on a 10% incline or 20 mm blocks (beyond the requirement, which asks
#: for the crawl on flat ground): what every disabled leg reaches, metres and degrees.
CRAWL_TERRAIN_WALK_M = 0.3
CRAWL_TERRAIN_TURN_DEG = 60.0
CRAWL_TERRAINS = {name: TERRAINS[name] for name in
                  ("incline-0deg", "incline-90deg", "incline-180deg", "blocks-20mm")}


@pytest.mark.parametrize("ground", CRAWL_TERRAINS.values(), ids=CRAWL_TERRAINS.keys())
@pytest.mark.parametrize("leg", range(ROBOT.n_legs))
def test_a_crawl_walks_and_turns_on_inclines_and_blocks(leg, ground):
    robot = ROBOT.for_disabled_legs((leg,))
    traj = simulate(robot, crawl_commands(), dt=DT, disabled_legs=(leg,),
                    min_margin=DISABLED_MARGIN, terrain=ground)
    check_trajectory(robot, traj, DT, DISABLED_MARGIN, ground=ground,
                     com_body=tucked_com(robot, (leg,)))
    check_disabled_leg(robot, traj, leg, ground)
    walked, turned = walked_and_turned(traj)
    print(f"leg {leg} disabled: {walked:.3f} m in 8 s, {turned:.1f} deg in 4 s")
    assert walked >= CRAWL_TERRAIN_WALK_M
    assert turned >= CRAWL_TERRAIN_TURN_DEG


@pytest.mark.parametrize("leg", range(ROBOT.n_legs))
@pytest.mark.parametrize("heading", np.arange(8) * math.pi / 4)
def test_a_crawl_walks_every_way_from_a_stand(leg, heading):
    robot = ROBOT.for_disabled_legs((leg,))
    commands = np.tile((0.1 * math.cos(heading), 0.1 * math.sin(heading), 0.0),
                       (CRAWL_WALK_TICKS, 1))
    traj = simulate(robot, commands, dt=DT, disabled_legs=(leg,), min_margin=DISABLED_MARGIN)
    check_trajectory(robot, traj, DT, DISABLED_MARGIN, com_body=tucked_com(robot, (leg,)))
    check_disabled_leg(robot, traj, leg)
    walked = traj.body[-1, :2]
    # sideways drift off the commanded heading (not asserted: noted in docs/guide.md)
    drift = abs(walked[1] * math.cos(heading) - walked[0] * math.sin(heading))
    print(f"leg {leg} disabled, heading {math.degrees(heading):.0f} deg: "
          f"{np.hypot(*walked):.3f} m, drift {drift / np.hypot(*walked):.1%} of it")
    assert np.hypot(*walked) >= CRAWL_WALK_M


@settings(max_examples=40, deadline=None)
@given(st.integers(0, ROBOT.n_legs - 1),
       st.lists(st.tuples(st.floats(-0.15, 0.15), st.floats(-0.15, 0.15), st.floats(-0.8, 0.8),
                          st.integers(1, 150), st.booleans()), min_size=1, max_size=6))
def test_any_crawl_command_keeps_every_invariant(leg, pieces):
    # commands changing, stopping and lost (received False) while crawling
    robot = ROBOT.for_disabled_legs((leg,))
    commands = np.concatenate([np.tile(p[:3], (p[3], 1)) for p in pieces])
    received = np.concatenate([np.full(p[3], p[4]) for p in pieces])
    traj = simulate(robot, commands, dt=DT, disabled_legs=(leg,), min_margin=DISABLED_MARGIN,
                    received=received)
    check_trajectory(robot, traj, DT, DISABLED_MARGIN, com_body=tucked_com(robot, (leg,)))
    check_disabled_leg(robot, traj, leg)


@settings(max_examples=100, deadline=None)
@given(st.integers(3, 5).flatmap(
           lambda k: st.lists(st.floats(-0.3, 0.3), min_size=2 * k + 2, max_size=2 * k + 2)),
       st.floats(0.001, 0.05))  # the planner asks at least the lift and sway buffers
def test_the_sway_target_is_the_nearest_point_far_enough_inside(values, margin):
    points = np.array(values[:-2]).reshape(-1, 2)
    point = np.array(values[-2:])
    (ax, ay), (bx, by) = points[1] - points[0], points[2] - points[0]
    assume(abs(ax * by - ay * bx) / 2 > 1e-4)  # not a sliver
    x, y, found = nearest_inside(points, point[0], point[1], margin)
    got = np.array([x, y])
    want, want_found = reference.nearest_inside(points, point, margin)
    assert found == want_found
    np.testing.assert_allclose(got, want, atol=POSITION_TOL_M)
    inside = reference.support_margin(points, got)
    if not found:
        return
    assert inside >= margin - POSITION_TOL_M
    if len(points) == 3:
        # exact for a triangle: nothing far enough inside is nearer (a seeded sample)
        w = np.random.default_rng(0).dirichlet(np.ones(3), 400)
        sample = w @ points
        far = np.array([reference.support_margin(points, q) >= margin for q in sample])
        nearest = np.linalg.norm(sample[far] - point, axis=1).min(initial=np.inf)
        assert np.linalg.norm(got - point) <= nearest + POSITION_TOL_M
        if reference.support_margin(points, point) >= margin + POSITION_TOL_M:
            np.testing.assert_array_equal(got, point)


def test_the_escape_search_matches_the_reference():
    robot = ROBOT.for_disabled_legs((2,))
    planner = Planner(robot, DT, disabled_legs=(2,), min_margin=DISABLED_MARGIN)
    # the crawl's centre of mass (body frame): standing, the leg tucked
    com_body = MassPoints(robot).com_body(planner.state.angles)
    offsets = offset_grid(0.06, 0.004)[::7]
    found = 0
    for tick in range(240):
        planner.step((0.1, 0.03, 0.2))
        if tick % 20:
            continue
        state = planner.state
        com = (reference.rotation(state.body) @ com_body)[:2]
        for leg in (0, 1, 3, 4):
            args = (state.body, state.feet, state.contact, leg, offsets, 0.011,
                    planner.lift_height, com)
            got = first_lift_pose(robot._params, *args)
            assert got == reference.first_lift_pose(robot, *args)
            found += got >= 0
    assert found > 0


#: Other robots crawling on the legs left (more than four: the sway target is
#: searched over the triangles of the feet down): metres in 8 s, degrees in 4 s.
#: Not a requirement of the report; an eight-legged robot missing one leg turns
#: 43 deg (56 deg with joints planned at 0.15 s per 60 deg, faster than a DS3218).
OTHER_CRAWL_WALK_M = 0.3
OTHER_CRAWL_TURN_DEG = 40.0


@pytest.mark.parametrize(("n_legs", "disabled"), [(6, (0,)), (6, (0, 3)), (7, (0,)), (8, (1,))])
def test_other_robots_crawl_on_the_legs_left(n_legs, disabled):
    robot = pk.Robot(n_legs=n_legs).for_disabled_legs(disabled)
    traj = simulate(robot, crawl_commands(), dt=DT, disabled_legs=disabled,
                    min_margin=DISABLED_MARGIN)
    check_trajectory(robot, traj, DT, DISABLED_MARGIN, com_body=tucked_com(robot, disabled))
    for leg in disabled:
        check_disabled_leg(robot, traj, leg)
    walked, turned = walked_and_turned(traj)
    print(f"{n_legs} legs, {disabled} disabled: {walked:.3f} m in 8 s, {turned:.1f} deg in 4 s")
    assert walked >= OTHER_CRAWL_WALK_M and turned >= OTHER_CRAWL_TURN_DEG


@pytest.mark.parametrize("leg", range(ROBOT.n_legs))
def test_the_crawl_on_default_coxa_limits_keeps_every_limit(leg):
    # the default robot's coxas are too narrow for a good crawl (see
    # Robot.for_disabled_legs), but what it does keeps every limit and the margin
    traj = simulate(ROBOT, crawl_commands(), dt=DT, disabled_legs=(leg,),
                    min_margin=DISABLED_MARGIN)
    check_trajectory(ROBOT, traj, DT, DISABLED_MARGIN, com_body=tucked_com(ROBOT, (leg,)))
    check_disabled_leg(ROBOT, traj, leg)
    walked, turned = walked_and_turned(traj)
    print(f"leg {leg} disabled, default coxa limits: {walked:.3f} m in 8 s, "
          f"{turned:.1f} deg in 4 s")
    assert walked > 0.0 and turned > 0.0


@pytest.mark.parametrize("legs", [(0, 1), (1, 3), (0, 2, 4)])
def test_disabled_legs_leaving_no_stable_gait_raise(legs):
    with pytest.raises(ValueError, match="leave no statically stable gait"):
        Planner(ROBOT, DT, disabled_legs=legs)


@pytest.mark.parametrize("legs", [(5,), (1, 1), ("a",), 2])
def test_bad_disabled_legs_raise(legs):
    with pytest.raises(ValueError, match="disabled_legs must be"):
        Planner(ROBOT, DT, disabled_legs=legs)


# --------------------------------------------------------------------------- stand-up, sit-down


def folded_angles(rng):
    """Random in-limit angles with every foot at or above the ground (body on it)."""
    lim = ROBOT.joint_limits
    angles = np.empty((ROBOT.n_legs, 3))
    for leg in range(ROBOT.n_legs):
        while True:
            q = rng.uniform(lim[leg, :, 0], lim[leg, :, 1])
            if pk.forward(ROBOT, np.tile(q, (ROBOT.n_legs, 1)))[leg, 2] >= 0.0:
                angles[leg] = q
                break
    return angles


def check_stand(traj):
    """Every invariant; the margin once the body is off the ground."""
    check_trajectory(ROBOT, traj, DT, -np.inf)
    off = traj.body[:, 2] > 0.0
    assert traj.margin[off].min() >= FLAT_MARGIN
    np.testing.assert_array_equal(traj.body[~off], 0.0)


@pytest.mark.parametrize("seed", range(6))
def test_stand_up_from_folded_legs(seed):
    traj = stand_up(ROBOT, folded_angles(np.random.default_rng(seed)), dt=DT)
    check_stand(traj)
    print(f"stand-up from folded legs (seed {seed}): {traj.t[-1]:.2f} s")
    assert traj.body[0, 2] == 0.0 and not traj.contact[0].any()
    # it ends where a planner starts: walking goes on from there
    start = Planner(ROBOT, DT).state
    np.testing.assert_array_equal(traj.body[-1], start.body)
    np.testing.assert_allclose(traj.feet[-1], start.feet, atol=1e-12)
    np.testing.assert_allclose(traj.angles[-1], start.angles, atol=1e-9)
    assert traj.contact[-1].all()


def test_sit_down_is_stand_up_reversed():
    traj = sit_down(ROBOT, dt=DT)
    check_stand(traj)
    print(f"sit-down: {traj.t[-1]:.2f} s")
    start = Planner(ROBOT, DT).state
    np.testing.assert_array_equal(traj.body[0], start.body)
    np.testing.assert_array_equal(traj.body[-1], 0.0)


@pytest.mark.parametrize(("angles", "match"), [
    (np.zeros((5, 2)), r"angles must have shape \(5, 3\)"),
    (np.full((5, 3), np.nan), "angles must be finite"),
    (np.full((5, 3), 10.0), "inside robot.joint_limits"),
    (np.tile([np.pi / 2, np.pi, np.pi / 2], (5, 1)), "at or above the ground"),
])
def test_stand_up_rejects_bad_angles(angles, match):
    with pytest.raises(ValueError, match=match):
        stand_up(ROBOT, angles)
