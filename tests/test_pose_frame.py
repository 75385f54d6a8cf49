"""The pose frame: round trip, CRC, ranges, counters, fuzzing; the walk frame untouched."""

import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.gait import Planner
from pentapod_kin.remote import (
    MAX_WIRE_SHIFT,
    MAX_WIRE_TILT,
    POSE_FRAME_SIZE,
    POSE_SYNC,
    Controller,
    Decoder,
    PoseCommand,
    PoseDecoder,
    crc16_ccitt_false,
    encode,
    encode_pose,
)

FLOAT32_TOL = 1e-6
SETTINGS = settings(max_examples=200, deadline=None)

offsets = st.tuples(*[st.floats(-MAX_WIRE_SHIFT, MAX_WIRE_SHIFT, width=32)] * 3,
                    *[st.floats(-MAX_WIRE_TILT, MAX_WIRE_TILT, width=32)] * 2,
                    st.floats(-3.0, 3.0, width=32))


def forge(seq, values, crc=None, length=26, sync=POSE_SYNC):
    """A pose frame with any payload (even an invalid one), the CRC right unless given."""
    body = bytes([length]) + struct.pack("<H6f", seq, *values)
    return sync + body + struct.pack("<H", crc16_ccitt_false(body) if crc is None else crc)


def is_valid(command):
    o = command.offset
    return (all(math.isfinite(v) for v in o) and max(map(abs, o[:3])) <= MAX_WIRE_SHIFT
            and max(map(abs, o[3:5])) <= MAX_WIRE_TILT and abs(o[5]) <= math.pi)


@given(st.integers(0, 65535), offsets)
def test_round_trip(seq, offset):
    frame = encode_pose(seq, offset)
    assert len(frame) == POSE_FRAME_SIZE == 31 and frame[:2] == POSE_SYNC
    got = PoseDecoder().feed_frame(frame, now=2.0)
    assert (got.seq, got.received) == (seq, 2.0)
    np.testing.assert_allclose(got.offset, offset, rtol=0, atol=FLOAT32_TOL)


def test_the_walk_frame_is_unchanged():
    # a fixed frame of the 20-byte layout, byte for byte
    frame = encode(7, (0.1, -0.05, 0.25))
    assert len(frame) == 20
    assert frame == (b"\xa5\x5a\x0f\x03\x07\x00" + struct.pack("<fff", 0.1, -0.05, 0.25)
                     + struct.pack("<H", crc16_ccitt_false(frame[2:18])))
    # the command decoder skips pose frames as garbage and the pose decoder refuses walk frames
    decoder = Decoder()
    assert decoder.feed(encode_pose(1, [0.0] * 6), now=0.0) == []
    assert decoder.counts.accepted == 0
    poses = PoseDecoder()
    assert poses.feed_frame(frame + bytes(11), now=0.0) is None
    assert poses.counts.malformed == 1


@pytest.mark.parametrize(("message", "kind"), [
    (forge(1, [0.0] * 6, crc=0), "bad_crc"),
    (forge(1, [0.0] * 6)[:-1], "truncated"),
    (forge(1, [0.0] * 6) + b"\x00", "oversized"),
    (forge(1, [0.0] * 6, length=25), "malformed"),
    (forge(1, [0.0] * 6, sync=b"\xa5\x5a"), "malformed"),
    (forge(1, [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]), "out_of_range"),
    (forge(1, [0.0, 0.0, 0.0, 1.2, 0.0, 0.0]), "out_of_range"),
    (forge(1, [0.0, 0.0, 0.0, 0.0, 0.0, 3.2]), "out_of_range"),
    (forge(1, [0.0, math.nan, 0.0, 0.0, 0.0, 0.0]), "non_finite"),
    (forge(1, [0.0, 0.0, 0.0, 0.0, math.inf, 0.0]), "non_finite"),
])
def test_each_bad_frame_is_dropped_and_counted_by_kind(message, kind):
    decoder = PoseDecoder()
    assert decoder.feed_frame(message, now=0.0) is None
    counts = decoder.counts.as_dict()
    assert counts[kind] == 1 and counts["rejected"] == 1 and counts["accepted"] == 0


def test_sequence_numbers_newer_repeated_stale_and_sessions():
    decoder = PoseDecoder(session_timeout=1.0)
    frame = lambda seq: encode_pose(seq, [0.0, 0.0, 0.01, 0.0, 0.0, 0.0])  # noqa: E731
    assert decoder.feed_frame(frame(65535), now=0.0) is not None
    assert decoder.feed_frame(frame(0), now=0.1) is not None  # wraps
    assert decoder.feed_frame(frame(0), now=0.2) is None
    assert decoder.feed_frame(frame(65000), now=0.3) is None
    assert (decoder.counts.repeated, decoder.counts.stale) == (1, 1)
    assert decoder.feed_frame(frame(65000), now=1.5) is not None  # a new session
    decoder.new_session()
    assert decoder.feed_frame(frame(3), now=1.6) is not None


@SETTINGS
@given(st.lists(st.binary(max_size=40), max_size=20))
def test_random_bytes_never_raise_and_accept_only_valid_poses(messages):
    decoder = PoseDecoder()
    for message in messages:
        got = decoder.feed_frame(message, now=0.0)
        assert got is None or is_valid(got)
    counts = decoder.counts
    assert counts.accepted + counts.rejected == len(messages) and counts.garbage_bytes == 0


@SETTINGS
@given(st.integers(0, 65535), offsets, st.integers(0, POSE_FRAME_SIZE - 1), st.integers(1, 255))
def test_any_corrupted_byte_is_caught(seq, offset, index, flip):
    frame = bytearray(encode_pose(seq, offset))
    frame[index] ^= flip
    assert PoseDecoder().feed_frame(bytes(frame), now=0.0) is None


@pytest.mark.parametrize(("seq", "offset", "match"), [
    (-1, [0.0] * 6, "seq"),
    (70000, [0.0] * 6, "seq"),
    (0, [0.0] * 5, r"shape \(6,\)"),
    (0, "level", "real numbers"),
    (0, [0.0, 0.0, 0.0, 0.0, 0.0, math.nan], "non finite"),
    (0, [0.0, 0.0, -0.6, 0.0, 0.0, 0.0], "out of range"),
    (0, [0.0, 0.0, 0.0, 0.0, 1e39, 0.0], "non finite"),
])
def test_encode_refuses_what_no_valid_frame_carries(seq, offset, match):
    with pytest.raises(ValueError, match=match):
        encode_pose(seq, offset)


def test_controller_hands_the_pose_to_the_planner():
    robot = pk.Robot()
    controller = Controller(Planner(robot, 0.01))
    controller.submit_pose(PoseCommand(1, (0.0, 0.0, -0.02, 0.05, 0.1, 0.0)))
    for _ in range(50):
        state = controller.tick()
    np.testing.assert_allclose(state.pose_offset, [0.0, 0.0, -0.02, 0.05, 0.1, 0.0], atol=1e-12)
    assert state.body[2] == pytest.approx(robot.stand_height - 0.02, abs=1e-12)
