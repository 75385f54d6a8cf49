"""The remote-control wire format, its stream decoder (with fuzzing) and the controller."""

import math
import re
import struct
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.gait import Planner
from pentapod_kin.remote import (
    COMMAND_FRAME_SIZE,
    MAX_WIRE_SPEED,
    MAX_WIRE_TURN_RATE,
    Command,
    Controller,
    Decoder,
    Mode,
    Posture,
    crc16_ccitt_false,
    decode_pulse_frame,
    encode,
    encode_pulse_frame,
)

SETTINGS = settings(max_examples=80, deadline=None)
ROBOT = pk.Robot()
#: Control period of the controller tests, seconds.
DT = 0.02
#: Slack on joint angles (rad), the servo speed per tick and times (s): rounding only.
ANGLE_TOL = 1e-9
#: Slack on positions, metres: rounding only.
POSITION_TOL = 1e-9
#: Longest a sit-down or stand-up may take, ticks.
MAX_SEQUENCE_TICKS = 2000
#: float32 carries a velocity to within half an ulp of 2 m/s.
FLOAT32_TOL = 2e-7
#: Fuzz campaign size (deterministic, seeded).
CAMPAIGN_FRAMES = 20_000
NOISE_BYTES = 1_000_000
#: What the hypothesis fuzz tests fed the decoder, printed by the campaign test.
TALLY = Counter()


def reference_frame(mode, seq, vx, vy, wz, length=15):
    """The frame of the byte table in docs/protocols.md, written apart from remote/frame.py."""
    body = bytes([length, mode]) + seq.to_bytes(2, "little") + struct.pack("<fff", vx, vy, wz)
    crc = reference_crc(body)
    return b"\xa5\x5a" + body + bytes([crc & 0xFF, crc >> 8])


def reference_crc(data):
    """Bitwise CRC-16/CCITT-FALSE."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else crc << 1
            crc &= 0xFFFF
    return crc


def is_valid(command):
    v = (command.vx, command.vy, command.wz)
    return (
        all(math.isfinite(c) for c in v)
        and abs(command.vx) <= MAX_WIRE_SPEED
        and abs(command.vy) <= MAX_WIRE_SPEED
        and abs(command.wz) <= MAX_WIRE_TURN_RATE
        and (command.mode == Mode.WALK or not any(v))
    )


speeds = st.floats(-MAX_WIRE_SPEED, MAX_WIRE_SPEED, allow_nan=False, width=32)
turns = st.floats(-6.25, 6.25, allow_nan=False, width=32)
walks = st.tuples(speeds, speeds, turns)


def walk_stream(n, start=0, rng=None):
    rng = rng or np.random.default_rng(0)
    v = rng.uniform(-0.3, 0.3, size=(n, 3))
    frames = [encode((start + k) % 65536, v[k]) for k in range(n)]
    return frames, np.float32(v).astype(float)


# ------------------------------------------------------------------ format


def test_crc_check_value_and_reference():
    assert crc16_ccitt_false(b"123456789") == 0x29B1
    rng = np.random.default_rng(1)
    for size in (0, 1, 15, 40):
        data = rng.integers(0, 256, size, dtype=np.uint8).tobytes()
        assert crc16_ccitt_false(data) == reference_crc(data)


def test_frame_layout_byte_by_byte():
    frame = encode(0x1234, (0.25, -0.5, 1.0), Mode.WALK)
    assert len(frame) == COMMAND_FRAME_SIZE == 20
    assert frame == reference_frame(3, 0x1234, 0.25, -0.5, 1.0)
    assert frame[:6] == bytes([0xA5, 0x5A, 15, 3, 0x34, 0x12])
    assert struct.unpack("<fff", frame[6:18]) == (0.25, -0.5, 1.0)
    assert int.from_bytes(frame[18:], "little") == reference_crc(frame[2:18])
    assert encode(9, mode=Mode.STOP) == reference_frame(0, 9, 0.0, 0.0, 0.0)
    assert [m.value for m in (Mode.STOP, Mode.STAND, Mode.SIT, Mode.WALK)] == [0, 1, 2, 3]


@SETTINGS
@given(st.integers(0, 65535), walks)
def test_round_trip(seq, velocity):
    command = Decoder().feed(encode(seq, velocity), now=1.0)
    assert len(command) == 1
    c = command[0]
    assert (c.mode, c.seq, c.received) == (Mode.WALK, seq, 1.0)
    np.testing.assert_allclose(c.velocity, velocity, rtol=0, atol=FLOAT32_TOL)


@pytest.mark.parametrize("mode", [Mode.STOP, Mode.STAND, Mode.SIT])
def test_round_trip_modes(mode):
    (c,) = Decoder().feed(encode(5, mode=mode))
    assert c.mode == mode and not c.velocity.any()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seq": -1}, r"seq must be an integer in \[0, 65535\], got -1"),
        ({"seq": 65536}, r"got 65536"),
        ({"seq": 1.0}, r"got 1.0"),
        ({"seq": True}, r"got True"),
        ({"seq": 0, "velocity": (math.nan, 0, 0)}, r"non finite"),
        ({"seq": 0, "velocity": (0, math.inf, 0)}, r"non finite"),
        ({"seq": 0, "velocity": (2.5, 0, 0)}, r"\[2.5, 0.0, 0.0\] is out of range"),
        ({"seq": 0, "velocity": (0, 0, 7.0)}, r"out of range"),
        ({"seq": 0, "velocity": (0, 0, 1e300)}, r"out of range"),
        ({"seq": 0, "velocity": (0.1, 0, 0), "mode": Mode.STAND}, r"malformed for mode STAND"),
        ({"seq": 0, "velocity": (0.1, 0)}, r"shape \(3,\).*got shape \(2,\)"),
        ({"seq": 0, "velocity": "fast"}, r"real numbers, got 'fast'"),
        ({"seq": 0, "mode": 7}, r"mode must be one of .*got 7"),
    ],
)
def test_encode_refuses_what_no_valid_frame_carries(kwargs, match):
    with pytest.raises(ValueError, match=match):
        encode(**kwargs)


# ------------------------------------------------------------------ stream


@SETTINGS
@given(st.data())
def test_split_chunks_decode_every_frame_in_order(data):
    rng = np.random.default_rng(2)
    frames, v = walk_stream(12, start=data.draw(st.integers(0, 65535)), rng=rng)
    stream = b"".join(frames)
    cuts = sorted(data.draw(st.lists(st.integers(0, len(stream)), max_size=30)))
    decoder = Decoder()
    got = []
    for a, b in zip([0, *cuts], [*cuts, len(stream)], strict=True):
        got += decoder.feed(stream[a:b], now=0.0)
    TALLY.update(frames=12, chunks=len(cuts) + 1)
    np.testing.assert_allclose([c.velocity for c in got], v, rtol=0, atol=0)
    assert decoder.counts.accepted == 12 and decoder.counts.rejected == 0
    assert decoder.counts.garbage_bytes == 0 and decoder.pending == 0


no_sync_garbage = st.binary(max_size=40).map(lambda b: b.replace(b"\xa5", b"\x00"))


@SETTINGS
@given(st.lists(no_sync_garbage, min_size=11, max_size=11))
def test_resynchronises_after_garbage(garbage):
    frames, v = walk_stream(10)
    stream = garbage[0] + b"".join(f + g for f, g in zip(frames, garbage[1:], strict=True))
    decoder = Decoder()
    got = decoder.feed(stream, now=0.0)
    TALLY.update(frames=10, garbage_bytes=sum(map(len, garbage)))
    np.testing.assert_allclose([c.velocity for c in got], v, rtol=0, atol=0)
    assert decoder.counts.garbage_bytes == sum(map(len, garbage))


@SETTINGS
@given(st.lists(st.binary(max_size=64), max_size=20))
def test_random_bytes_never_raise_and_accept_only_valid_commands(chunks):
    decoder = Decoder()
    for chunk in chunks:
        got = decoder.feed(chunk, now=0.0)
        single = decoder.feed_frame(chunk, now=0.0)
        got += [single] if single else []
        TALLY.update(random_bytes=2 * len(chunk),
                     invalid_accepted=sum(not is_valid(c) for c in got))
        assert all(map(is_valid, got))
        assert decoder.pending < COMMAND_FRAME_SIZE
    decoder.close()
    assert decoder.pending == 0


@SETTINGS
@given(st.lists(st.binary(max_size=30), min_size=6, max_size=6))
def test_valid_frames_survive_arbitrary_garbage(garbage):
    # garbage may hold sync patterns that swallow part of the next frame; the
    # decoder restarts one byte later, so it still finds the real frame
    frames, v = walk_stream(5)
    stream = garbage[0] + b"".join(f + g for f, g in zip(frames, garbage[1:], strict=True))
    got = Decoder().feed(stream, now=0.0)
    TALLY.update(frames=5, garbage_bytes=sum(map(len, garbage)),
                 invalid_accepted=sum(not is_valid(c) for c in got))
    assert all(is_valid(c) for c in got)
    np.testing.assert_allclose([c.velocity for c in got if c.seq < 5], v, rtol=0, atol=0)


@SETTINGS
@given(st.integers(0, 4), st.sets(st.integers(0, 8 * COMMAND_FRAME_SIZE - 1), min_size=1,
                                  max_size=3))
def test_bit_flips_are_never_accepted(victim, bits):
    frames, v = walk_stream(5)
    corrupt = bytearray(frames[victim])
    for bit in bits:
        corrupt[bit // 8] ^= 1 << (bit % 8)
    frames[victim] = bytes(corrupt)
    decoder = Decoder()
    got = decoder.feed(b"".join(frames), now=0.0)
    TALLY.update(frames=5, bit_flipped_frames=1,
                 invalid_accepted=sum(c.seq == victim for c in got))
    assert [c.seq for c in got] == [k for k in range(5) if k != victim]
    np.testing.assert_allclose([c.velocity for c in got], np.delete(v, victim, 0), rtol=0, atol=0)
    assert decoder.counts.rejected + decoder.counts.garbage_bytes > 0


@pytest.mark.parametrize(
    ("frame", "kind"),
    [
        (reference_frame(3, 1, math.nan, 0, 0), "non_finite"),
        (reference_frame(3, 1, 0, -math.inf, 0), "non_finite"),
        (reference_frame(3, 1, 0, 0, math.inf), "non_finite"),
        (reference_frame(3, 1, 2.01, 0, 0), "out_of_range"),
        (reference_frame(3, 1, 0, 0, -6.3), "out_of_range"),
        (reference_frame(4, 1, 0, 0, 0), "malformed"),
        (reference_frame(255, 1, 0, 0, 0), "malformed"),
        (reference_frame(1, 1, 0.1, 0, 0), "malformed"),
        (reference_frame(0, 1, 0, 0, 0.5), "malformed"),
        (reference_frame(3, 1, 0, 0, 0)[:-1] + b"\x00", "bad_crc"),
        (reference_frame(3, 1, 0, 0, 0, length=16) + b"\x00", "oversized"),
        (reference_frame(3, 1, 0, 0, 0, length=200), "oversized"),
        (reference_frame(3, 1, 0, 0, 0, length=3), "malformed"),
    ],
)
def test_invalid_frames_are_counted_by_kind(frame, kind):
    decoder = Decoder()
    assert decoder.feed(frame, now=0.0) == []
    assert getattr(decoder.counts, kind) == 1
    assert decoder.counts.accepted == 0
    # the stream goes on: the next valid frame is decoded
    (c,) = decoder.feed(encode(2, (0.1, 0, 0)), now=0.0)
    assert c.seq == 2


def test_truncated_frame_followed_by_a_new_one():
    decoder = Decoder()
    stream = encode(1, (0.1, 0, 0))[:11] + encode(2, (0.2, 0, 0)) + encode(3)[:7]
    got = decoder.feed(stream, now=0.0)
    assert [c.seq for c in got] == [2]
    assert decoder.counts.truncated == 1 and decoder.pending == 7
    decoder.close()
    assert decoder.counts.truncated == 2 and decoder.pending == 0


def test_feed_frame_takes_exactly_one_frame():
    decoder = Decoder()
    frame = encode(1, (0.1, 0, 0))
    assert decoder.feed_frame(frame, now=0.0).seq == 1
    assert decoder.feed_frame(frame[:-1], now=0.0) is None
    assert decoder.feed_frame(encode(2) + b"\x00", now=0.0) is None
    assert decoder.feed_frame(b"\x00" + encode(3)[1:], now=0.0) is None
    assert decoder.feed_frame(encode(4)[:-1] + b"\x00", now=0.0) is None
    assert decoder.feed_frame(encode(1), now=0.0) is None
    counts = decoder.counts
    assert (counts.accepted, counts.truncated, counts.oversized, counts.malformed,
            counts.bad_crc, counts.repeated) == (1, 1, 1, 1, 1, 1)


# ------------------------------------------------------------------ sequence numbers


def test_repeated_and_stale_sequence_numbers_with_wrap_around():
    decoder = Decoder()
    seqs = [65534, 65535, 0, 0, 65535, 1, 32769, 0, 5, 32772]
    accepted = [bool(decoder.feed(encode(s), now=0.1 * k)) for k, s in enumerate(seqs)]
    # 65535 -> 0 wraps; 0 again repeats; 65535 after 0 is stale; 1 -> 32769 is
    # 32768 ahead, as far behind, so stale; 1 -> 0 is stale; 5 -> 32772 is the
    # farthest ahead still newer (32767)
    assert accepted == [True, True, True, False, False, True, False, False, True, True]
    assert (decoder.counts.repeated, decoder.counts.stale) == (1, 3)


def test_session_timeout_and_new_session_accept_any_sequence_number():
    decoder = Decoder(session_timeout=1.0)
    assert decoder.feed(encode(100), now=0.0)
    assert not decoder.feed(encode(3), now=0.5)
    assert decoder.feed(encode(3), now=1.6)
    decoder.new_session()
    assert decoder.feed(encode(3), now=1.7)


def test_rate_and_age():
    clock = [0.0]
    decoder = Decoder(rate_window=1.0, clock=lambda: clock[0])
    assert decoder.age_s() == math.inf and decoder.rate_hz() == 0.0
    for k in range(40):  # 20 Hz for 2 s
        clock[0] = 0.05 * k
        decoder.feed(encode(k))
    assert decoder.rate_hz() == pytest.approx(20.0)
    clock[0] = 1.95 + 0.3
    assert decoder.age_s() == pytest.approx(0.3)
    assert decoder.rate_hz() == pytest.approx(14.0)
    clock[0] = 5.0
    assert decoder.rate_hz() == 0.0


@pytest.mark.parametrize("bad", [0, -1.0, math.inf, math.nan, "1"])
def test_decoder_options_are_checked(bad):
    with pytest.raises(ValueError, match=rf"^session_timeout must .* got {re.escape(repr(bad))}$"):
        Decoder(session_timeout=bad)


@pytest.mark.parametrize("name", ["session_timeout", "rate_window"])
def test_decoder_refuses_a_bool_option(name):
    with pytest.raises(ValueError, match=f"^{name} must be a real number, not a bool, got True$"):
        Decoder(**{name: True})


# ------------------------------------------------------------------ campaign


def test_fuzz_campaign_figures(capsys):
    """A seeded campaign of every kind of damage; prints the figures for the report."""
    rng = np.random.default_rng(3)
    decoder = Decoder()
    sent = {}
    stream = bytearray()
    garbage_bytes = corrupted = invalid_values = replays = 0
    recent = []
    seq = 0
    for _ in range(CAMPAIGN_FRAMES):
        kind = rng.choice(["good", "garbage", "flip", "cut", "invalid", "replay"],
                          p=[.45, .2, .1, .1, .1, .05])
        if kind == "replay":  # an old good frame again: repeated or stale
            if recent:
                stream += recent[int(rng.integers(len(recent)))]
                replays += 1
                continue
            kind = "good"
        velocity = np.float32(rng.uniform(-0.5, 0.5, 3)).astype(float)
        frame = bytearray(encode(seq, velocity))
        if kind == "garbage":
            noise = rng.integers(0, 256, int(rng.integers(1, 40)), dtype=np.uint8).tobytes()
            garbage_bytes += len(noise)
            stream += noise
        elif kind == "flip":
            for bit in rng.choice(8 * len(frame), int(rng.integers(1, 4)), replace=False):
                frame[bit // 8] ^= 1 << (bit % 8)
            corrupted += 1
        elif kind == "cut":
            frame = frame[: int(rng.integers(1, len(frame)))]
            corrupted += 1
        elif kind == "invalid":
            bad = rng.choice([math.nan, math.inf, 3.0, -9.0])
            frame = bytearray(reference_frame(3, seq, bad, 0.0, 0.0))
            invalid_values += 1
        if kind in ("good", "garbage"):
            sent[seq] = velocity
            recent = [*recent[-4:], bytes(frame)]
        stream += frame
        seq = (seq + 1) % 65536
    got = []
    at = 0
    while at < len(stream):  # arbitrary chunks, 1..64 bytes
        step = int(rng.integers(1, 65))
        got += decoder.feed(bytes(stream[at : at + step]), now=0.0)
        at += step
    invalid_accepted = sum(
        1 for c in got if not is_valid(c) or c.seq not in sent
        or not np.array_equal(c.velocity, sent[c.seq])
    )
    counts = decoder.counts
    noise_decoder = Decoder()  # pure noise, in arbitrary chunks
    noise = rng.bytes(NOISE_BYTES)
    from_noise = []
    for at in range(0, NOISE_BYTES, 997):
        from_noise += noise_decoder.feed(noise[at : at + 997], now=0.0)
    with capsys.disabled():
        print(f"\nfuzz campaign: frames tried={CAMPAIGN_FRAMES} valid sent={len(sent)} "
              f"corrupted (bit flips or cut)={corrupted} invalid values={invalid_values} "
              f"garbage bytes injected={garbage_bytes} accepted={counts.accepted} "
              f"invalid frames accepted={invalid_accepted}")
        print(f"decoder counts: {counts.as_dict()}")
        print(f"random bytes={NOISE_BYTES} frames accepted from noise={len(from_noise)} "
              f"(invalid: {sum(not is_valid(c) for c in from_noise)}), "
              f"rejected={noise_decoder.counts.rejected}")
        print(f"hypothesis fuzz tests before this one: {dict(TALLY)}")
    assert invalid_accepted == 0
    assert all(map(is_valid, from_noise))
    assert counts.accepted == len(got) >= 0.99 * len(sent)
    assert counts.non_finite + counts.out_of_range == invalid_values
    assert counts.repeated + counts.stale == replays


# ------------------------------------------------------------------ pulse frames


def test_pulse_frame_layout_and_round_trip():
    pulses = np.array([1000.0, 1500.4, 2000.0, 1320.6])
    frame = encode_pulse_frame(258, pulses)
    assert len(frame) == 7 + 2 * 4
    assert frame[:5] == bytes([0xA5, 0x50, 4, 0x02, 0x01])
    assert frame[5:7] == (1000).to_bytes(2, "little")
    assert int.from_bytes(frame[-2:], "little") == reference_crc(frame[2:-2])
    seq, back = decode_pulse_frame(frame)
    assert seq == 258
    np.testing.assert_array_equal(back, [1000, 1500, 2000, 1321])


@pytest.mark.parametrize(
    ("pulses", "match"),
    [
        ([], r"1..255 channels, got shape \(0,\)"),
        (np.ones((2, 3)), r"got shape \(2, 3\)"),
        ([1500.0, math.nan], r"finite widths"),
        ([-1.0], r"finite widths"),
        ([70000.0], r"finite widths"),
        (["a"], r"real numbers"),
    ],
)
def test_pulse_frame_refuses_bad_pulses(pulses, match):
    with pytest.raises(ValueError, match=match):
        encode_pulse_frame(0, pulses)


def test_decode_pulse_frame_refuses_damage():
    frame = encode_pulse_frame(1, [1500.0] * 15)
    with pytest.raises(ValueError, match="CRC mismatch"):
        decode_pulse_frame(frame[:-1] + bytes([frame[-1] ^ 1]))
    with pytest.raises(ValueError, match="must be 37 bytes, got 36"):
        decode_pulse_frame(frame[:-1])
    with pytest.raises(ValueError, match="not a pulse frame"):
        decode_pulse_frame(encode(1))


# ------------------------------------------------------------------ controller


class RecordingPlanner(Planner):
    """The gait planner, recording what each step got (None: no fresh command)."""

    def __init__(self, robot=ROBOT, dt=DT, **options):
        super().__init__(robot, dt, **options)
        self.steps = []

    def step(self, command, contacts=None):
        self.steps.append(None if command is None else np.array(command))
        return super().step(command, contacts)


def walk(seq, v):
    return Command(Mode.WALK, seq, *v)


def test_controller_clips_to_the_robot():
    planner = RecordingPlanner()
    controller = Controller(planner, max_speed=0.2, max_turn_rate=1.0)
    controller.submit(walk(0, (0.3, 0.4, -1.5)))
    controller.tick()
    np.testing.assert_allclose(planner.steps[-1], [0.12, 0.16, -1.0], rtol=0, atol=1e-15)
    controller.submit(walk(1, (0.05, 0.0, 0.5)))
    controller.tick()
    np.testing.assert_array_equal(planner.steps[-1], [0.05, 0.0, 0.5])


def test_no_fresh_command_goes_to_the_planner_watchdog():
    planner = RecordingPlanner(command_timeout=0.25)
    controller = Controller(planner)
    assert controller.command_timeout == 0.25
    controller.submit(walk(0, (0.1, 0.0, 0.0)))
    states = [controller.tick() for _ in range(40)]
    assert planner.steps[0][0] == 0.1 and planner.steps[1:] == [None] * 39
    # the fresh tick plus 12 ticks (0.24 s) of going on, then the body stops
    moving = [bool(s.velocity.any()) for s in states]
    assert moving == [True] * 13 + [False] * 27
    assert controller.timed_out
    assert states[-1].contact.all()
    controller.submit(walk(1, (0.1, 0.0, 0.0)))
    controller.tick()
    assert planner.steps[-1][0] == 0.1 and not controller.timed_out


def test_stop_latches_until_stand():
    planner = RecordingPlanner()
    controller = Controller(planner)
    sequence = [walk(0, (0.1, 0, 0)), Command(Mode.STOP, 1, 0, 0, 0), walk(2, (0.1, 0, 0)),
                Command(Mode.STAND, 3, 0, 0, 0), walk(4, (0.1, 0, 0))]
    for command in sequence:
        controller.submit(command)
        controller.tick()
    assert [s[0] for s in planner.steps] == [0.1, 0, 0, 0, 0.1]
    controller.submit(Command(Mode.STOP, 5, 0, 0, 0))
    controller.tick()
    assert controller.latched and controller.mode == Mode.STOP
    assert controller.ignored_walks == 0 and controller.posture == Posture.STANDING


@pytest.mark.parametrize("name", ["max_speed", "max_turn_rate"])
def test_controller_options_are_checked(name):
    with pytest.raises(ValueError, match=f"{name} must be a positive finite number, got -1"):
        Controller(Planner(ROBOT, DT), **{name: -1})


@pytest.mark.parametrize("name", ["max_speed", "max_turn_rate"])
def test_controller_refuses_a_bool_limit(name):
    with pytest.raises(ValueError, match=f"^{name} must be a real number, not a bool, got True$"):
        Controller(Planner(ROBOT, DT), **{name: True})


def test_controller_drives_the_real_planner():
    controller = Controller(Planner(ROBOT, DT))
    decoder = Decoder()
    for k in range(50):  # 1 s of forward commands at 50 Hz
        for command in decoder.feed(encode(k, (0.08, 0.0, 0.0)), now=DT * k):
            controller.submit(command)
        state = controller.tick()
    assert state.body[0] > 0.02
    for _ in range(50):  # the phone goes quiet: stopped after the timeout
        state = controller.tick()
    x = state.body[0]
    for _ in range(10):
        state = controller.tick()
    assert state.body[0] == x and not state.velocity.any()


# ------------------------------------------------------------------ sit and stand


class Cycle:
    """Drives a controller and keeps every state it returned."""

    def __init__(self, controller):
        self.controller = controller
        self.seq = 0
        self.states = [controller.state]

    def send(self, mode, velocity=(0.0, 0.0, 0.0)):
        self.controller.submit(Command(Mode(mode), self.seq, *velocity))
        self.seq += 1
        return self.tick()

    def tick(self):
        self.states.append(self.controller.tick())
        return self.states[-1]

    def until(self, posture, walk_every=None):
        """Tick until ``posture``, sending a walk frame every ``walk_every`` ticks."""
        for k in range(1, MAX_SEQUENCE_TICKS):
            if self.controller.posture == posture:
                return k
            if walk_every and k % walk_every == 0:
                self.send(Mode.WALK, (0.1, 0.0, 0.0))
            else:
                self.tick()
        raise AssertionError(f"no {posture.name} after {MAX_SEQUENCE_TICKS} ticks")


def assert_servos_can_follow(states, robot=ROBOT, dt=DT):
    """Every state inside the joint limits, no joint faster than servo_speed."""
    angles = np.array([s.angles for s in states])
    limits = robot.joint_limits
    assert (angles >= limits[..., 0] - ANGLE_TOL).all()
    assert (angles <= limits[..., 1] + ANGLE_TOL).all()
    assert np.abs(np.diff(angles, axis=0)).max() <= robot.servo_speed * dt + ANGLE_TOL
    times = np.diff([s.t for s in states])
    np.testing.assert_allclose(times, dt, rtol=0, atol=ANGLE_TOL)


def assert_feet_follow_the_angles(states, robot=ROBOT):
    """The reported world feet are where the joint angles put them."""
    for s in states:
        x, y, z, _, _, yaw = s.body
        c, n = np.cos(yaw), np.sin(yaw)
        local = pk.forward(robot, s.angles)
        world = np.stack([x + c * local[:, 0] - n * local[:, 1],
                          y + n * local[:, 0] + c * local[:, 1], z + local[:, 2]], axis=1)
        np.testing.assert_allclose(s.feet, world, rtol=0, atol=POSITION_TOL)


@given(st.floats(-0.15, 0.15), st.floats(-0.15, 0.15), st.floats(-0.8, 0.8),
       st.integers(1, 150))
@settings(max_examples=15, deadline=None)
def test_sit_then_stand_then_walk_on(vx, vy, wz, walk_ticks):
    planner = Planner(ROBOT, DT)
    cycle = Cycle(Controller(planner))
    for _ in range(walk_ticks):
        cycle.send(Mode.WALK, (vx, vy, wz))
    stopped_at = len(cycle.states)
    cycle.send(Mode.SIT)
    cycle.until(Posture.SITTING, walk_every=5)  # walk frames while sitting down: ignored
    controller = cycle.controller
    assert controller.ignored_walks > 0 and controller.sit_refusals == 0
    sat = cycle.states[-1]
    assert sat.body[2] == 0.0 and not sat.contact.any()
    np.testing.assert_allclose(sat.body[3:5], 0.0, rtol=0, atol=ANGLE_TOL)
    going_down = cycle.states[stopped_at:]
    # the walk stops on the sit frame; from there the body only goes down
    place = going_down[0].body
    assert not going_down[0].velocity.any()
    for s in going_down:
        np.testing.assert_allclose(s.body[[0, 1, 5]], place[[0, 1, 5]], rtol=0,
                                   atol=POSITION_TOL)
    raised = [s for s in going_down if s.body[2] >= ROBOT.stand_height - POSITION_TOL]
    assert min(s.margin for s in raised) >= planner.min_margin - POSITION_TOL

    for _ in range(10):  # sitting: walk frames and silence change nothing
        cycle.send(Mode.WALK, (0.1, 0.0, 0.0))
        cycle.tick()
    assert controller.posture == Posture.SITTING and cycle.states[-1].body[2] == 0.0
    cycle.send(Mode.STAND)
    cycle.until(Posture.STANDING)
    stood = cycle.states[-1]
    assert stood.body[2] == pytest.approx(ROBOT.stand_height, abs=POSITION_TOL)
    np.testing.assert_allclose(stood.body[[0, 1, 5]], place[[0, 1, 5]], rtol=0,
                               atol=POSITION_TOL)
    assert stood.contact.all() and controller.planner is not planner

    walking_from = len(cycle.states) - 1
    for _ in range(60):
        cycle.send(Mode.WALK, (0.1, 0.0, 0.0))
    walked = cycle.states[walking_from:]
    steps = np.diff([s.body[:2] for s in walked], axis=0)
    assert np.hypot(*steps.T).max() <= 0.1 * DT + POSITION_TOL  # no jump
    heading = np.array([np.cos(place[5]), np.sin(place[5])])
    travel = walked[-1].body[:2] - place[:2]
    assert travel @ heading > 0.05  # forward in the sat heading, not the world's x
    assert_servos_can_follow(cycle.states)
    assert_feet_follow_the_angles(cycle.states)


def test_stand_while_sitting_down_sits_then_stands():
    cycle = Cycle(Controller(Planner(ROBOT, DT)))
    cycle.send(Mode.SIT)
    cycle.tick()
    assert cycle.controller.posture == Posture.SITTING_DOWN
    cycle.send(Mode.STAND)
    cycle.until(Posture.STANDING_UP)
    assert min(s.body[2] for s in cycle.states) == 0.0  # it sat first
    cycle.until(Posture.STANDING)
    assert not cycle.controller.latched
    assert_servos_can_follow(cycle.states)


def test_the_link_dropping_while_sitting_keeps_it_sat():
    cycle = Cycle(Controller(Planner(ROBOT, DT)))
    cycle.send(Mode.SIT)
    cycle.until(Posture.SITTING)
    sat = cycle.states[-1]
    for _ in range(50):
        cycle.tick()
    assert cycle.controller.timed_out and cycle.controller.posture == Posture.SITTING
    np.testing.assert_array_equal(cycle.states[-1].angles, sat.angles)
    assert cycle.states[-1].body[2] == 0.0


@pytest.mark.parametrize("options", [{"disabled_legs": (0,)},
                                     {"terrain": pk.terrain.incline(0.05)}],
                         ids=["disabled leg", "incline"])
def test_sit_only_stops_where_it_cannot_sit(options):
    cycle = Cycle(Controller(Planner(ROBOT, DT, **options)))
    assert not cycle.controller.can_sit
    cycle.send(Mode.WALK, (0.05, 0.0, 0.0))
    cycle.send(Mode.SIT)
    for _ in range(30):
        cycle.tick()
    controller = cycle.controller
    assert controller.sit_refusals == 1 and controller.latched
    assert controller.posture == Posture.STANDING and not cycle.states[-1].velocity.any()
    cycle.send(Mode.WALK, (0.05, 0.0, 0.0))
    assert controller.target.tolist() == [0.0, 0.0, 0.0]
