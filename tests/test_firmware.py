"""The generated firmware, judged in the simavr emulator cycle by cycle.

Builds the C project of :mod:`pentapod_kin.firmware` with avr-gcc, runs it
through the libsimavr harness in ``tests/firmware_harness.c`` and checks the
servo pins' edges. Skips when avr-gcc or simavr is absent, except under
``CI=true``, where that is a failure.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.firmware import LIMP_FRAMES, encode_foot_frame, write_project
from pentapod_kin.remote import crc16_ccitt_false, encode_pulse_frame
from pentapod_kin.servo import two_timer_schedule
from pentapod_kin.servo.interrupt import ATMEGA2560_INTERRUPT

from .firmware_emulator import (
    BYTE_CYCLES,
    CLOCK_HZ,
    FLASH_BYTES,
    FRAME_CYCLES,
    RAM_BYTES,
    TICK_CYCLES,
    build,
    run,
    solve_on_mcu,
    tools_missing,
)

N_CH = 15
#: A frame is played from the first period that starts this long after its
#: last byte arrived (the main loop's parse, solve and sort).
BUILD_CYCLES = 100_000
#: The first frame is sent 10 ms after reset.
START = CLOCK_HZ // 100
#: One tick, microseconds.
TICK_US = 0.5


@pytest.fixture(scope="module")
def fw(tmp_path_factory):
    why = tools_missing()
    if why is not None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"firmware tests need avr-gcc and simavr under CI: {why}")
        pytest.skip(f"firmware tests need avr-gcc, avr-libc and simavr: {why}")
    return build(tmp_path_factory.mktemp("firmware"))


def send_times(frames: list[bytes], gap: int = 3 * FRAME_CYCLES) -> list[tuple[int, bytes]]:
    return [(START + k * gap, f) for k, f in enumerate(frames)]


def end_of(start: int, frame: bytes) -> int:
    return start + len(frame) * BYTE_CYCLES


def played(result, chunks, expected, n_after=2):
    """Check each frame's widths in every period from the one after it arrived.

    ``expected[k]`` are the widths (NaN: no pulse) frame ``k`` leaves playing.
    Returns the worst error in ticks.
    """
    periods = result.periods(N_CH)
    offset = min(p[0][0] for c in range(N_CH) if (p := result.pulses(c))) % FRAME_CYCLES
    worst = 0.0
    for k, (start, frame) in enumerate(chunks):
        end = end_of(start, frame)
        stop = chunks[k + 1][0] if k + 1 < len(chunks) else max(periods) * FRAME_CYCLES
        ks = [p for p in periods if end + BUILD_CYCLES < p * FRAME_CYCLES + offset < stop]
        assert len(ks) >= n_after, f"frame {k} played in {len(ks)} periods"
        assert ks[0] * FRAME_CYCLES + offset < end + BUILD_CYCLES + FRAME_CYCLES
        for p in ks:
            got, want = periods[p], expected[k]
            assert np.array_equal(np.isnan(got), np.isnan(want)), (k, p, got, want)
            err = np.nanmax(np.abs(got - want)) / TICK_US
            worst = max(worst, err)
            assert err <= 2.0, f"frame {k} period {p}: {got - want} us"
    return worst


def test_cli_writes_a_project_that_builds_anywhere(tmp_path):
    from pentapod_kin.cli import main

    out = tmp_path / "made"
    assert main(["firmware", "--out", str(out)]) == 0
    assert {"Makefile", "config.h", "config.c", "pwm.c", "link.c", "ik.c"} <= {
        f.name for f in out.iterdir()}
    assert "#define N_CH 15u" in (out / "config.h").read_text()
    if tools_missing() is None:
        moved = tmp_path / "elsewhere"
        shutil.copytree(out, moved)
        subprocess.run(["make", "-s", "-C", str(moved)], check=True, capture_output=True)
        assert (moved / "firmware.elf").is_file()


def test_cli_firmware_errors_are_one_line(tmp_path, capsys):
    from pentapod_kin.cli import main

    robot_file = tmp_path / "robot.json"
    robot_file.write_text(json.dumps(pk.Robot().replace(femur=0.08).to_dict()))
    map_file = tmp_path / "servos.json"
    map_file.write_text(json.dumps(pk.servo.ServoMap(pk.Robot()).to_dict()))
    bad_file = tmp_path / "bad.json"
    bad_file.write_text("{")
    for argv, match in (
        (["--robot", str(robot_file), "--servo-map", str(map_file)], "for another robot"),
        (["--servo-map", str(bad_file)], "is refused: not valid JSON"),
        (["--servo-map", str(tmp_path / "missing.json")], "cannot read servo map file"),
    ):
        assert main(["firmware", "--out", str(tmp_path / "fw"), *argv]) == 2
        err = capsys.readouterr().err
        assert match in err and err.count("\n") == 1


def test_write_project_refuses_what_it_cannot_drive(tmp_path):
    robot = pk.Robot()
    with pytest.raises(TypeError, match="servo_map must be a ServoMap, got dict"):
        write_project(robot, {}, tmp_path)
    with pytest.raises(TypeError, match="robot must be a Robot, got str"):
        write_project("robot", pk.servo.ServoMap(robot), tmp_path)
    other = robot.replace(femur=0.08)
    with pytest.raises(ValueError, match="servo_map is for"):
        write_project(other, pk.servo.ServoMap(robot), tmp_path)
    six = pk.Robot(n_legs=6)
    with pytest.raises(ValueError, match="at most 15 channels, got 18"):
        write_project(six, pk.servo.ServoMap(six), tmp_path)
    with pytest.raises(TypeError, match="out_dir must be a path, got int"):
        write_project(robot, pk.servo.ServoMap(robot), 3)


def test_foot_frame_layout():
    feet = np.arange(15, dtype=np.float64).reshape(5, 3) / 100
    frame = encode_foot_frame(513, feet)
    assert frame[:5] == b"\xa5\x46\x05\x01\x02" and len(frame) == 67
    np.testing.assert_array_equal(np.frombuffer(frame, "<f4", 15, 5), feet.ravel().astype("f4"))
    assert int.from_bytes(frame[-2:], "little") == crc16_ccitt_false(frame[2:-2])
    with pytest.raises(ValueError, match="shape \\(n_legs, 3\\)"):
        encode_foot_frame(1, feet[:, :2])
    with pytest.raises(ValueError, match="finite float32"):
        encode_foot_frame(1, feet + np.inf)
    with pytest.raises(ValueError, match="seq must be an integer"):
        encode_foot_frame(65536, feet)


def test_builds_within_the_atmega2560(fw):
    assert fw.elf.is_file() and fw.ikbench.is_file()
    assert fw.flash_bytes <= FLASH_BYTES
    assert fw.ram_bytes <= RAM_BYTES // 2  # half of the RAM left for the stack
    print(f"flash {fw.flash_bytes} B of {FLASH_BYTES}, static RAM {fw.ram_bytes} B of "
          f"{RAM_BYTES}")


def test_pins_stay_low_before_a_valid_frame(fw):
    rng = np.random.default_rng(3)
    good = encode_pulse_frame(5, np.full(N_CH, 1500))
    bad = bytearray(good)
    bad[9] ^= 0x40
    noise = rng.integers(0, 256, 300, dtype=np.uint8).tobytes()
    out_of_range = encode_pulse_frame(6, np.full(N_CH, 2500))
    result = run(fw, 8 * FRAME_CYCLES, send_times([noise, bytes(bad), good[:20],
                                                   out_of_range], gap=FRAME_CYCLES))
    assert not any(result.edges)


KINDS = ["random", "equal", "1 us apart", "within 10 us"]


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("kind", KINDS)
def test_pulse_frames_keep_every_high_time(fw, kind, seed):
    rng = np.random.default_rng([KINDS.index(kind), seed])
    frames = []
    for _ in range(3):
        if kind == "random":
            w = rng.integers(1000, 2001, N_CH)
        elif kind == "equal":
            w = np.full(N_CH, rng.integers(1000, 2001))
        elif kind == "1 us apart":
            w = rng.integers(1000, 1986) + rng.permutation(N_CH)
        else:
            w = rng.integers(1000, 1991) + rng.integers(0, 11, N_CH)
        frames.append(w.astype(np.float64))
    # foot frames that the joint limits refuse (every foot under the body
    # centre: in reach, the hip turned inwards) keep the main loop solving
    busy = np.tile([[0.0, 0.0, -0.14]], (5, 1))
    chunks = [(START + 4 * k * FRAME_CYCLES, encode_pulse_frame(2 * k + 1, w))
              for k, w in enumerate(frames)]
    feed = []
    for k, (start, frame) in enumerate(chunks):
        feed += [(start, frame),
                 (start + FRAME_CYCLES + 30_000, encode_foot_frame(2 * k + 2, busy))]
    result = run(fw, START + 16 * FRAME_CYCLES, feed)
    assert sum(v == 1 for _, v in result.marks) == 15  # every busy leg was solved
    worst = played(result, chunks, frames)
    print(f"{kind}: worst high-time error {worst:.3f} ticks")


def random_feet(robot, rng, n_frames, margin=1e-3):
    """Float32 feet (n_frames, n_legs, 3) that pk.inverse solves margin inside the limits."""
    lim = robot.joint_limits
    q = rng.uniform(lim[..., 0] + margin, lim[..., 1] - margin, (50 * n_frames, *lim.shape[:-1]))
    feet = pk.forward(robot, q).astype(np.float32)
    angles, ok = pk.inverse(robot, feet.astype(np.float64))
    ok &= np.all((angles >= lim[..., 0] + margin) & (angles <= lim[..., 1] - margin), axis=-1)
    out = np.empty((n_frames, robot.n_legs, 3), dtype=np.float32)
    for leg in range(robot.n_legs):
        out[:, leg] = feet[ok[:, leg], leg][:n_frames]
    return out


def host_widths(fw, feet):
    """Whole-microsecond widths by channel the host would send for float32 ``feet``."""
    angles, ok = pk.inverse(fw.robot, feet.astype(np.float64))
    assert ok.all()
    return fw.servo_map.channel_pulses_us(angles)


def test_foot_frames_match_the_host_ik(fw):
    rng = np.random.default_rng(11)
    feet = random_feet(fw.robot, rng, 3)
    chunks = send_times([encode_foot_frame(k + 1, f) for k, f in enumerate(feet)])
    result = run(fw, START + 10 * FRAME_CYCLES, chunks)
    exact = [host_widths(fw, f) for f in feet]
    # the firmware plays whole microseconds, as a pulse frame carries them
    worst = played(result, chunks, [np.rint(w) for w in exact])
    assert worst <= 1.0
    periods = result.periods(N_CH)
    last = periods[max(periods)]
    assert np.abs(last - exact[-1]).max() <= 1.0  # within 1 us of the unrounded widths
    print(f"foot frames: worst {worst:.3f} ticks from the host's whole-us widths")


def test_a_permuted_calibration_drives_the_right_pins(fw, tmp_path):
    rng = np.random.default_rng(15)
    robot = fw.robot
    n = robot.n_legs
    servos = pk.servo.ServoMap(
        robot, channels=rng.permutation(3 * n).reshape(n, 3),
        directions=rng.choice([-1.0, 1.0], size=(n, 3)), at_0_us=500.0, at_180_us=2500.0,
        trim_us=rng.uniform(-50.0, 50.0, size=(n, 3)), pulse_range_us=(500.0, 2500.0))
    other = build(tmp_path, robot, servos)
    feet = random_feet(robot, rng, 2)
    chunks = send_times([encode_foot_frame(k + 1, f) for k, f in enumerate(feet)])
    result = run(other, START + 8 * FRAME_CYCLES, chunks)
    want = [np.rint(servos.channel_pulses_us(pk.inverse(robot, f.astype(np.float64))[0]))
            for f in feet]
    assert played(result, chunks, want) <= 1.0


def test_refused_legs_keep_their_pulses(fw):
    rng = np.random.default_rng(12)
    first, second = random_feet(fw.robot, rng, 2)
    second_refused = second.copy()
    second_refused[1] = [1.0, 1.0, -0.1]  # out of reach
    second_refused[3, 2] = 0.5  # above the body: out of reach
    fresh = first.copy()
    fresh[2] = [0.0, 0.0, -0.14]  # in reach, the hip outside its limits
    chunks = send_times([encode_foot_frame(1, fresh), encode_foot_frame(2, first),
                         encode_foot_frame(3, second_refused)])
    result = run(fw, START + 10 * FRAME_CYCLES, chunks)
    a, b = np.rint(host_widths(fw, first)), np.rint(host_widths(fw, second))
    never = a.copy()
    never[fw.servo_map.channels[2]] = np.nan  # leg 2 never had a pulse: stays low
    kept = b.copy()
    for leg in (1, 3):
        kept[fw.servo_map.channels[leg]] = a[fw.servo_map.channels[leg]]
    played(result, chunks, [never, a, kept])


def valid_stream(fw):
    good = encode_pulse_frame(100, np.full(N_CH, 1234.0) + np.arange(N_CH) * 37)
    return good, np.full(N_CH, 1234.0) + np.arange(N_CH) * 37


bad_input = st.one_of(
    st.tuples(st.just("corrupt"), st.integers(0, 36), st.integers(1, 255)),
    st.tuples(st.just("truncate"), st.integers(1, 36), st.just(0)),
    st.tuples(st.just("replay"), st.integers(-40, 0), st.just(0)),
    st.tuples(st.just("range"), st.integers(0, 14), st.sampled_from([0, 999, 2001, 65535])),
    st.tuples(st.just("noise"), st.integers(1, 120), st.integers(0, 2**32 - 1)),
    st.tuples(st.just("feet"), st.integers(0, 4),
              st.sampled_from([np.nan, np.inf, 1.0, 0.5, -1.0])),
)


@settings(max_examples=8, deadline=None)
@given(st.lists(bad_input, min_size=3, max_size=8))
def test_bad_input_never_changes_a_pin(fw, bad):
    good, widths = valid_stream(fw)
    new = np.full(N_CH, 1700.0)
    feed = [(START, good)]
    t = START + 2 * FRAME_CYCLES
    for kind, a, b in bad:
        if kind == "corrupt":
            frame = bytearray(encode_pulse_frame(101, new))
            frame[a] ^= b
            data = bytes(frame)
        elif kind == "truncate":
            data = encode_pulse_frame(101, new)[:a]
        elif kind == "replay":
            data = encode_pulse_frame((100 + a) % 65536, new)  # repeated or stale
        elif kind == "range":
            w = new.copy()
            w[a] = b
            data = encode_pulse_frame(101, w)
        elif kind == "feet":  # valid, new seq, every leg out of reach or not finite
            feet = np.full((5, 3), 0.0)
            feet[:, 2] = 0.5  # above the body
            feet[a] = b
            data = bytearray(encode_foot_frame(101, np.where(np.isfinite(feet), feet, 0.0)))
            data[5 + 12 * a: 17 + 12 * a] = np.full(3, b, dtype="<f4").tobytes()
            data[-2:] = crc16_ccitt_false(bytes(data[2:-2])).to_bytes(2, "little")
            data = bytes(data)
        else:
            data = np.random.default_rng(b).integers(0, 256, a, dtype=np.uint8).tobytes()
        feed.append((t, data))
        t += len(data) * BYTE_CYCLES + 5_000
    stop = t + 3 * FRAME_CYCLES
    result = run(fw, stop, feed)
    periods = result.periods(N_CH)
    offset = min(p[0][0] for c in range(N_CH) if (p := result.pulses(c))) % FRAME_CYCLES
    # every period from the one after the valid frame, but not one the run cut short
    after = [k for k in periods if end_of(START, good) + BUILD_CYCLES
             < k * FRAME_CYCLES + offset < stop - FRAME_CYCLES]
    assert len(after) >= 4
    for k in after:
        assert np.abs(periods[k] - widths).max() <= 1.0


def test_widths_hold_then_servos_go_limp(fw):
    good, widths = valid_stream(fw)
    restart = encode_pulse_frame(3, np.full(N_CH, 1500.0))  # any seq after the silence
    late = START + (LIMP_FRAMES + 10) * FRAME_CYCLES
    result = run(fw, late + 4 * FRAME_CYCLES, [(START, good), (late, restart)])
    rises = [r for r, _ in result.pulses(0)]
    silence = [r for r in rises if r < late]
    held_s = (silence[-1] - end_of(START, good)) / CLOCK_HZ
    assert 0.5 <= held_s <= LIMP_FRAMES * 0.02 + 0.02
    assert any(r > late for r in rises)  # a new session after the limp silence
    print(f"widths held {held_s:.2f} s after the last valid frame, then pins low")


def gap_interrupts(result):
    """``(compare match, return)`` cycles of every gap interrupt that ran."""
    running = [(c, level) for c, v, kind, level in result.interrupts if v == 18 and kind == "R"]
    return [(a, b) for (a, up), (b, _) in zip(running, running[1:], strict=False) if up]


def test_interrupt_model_matches_the_emulator(fw):
    model = ATMEGA2560_INTERRUPT
    rng = np.random.default_rng(13)
    w = rng.integers(1000, 2001, N_CH).astype(np.float64)
    result = run(fw, START + 6 * FRAME_CYCLES, [(START, encode_pulse_frame(1, w))])
    schedule = two_timer_schedule(w, valid_us=(1000.0, 2000.0), interrupt=model)
    table = schedule.interrupt_table(interrupts=True)
    runs = gap_interrupts(result)
    rises = [r for r, _ in result.pulses(0)]
    # edges by event: the PORTC pins follow the PORTA ones one cycle later
    edges = sorted({c for ch in range(N_CH) for c, _ in result.edges[ch]})
    events = [c for c in edges if c - 1 not in edges]
    for rise in rises[:-1]:
        frame = [(a, b) for a, b in runs if rise - TICK_CYCLES * model.lead_ticks - 16 < a
                 < rise + FRAME_CYCLES - TICK_CYCLES * model.lead_ticks - 16]
        # the rise is a gap interrupt of its own, then the table's interrupts
        assert len(frame) == len(table.compare_ticks) + 1
        played = [sum(a < e < b for e in events) for a, b in frame]
        assert played == [1, *table.events_per_interrupt.tolist()]
        # armed on the table's ticks, counted from the rise
        armed = np.array([a for a, _ in frame[1:]]) - rise
        assert np.abs(armed - table.compare_ticks * TICK_CYCLES).max() < 2 * TICK_CYCLES
    one_event = [(a, b) for a, b in runs if sum(a < e < b for e in events) == 1]
    lengths = [b - a for a, b in one_event]
    exits = [b - max(e for e in events if a < e < b) for a, b in one_event]
    assert abs(max(lengths) - model.isr_cycles) < TICK_CYCLES
    assert max(exits) <= model.exit_cycles
    print(f"gap interrupt: {len(table.compare_ticks)} per frame and the rise, one-event "
          f"length {min(lengths)}..{max(lengths)} cycles (model {model.isr_cycles}), last "
          f"write to return {min(exits)}..{max(exits)} (model {model.exit_cycles})")


def test_ik_on_the_mcu_matches_pk_inverse(fw):
    rng = np.random.default_rng(14)
    robot = fw.robot
    n, third = 1000, 333
    legs = rng.integers(0, robot.n_legs, n)
    lim = robot.joint_limits[legs]
    q = rng.uniform(lim[..., 0], lim[..., 1])
    # a third with one joint at a limit ...
    rows = np.arange(third)
    joint = rng.integers(0, 3, third)
    q[rows, joint] = lim[rows, joint, rng.integers(0, 2, third)]
    all_legs = np.broadcast_to(pk.inverse(robot, robot.neutral_feet)[0], (n, robot.n_legs, 3))
    all_legs = all_legs.copy()
    all_legs[np.arange(n), legs] = q
    feet = pk.forward(robot, all_legs)[np.arange(n), legs]
    # ... a third 0.1 to 10 mm inside the reach sphere around the hip
    near = slice(third, 2 * third)
    direction = rng.normal(size=(third, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    reach = robot.coxa + robot.femur + robot.tibia
    feet[near] = (robot.hip_positions[legs[near]]
                  + direction * (reach - 10.0 ** rng.uniform(-4, -2, (third, 1))))
    feet32 = feet.astype(np.float32)
    mcu = solve_on_mcu(fw, legs, feet32)
    poses = np.broadcast_to(robot.neutral_feet, (n, robot.n_legs, 3)).copy()
    poses[np.arange(n), legs] = feet32
    ref, ok = pk.inverse(robot, poses)
    ref, ok = ref[np.arange(n), legs], ok[np.arange(n), legs]
    mcu_ok = mcu[:, 1] > 0
    both = ok & mcu_ok
    err = np.abs(mcu[both, 2:5] - ref[both])
    assert err.max() <= 1e-5
    # the flags differ only within float rounding of a joint limit
    differ = ok != mcu_ok
    angles = np.where(ok[:, None], ref, mcu[:, 2:5])[differ]
    to_limit = np.abs(angles[..., None] - lim[differ]).min(axis=(1, 2))
    assert (to_limit <= 1e-5).all()
    cycles = mcu[mcu_ok, 5]
    # the requirement: at most 8,000 cycles per leg (the emulator's count, so
    # the same on every host)
    assert np.median(cycles) <= 8000 and cycles.max() <= 8000
    print(f"IK on the MCU: {both.sum()} of {n} solved by both, max angle error "
          f"{err.max():.2e} rad, ok differs on {differ.sum()} (all within 1e-5 rad of a "
          f"limit), cycles per leg median {np.median(cycles):.0f} max {cycles.max():.0f}")


@pytest.mark.parametrize(("kind", "top", "bound"), [("atan", 1.0, 7e-7),
                                                    ("asin", np.sqrt(0.5), 6e-7)])
def test_segment_tables_as_the_firmware_reads_them(kind, top, bound):
    """ik.c's arctangent and arcsine, in float32 as on the MCU, against numpy's."""
    from pentapod_kin.firmware.project import ASIN_BITS, ATAN_BITS, SEGMENT_EXP, segment_table

    table = segment_table(kind).astype(np.float32)
    bits = ATAN_BITS if kind == "atan" else ASIN_BITS
    rng = np.random.default_rng(3)
    u = np.concatenate([np.linspace(0.0, top, 200_001),
                        2.0 ** rng.uniform(-12.0, np.log2(top), 200_000),
                        [np.float32(top)]]).astype(np.float32)
    u = u[u <= np.float32(top) * np.float32(1.0 + 2.0**-20)]
    pattern = u.view(np.uint32).astype(np.int64)
    seg = (pattern >> (23 - bits)) - ((127 + SEGMENT_EXP) << bits)
    row = table[np.clip(seg, 0, len(table) - 1)]
    line = row[:, 0] + row[:, 1] * u  # float32: one product, one sum, as in C
    got = np.where(seg < 0, u, line).astype(np.float64)
    want = (np.arctan if kind == "atan" else np.arcsin)(u.astype(np.float64))
    assert np.abs(got - want).max() <= bound
