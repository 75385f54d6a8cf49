"""The teleop server over a real WebSocket on loopback, driven by aiohttp's client."""

import argparse
import asyncio
import contextlib

import numpy as np
import pytest

aiohttp = pytest.importorskip("aiohttp")

import pentapod_kin as pk  # noqa: E402
from pentapod_kin import teleop  # noqa: E402
from pentapod_kin.cli import teleop as teleop_cli  # noqa: E402
from pentapod_kin.remote import PULSE_SYNC, Mode, Posture, decode_pulse_frame, encode  # noqa: E402
from pentapod_kin.servo import ServoMap  # noqa: E402
from pentapod_kin.teleop import TeleopServer  # noqa: E402
from tests.test_remote_controller import (  # noqa: E402
    assert_feet_follow_the_angles,
    assert_servos_can_follow,
)

ROBOT = pk.Robot()
#: Commands sent at 20 Hz, twice the report's FU1 minimum.
SEND_PERIOD = 0.05
#: Longest wait for something the server should do within a few ticks, seconds.
PATIENCE = 5.0
#: Longest wait for a sit-down or a stand-up (a few seconds of ticks), seconds.
SEQUENCE_PATIENCE = 20.0
#: Slack on positions, metres: rounding only (the stream keeps 10 um).
POSITION_TOL = 1e-9


@contextlib.asynccontextmanager
async def serve(**options):
    server = TeleopServer(ROBOT, port=0, **options)
    await server.start()
    try:
        async with aiohttp.ClientSession() as http:
            yield server, http
    finally:
        await server.close()


def ws_url(server, token=None):
    return f"ws://127.0.0.1:{server.port}/ws" + (f"?token={token}" if token else "")


async def receive(ws, kind, predicate=lambda m: True, patience=PATIENCE):
    """The next JSON message of type ``kind`` that satisfies ``predicate``."""
    async def wait():
        while True:
            message = await ws.receive_json()
            if message["type"] == kind and predicate(message):
                return message

    return await asyncio.wait_for(wait(), patience)


async def until(condition, patience=PATIENCE):
    async def wait():
        while not condition():
            await asyncio.sleep(0.01)

    await asyncio.wait_for(wait(), patience)


async def drive(ws, velocity, seconds, start=0, mode=Mode.WALK):
    for k in range(round(seconds / SEND_PERIOD)):
        await ws.send_bytes(encode((start + k) % 65536, velocity, mode))
        await asyncio.sleep(SEND_PERIOD)
    return start + round(seconds / SEND_PERIOD)


def run(coroutine_function):
    """Run an async test body (no pytest plugin needed)."""
    return lambda *args, **kwargs: asyncio.run(coroutine_function(*args, **kwargs))


@run
async def test_page_and_assets_are_served():
    async with serve() as (server, http):
        for path, kind in [("/", "text/html"), ("/app.js", "text/javascript"),
                           ("/style.css", "text/css")]:
            async with http.get(f"http://127.0.0.1:{server.port}{path}") as response:
                assert response.status == 200 and response.content_type == kind
                assert len(await response.read()) > 500
        async with http.get(f"http://127.0.0.1:{server.port}/secret.py") as response:
            assert response.status == 404


@run
async def test_controlling_client_walks_the_robot_and_losing_it_stops_it():
    async with serve() as (server, http):
        ws = await http.ws_connect(ws_url(server))
        hello = await receive(ws, "hello")
        assert hello["role"] == "control" and hello["robot"]["n_legs"] == ROBOT.n_legs
        await drive(ws, (0.1, 0.0, 0.0), 1.5)
        state = await receive(ws, "state", lambda m: m["counts"]["accepted"] >= 25)
        assert state["body"][0] > 0.03 and abs(state["body"][1]) < 0.005
        assert state["mode"] == "walk" and state["rate_hz"] >= 10 and state["controlled"]
        assert np.asarray(state["legs"]).shape == (ROBOT.n_legs, 4, 2)
        await ws.close()  # the phone goes away mid-walk
        await until(lambda: server.controller.timed_out and not server.latest.velocity.any())
        x = server.latest.body[0]
        await until(lambda: server.latest.contact.all())
        await asyncio.sleep(0.3)
        assert server.latest.body[0] == x and server.latest.contact.all()


@run
async def test_the_phone_drives_a_crawl_on_the_legs_left():
    crawler = ROBOT.for_disabled_legs((0,))
    server = TeleopServer(crawler, port=0,
                          planner_options={"disabled_legs": (0,), "min_margin": 0.005})
    await server.start()
    try:
        async with aiohttp.ClientSession() as http:
            ws = await http.ws_connect(ws_url(server))
            await receive(ws, "hello")
            await drive(ws, (0.1, 0.0, 0.0), 1.5)
            state = await receive(ws, "state", lambda m: m["counts"]["accepted"] >= 25)
            assert state["body"][0] > 0.02
            await ws.close()
    finally:
        await server.close()
    planner = server.controller.planner
    assert planner.disabled_legs == (0,) and planner.min_margin == 0.005
    assert not server.latest.contact[0]


def record_ticks(controller):
    """Keep every state the server's control loop gets from ``controller``."""
    states = [controller.state]
    tick = controller.tick

    def recording_tick():
        states.append(tick())
        return states[-1]

    controller.tick = recording_tick
    return states


@run
async def test_sit_and_stand_over_the_websocket():
    async with serve() as (server, http):
        states = record_ticks(server.controller)
        ws = await http.ws_connect(ws_url(server))
        await receive(ws, "hello")
        seq = await drive(ws, (0.1, 0.0, 0.4), 1.0)
        await ws.send_bytes(encode(seq, mode=Mode.SIT))
        seq = await drive(ws, (0.1, 0.0, 0.0), 0.5, start=seq + 1)  # ignored: sitting down
        sat = await receive(ws, "state", lambda m: m["posture"] == "sitting", SEQUENCE_PATIENCE)
        assert sat["body"][2] == 0.0 and sat["margin"] is None and not any(sat["contact"])
        assert sat["latched"] and sat["counts"]["ignored_walks"] == 10
        place = np.array(sat["body"])
        sitting_since = len(states)
        seq = await drive(ws, (0.1, 0.0, 0.0), 0.3, start=seq)  # still ignored
        await asyncio.sleep(server.controller.command_timeout)  # the link goes quiet: still sat
        assert server.controller.posture == Posture.SITTING and server.latest.body[2] == 0.0
        assert all(s.body[2] == 0.0 for s in states[sitting_since:])

        await ws.send_bytes(encode(seq, mode=Mode.STAND))
        stood = await receive(ws, "state", lambda m: m["posture"] == "standing",
                              SEQUENCE_PATIENCE)
        assert stood["body"][2] == pytest.approx(ROBOT.stand_height, abs=POSITION_TOL)
        assert not stood["latched"] and all(stood["contact"])
        np.testing.assert_allclose(np.array(stood["body"])[[0, 1, 5]], place[[0, 1, 5]],
                                   rtol=0, atol=1e-5)
        walking_from = len(states) - 1
        await drive(ws, (0.1, 0.0, 0.0), 1.0, start=seq + 1)
        walked = np.array([s.body[:2] for s in states[walking_from:]])
        assert np.hypot(*np.diff(walked, axis=0).T).max() <= 0.1 * server.dt + POSITION_TOL
        heading = np.array([np.cos(place[5]), np.sin(place[5])])
        assert (walked[-1] - place[:2]) @ heading > 0.03
        assert min(s.body[2] for s in states) == 0.0
        assert_servos_can_follow(states, ROBOT, server.dt)
        assert_feet_follow_the_angles(states, ROBOT)
        await ws.close()


@run
async def test_second_client_watches_then_takes_over():
    async with serve() as (server, http):
        first = await http.ws_connect(ws_url(server))
        second = await http.ws_connect(ws_url(server))
        assert (await receive(first, "hello"))["role"] == "control"
        assert (await receive(second, "hello"))["role"] == "watch"
        await drive(second, (0.1, 0.0, 0.0), 0.5)
        assert server.drops["from_watcher"] == 10 and server.decoder.counts.accepted == 0
        await second.send_json({"type": "claim"})
        assert (await receive(second, "role"))["granted"] is False
        await first.close()
        await receive(second, "state", lambda m: not m["controlled"])
        await second.send_json({"type": "claim"})
        reply = await receive(second, "role")
        assert reply["granted"] and reply["role"] == "control"
        await drive(second, (0.0, 0.0, 0.5), 1.0, start=40000)  # any seq starts its session
        assert server.latest.body[5] > 0.1 and server.decoder.counts.accepted >= 15
        await second.close()


@run
async def test_clients_beyond_max_watchers_are_refused():
    async with serve(max_watchers=1) as (server, http):
        kept = [await http.ws_connect(ws_url(server)) for _ in range(2)]
        extra = await http.ws_connect(ws_url(server))
        assert (await receive(extra, "refused"))["reason"] == "too many clients"
        assert (await extra.receive()).type == aiohttp.WSMsgType.CLOSE
        assert extra.close_code == 1013 and server.drops["refused"] == 1
        for ws in kept:
            await ws.close()


@run
async def test_bad_messages_are_dropped_and_counted():
    async with serve() as (server, http):
        ws = await http.ws_connect(ws_url(server))
        frame = encode(0, (0.1, 0.0, 0.0))
        for message in [b"\xa5\x5a\x0f", frame + b"\x00", frame[:-1] + bytes([frame[-1] ^ 1]),
                        bytes(20), encode(0) * 3]:
            await ws.send_bytes(message)
        for text in ["hello", '{"type": "drive"}', "[1, 2]"]:
            await ws.send_str(text)
        await ws.send_bytes(encode(1, (0.1, 0.0, 0.0)))

        state = await receive(ws, "state", lambda m: m["counts"]["accepted"] == 1)
        counts = state["counts"]
        assert (counts["truncated"], counts["oversized"], counts["bad_crc"],
                counts["malformed"], counts["malformed_text"]) == (1, 2, 1, 1, 3)
        await ws.send_bytes(bytes(teleop.MAX_MESSAGE_BYTES + 1))
        while (await ws.receive()).type == aiohttp.WSMsgType.TEXT:
            pass  # states sent before the server read the big message
        assert ws.close_code == aiohttp.WSCloseCode.MESSAGE_TOO_BIG
        await until(lambda: server.drops["too_big"] == 1)
        await until(lambda: not server.latest.velocity.any())


def test_binding_off_loopback_needs_a_token():
    with pytest.raises(ValueError, match=r"binding to '0.0.0.0' \(not loopback\) needs a token"):
        TeleopServer(ROBOT, host="0.0.0.0")


@pytest.mark.parametrize(("option", "bad"), [("state_hz", True), ("max_watchers", True),
                                             ("state_hz", 0.0), ("max_watchers", -1)])
def test_server_options_are_checked(option, bad):
    with pytest.raises(ValueError, match=rf"^{option} must be .* got {bad!r}$"):
        TeleopServer(ROBOT, **{option: bad})


@run
async def test_token_and_origin_are_checked():
    async with serve(token="s3cret-token") as (server, http):
        assert server.url.endswith("/?token=s3cret-token")
        for url, headers in [(ws_url(server), {}), (ws_url(server, "wrong"), {}),
                             (ws_url(server, "s3cret-token"), {"Origin": "http://evil.example"})]:
            with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                await http.ws_connect(url, headers=headers)
            assert refused.value.status == 403
        origin = f"http://127.0.0.1:{server.port}"
        ws = await http.ws_connect(ws_url(server, "s3cret-token"), headers={"Origin": origin})
        assert (await receive(ws, "hello"))["role"] == "control"
        assert server.drops["refused"] == 3
        await ws.close()


@run
async def test_servo_pulses_are_forwarded_to_a_serial_port():
    pytest.importorskip("serial")
    port = teleop.open_serial("loop://", 115200, 0.02)
    async with serve(serial=port) as (server, _):
        await until(lambda: server.ticks >= 10)
        ticks = server.ticks
        data = port.read(4096)
    frames = [PULSE_SYNC + chunk for chunk in data.split(PULSE_SYNC)[1:]]
    assert abs(len(frames) - ticks) <= 1
    decoded = [decode_pulse_frame(f) for f in frames]
    assert [seq for seq, _ in decoded] == list(range(len(frames)))
    standing = np.rint(ServoMap(ROBOT).channel_pulses_us(server.latest.angles))
    np.testing.assert_array_equal(decoded[-1][1], standing)


def test_cli_parser_and_serial_rate_check():
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--robot")
    parser = argparse.ArgumentParser()
    teleop_cli.add_parser(parser.add_subparsers(dest="command"), common)
    args = parser.parse_args(["teleop", "--serial", "loop://", "--baud", "9600"])
    assert (args.host, args.port, args.dt, args.run) == ("127.0.0.1", 8765, 0.02,
                                                          teleop_cli.cmd_teleop)
    assert parser.parse_args(["teleop", "--disabled-legs", "2"]).disabled_legs == [2]
    from pentapod_kin.cli import CliError

    with pytest.raises(CliError, match=r"--baud 9600 cannot carry a 37-byte pulse frame"):
        args.run(args, ROBOT)
    for bad in (["--port", "70000"], ["--baud", "0"], ["--max-watchers", "-1"], ["--port", "x"]):
        with pytest.raises(SystemExit):
            parser.parse_args(["teleop", *bad])


def test_missing_aiohttp_is_reported(monkeypatch):
    monkeypatch.setattr(teleop, "web", None)
    with pytest.raises(ImportError, match=r"needs aiohttp: python -m pip install"):
        TeleopServer(ROBOT)
