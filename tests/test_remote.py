"""The remote-control wire format and its stream decoder (with fuzzing); the pulse frames."""

import math
import re
import struct
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pentapod_kin.remote import (
    COMMAND_FRAME_SIZE,
    MAX_WIRE_SPEED,
    MAX_WIRE_TURN_RATE,
    Decoder,
    Mode,
    crc16_ccitt_false,
    decode_pulse_frame,
    encode,
    encode_pulse_frame,
)

SETTINGS = settings(max_examples=80, deadline=None)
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
