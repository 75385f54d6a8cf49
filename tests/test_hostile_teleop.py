"""The teleop server against a hostile network, over real sockets on loopback only.

Forged ``Host`` and ``Origin`` (DNS rebinding), framing, malformed headers,
tokens and messages, idle and pong-only clients, many connections: each is
refused or dropped as documented, a well-behaved client is served throughout,
and nothing is logged as a traceback. Every load loop is bounded in count and
time; the session timeouts are shortened so that the file runs in seconds.
"""

import asyncio
import contextlib
import functools
import logging

import pytest

aiohttp = pytest.importorskip("aiohttp")

import pentapod_kin as pk  # noqa: E402
from pentapod_kin import teleop  # noqa: E402
from pentapod_kin.remote import encode  # noqa: E402
from pentapod_kin.teleop import TeleopServer  # noqa: E402
from pentapod_kin.teleop_security import (  # noqa: E402
    MAX_CONNECTIONS_PER_ADDRESS,
    HostPolicy,
    origin_refusal,
    split_host,
    token_matches,
)

ROBOT = pk.Robot()
PATIENCE = 5.0
#: Shortened session timeouts, seconds (the defaults are 30, 10 and 10).
FAST = {"idle_control_s": 0.6, "client_timeout_s": 0.9, "http_timeout_s": 1.0}
_HANDSHAKE = ("Upgrade: websocket\r\nConnection: Upgrade\r\n"
              "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n")


@pytest.fixture(autouse=True)
def no_traceback_logged(caplog):
    """Fail a test that made the server log a traceback (or anything at ERROR)."""
    caplog.set_level(logging.WARNING)
    yield caplog
    records = [r for stage in ("setup", "call", "teardown") for r in caplog.get_records(stage)]
    bad = [r for r in records
           if (r.exc_info or r.levelno >= logging.ERROR) and not getattr(r, "expected", False)]
    assert not bad, [r.getMessage() for r in bad]


@contextlib.asynccontextmanager
async def serve(**options):
    server = TeleopServer(ROBOT, port=0, **{**FAST, **options})
    await server.start()
    try:
        async with aiohttp.ClientSession() as http:
            yield server, http
    finally:
        await server.close()


def run(coroutine_function):
    """Run an async test body (no pytest plugin needed), at most 20 s."""
    @functools.wraps(coroutine_function)
    def test(*args, **kwargs):
        asyncio.run(asyncio.wait_for(coroutine_function(*args, **kwargs), 20.0))

    return test


async def raw(server, head, source="127.0.0.1", body=b"", patience=3.0):
    """Send raw request bytes from ``source``; the status line of the answer (b"" if none)."""
    reader, writer = await asyncio.open_connection("127.0.0.1", server.port,
                                                   local_addr=(source, 0))
    try:
        writer.write(head if isinstance(head, bytes) else head.encode("latin-1"))
        writer.write(body)
        await writer.drain()
        return await asyncio.wait_for(reader.readline(), patience)
    except (ConnectionError, asyncio.IncompleteReadError):
        return b""
    finally:
        writer.close()


def status(line):
    return int(line.split()[1]) if line.startswith(b"HTTP/") else None


class Peer:
    """A well-behaved WebSocket client: it reads all the time (so it answers pings)."""

    def __init__(self, ws):
        self.ws, self.messages = ws, asyncio.Queue()
        self.reader = asyncio.create_task(self._read())
        self.send_bytes, self.send_str = ws.send_bytes, ws.send_str

    async def _read(self):
        with contextlib.suppress(aiohttp.ClientConnectionResetError, ConnectionError):
            async for message in self.ws:  # receive() answers the server's pings
                if message.type == aiohttp.WSMsgType.TEXT:
                    self.messages.put_nowait(message.json())
        self.messages.put_nowait(None)

    @property
    def closed(self):
        return self.ws.closed

    async def close(self):
        await self.ws.close()
        self.reader.cancel()


async def well_behaved(server, http):
    """A good client: the page loads and a WebSocket says hello."""
    async with http.get(f"http://127.0.0.1:{server.port}/") as response:
        assert response.status == 200
    peer = Peer(await http.ws_connect(f"ws://127.0.0.1:{server.port}/ws"))
    assert (await next_of(peer, "hello"))["type"] == "hello"
    return peer


async def next_of(peer, kind, patience=PATIENCE):
    """The next message of type ``kind`` that ``peer`` reads; None once it is closed."""
    async def wait():
        while True:
            data = await peer.messages.get()
            if data is None:
                peer.messages.put_nowait(None)
                return None
            if data["type"] == kind:
                return data

    return await asyncio.wait_for(wait(), patience)


@run
async def test_dns_rebinding_and_forged_hosts_are_refused():
    async with serve() as (server, http):
        port = server.port
        evil = f"evil.example:{port}"
        rebinding = (f"GET /ws HTTP/1.1\r\nHost: {evil}\r\nOrigin: http://{evil}\r\n"
                     f"{_HANDSHAKE}\r\n")
        assert status(await raw(server, rebinding)) == 403
        for host in [evil, f"127.0.0.1:{port + 1}", "127.0.0.1", "", "a b", "é.example",
                     f"[::1:{port}", f"localhost:{port}x", f"user@127.0.0.1:{port}"]:
            request = f"GET / HTTP/1.1\r\nHost: {host}\r\n\r\n".encode()
            assert status(await raw(server, request)) in (400, 403), host
        assert status(await raw(server, b"GET / HTTP/1.0\r\n\r\n")) == 403  # no Host at all
        for host in [f"127.0.0.1:{port}", f"localhost:{port}", f"LOCALHOST:{port}",
                     f"[::1]:{port}", f"127.0.0.7:{port}"]:
            request = f"GET / HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"
            assert status(await raw(server, request)) == 200, host
        assert server.drops["bad_host"] >= 10
        ws = await well_behaved(server, http)
        await ws.close()


@run
async def test_allowed_host_and_a_token_on_loopback():
    async with serve(allowed_hosts=["robot.lan"], token="t0ken") as (server, http):
        port = server.port
        good = f"GET / HTTP/1.1\r\nHost: robot.lan:{port}\r\nConnection: close\r\n\r\n"
        assert status(await raw(server, good)) == 200
        no_token = f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n{_HANDSHAKE}\r\n"
        assert status(await raw(server, no_token)) == 403
        ws = Peer(await http.ws_connect(f"ws://127.0.0.1:{port}/ws?token=t0ken"))
        assert (await next_of(ws, "hello"))["role"] == "control"
        await ws.close()


def test_lan_host_policy_takes_the_machine_addresses_and_allowed_names():
    policy = HostPolicy("0.0.0.0", ["robot.lan"])
    assert policy.refusal("192.168.1.5:8765", 8765, "192.168.1.5") is None  # the address used
    assert policy.refusal("robot.lan:8765", 8765, "192.168.1.5") is None
    assert policy.refusal("10.0.0.9:8765", 8765, "192.168.1.5") is not None
    assert policy.refusal("evil.example:8765", 8765, "192.168.1.5") is not None
    assert HostPolicy("127.0.0.1").refusal("192.168.1.5:8765", 8765, "192.168.1.5") is not None
    with pytest.raises(ValueError, match="allowed host must be a host name"):
        HostPolicy("127.0.0.1", ["robot.lan:80"])


@pytest.mark.parametrize("value", ["", "http://[", "é", "[", "[::1", "a:99999", "a:-1", "a:1:2",
                                   "\x00", "x" * 300, None, 5])
def test_split_host_never_raises(value):
    assert split_host(value) is None


def test_origin_and_token_checks_survive_any_text():
    host = "127.0.0.1:8765"
    assert origin_refusal(None, host) is None
    assert origin_refusal("http://127.0.0.1:8765", host) is None
    for origin in ["http://[", "null", "file://", "http://evil.example:8765", "ws://127.0.0.1:8765",
                   "http://127.0.0.1:8766", "https://127.0.0.1:8766", "\udcff", "http://é"]:
        assert origin_refusal(origin, host) is not None, origin
    assert not token_matches("é", "secret") and not token_matches("\udcff", "secret")
    assert token_matches("secret", "secret")


@run
async def test_framing_headers_and_csp():
    async with serve() as (server, http):
        for path in ["/", "/app.js", "/style.css", "/missing"]:
            async with http.get(f"http://127.0.0.1:{server.port}{path}") as response:
                assert response.headers["X-Frame-Options"] == "DENY"
                csp = response.headers["Content-Security-Policy"]
                assert "frame-ancestors 'none'" in csp and "default-src 'none'" in csp
                assert f"ws://127.0.0.1:{server.port}" in csp


@run
async def test_malformed_origin_token_and_headers_get_a_4xx():
    async with serve(token="s3cret") as (server, http):
        port = server.port
        host = f"Host: 127.0.0.1:{port}\r\n"
        cases = [
            f"GET /ws?token=s3cret HTTP/1.1\r\n{host}Origin: http://[\r\n{_HANDSHAKE}\r\n",
            f"GET /ws?token=%C3%A9 HTTP/1.1\r\n{host}{_HANDSHAKE}\r\n",
            f"GET /ws?token=%FF%FE HTTP/1.1\r\n{host}{_HANDSHAKE}\r\n",
            f"GET /ws?token=s3cret HTTP/1.1\r\n{host}Origin: null\r\n{_HANDSHAKE}\r\n",
            f"GET / HTTP/1.1\r\n{host}X-Big: {'a' * 10_000}\r\n\r\n",
            f"GET /{'a' * 10_000} HTTP/1.1\r\n{host}\r\n",
            f"GET / HTTP/1.1\r\n{host}" + "".join(f"X-{i}: 1\r\n" for i in range(300)) + "\r\n",
            "GARBAGE\r\n\r\n",
        ]
        for request in cases:
            code = status(await raw(server, request))
            assert code is not None and 400 <= code < 500, (request[:60], code)
        host_bytes = f"GET / HTTP/1.1\r\nHost: \xc3\xa9:{port}\r\n\r\n".encode("latin-1")
        assert 400 <= status(await raw(server, host_bytes)) < 500
        assert server.drops["bad_request"] >= 3  # counted, not logged as tracebacks
        ws = Peer(await http.ws_connect(f"ws://127.0.0.1:{port}/ws?token=s3cret"))
        assert (await next_of(ws, "hello"))["type"] == "hello"
        await ws.close()


@run
async def test_malformed_and_oversized_messages():
    async with serve() as (server, http):
        ws = await well_behaved(server, http)
        await ws.send_str("[" * 1000)
        await ws.send_str('{"a":' * 200)
        await ws.send_str("x" * teleop.MAX_MESSAGE_BYTES)
        await ws.send_bytes(bytes(teleop.MAX_MESSAGE_BYTES))  # 1024 bytes: dropped, not closed
        await ws.send_bytes(encode(0, (0.05, 0.0, 0.0)))
        state = await asyncio.wait_for(_state_where(ws, lambda s: s["counts"]["accepted"] == 1),
                                       PATIENCE)
        assert state["counts"]["malformed_text"] == 3 and state["counts"]["oversized"] == 1
        await ws.send_bytes(bytes(teleop.MAX_MESSAGE_BYTES + 1))  # over 1024: closed
        await asyncio.wait_for(ws.reader, PATIENCE)
        await asyncio.wait_for(_until(lambda: server.drops["too_big"] == 1), PATIENCE)
        ws = await well_behaved(server, http)
        await ws.close()


async def _state_where(ws, predicate):
    while True:
        state = await next_of(ws, "state")
        if predicate(state):
            return state


@run
async def test_an_idle_controller_loses_control_to_a_waiting_client():
    async with serve() as (server, http):
        idle = await well_behaved(server, http)
        waiting = Peer(await http.ws_connect(f"ws://127.0.0.1:{server.port}/ws"))
        assert (await next_of(waiting, "hello"))["role"] == "watch"
        granted = await next_of(waiting, "role", patience=3.0)
        assert granted == {"type": "role", "role": "control", "granted": True}
        assert (await next_of(idle, "role"))["role"] == "watch"
        assert server.drops["idle_control"] == 1
        await idle.close()
        await waiting.close()


@run
async def test_pong_only_clients_lose_their_slot():
    async with serve(max_watchers=2) as (server, http):
        url = f"ws://127.0.0.1:{server.port}/ws"
        squatters = [await http.ws_connect(url, autoping=False) for _ in range(3)]

        async def pong_without_reading():
            for _ in range(30):  # bounded: 3 s
                for ws in squatters:
                    if not ws.closed:
                        with contextlib.suppress(ConnectionError, RuntimeError):
                            await ws.pong(b"unasked")
                await asyncio.sleep(0.1)

        pongs = asyncio.create_task(pong_without_reading())
        refused = Peer(await http.ws_connect(url))  # every slot is held
        assert (await next_of(refused, "refused")) is not None
        await asyncio.wait_for(_until(lambda: server.drops["unresponsive"] == 3), PATIENCE)
        pongs.cancel()
        good = await well_behaved(server, http)
        assert (await next_of(good, "state")) is not None  # it reads, answers pings, and stays
        await asyncio.sleep(1.5 * FAST["client_timeout_s"])
        assert not good.closed and (await next_of(good, "state")) is not None
        await good.close()


async def _until(condition):
    while not condition():
        await asyncio.sleep(0.02)


@run
async def test_many_and_slow_connections_are_bounded():
    async with serve() as (server, http):
        port = server.port
        held = []
        for _ in range(40):  # from one address: beyond the limit they are closed at once
            reader, writer = await asyncio.open_connection("127.0.0.1", port,
                                                           local_addr=("127.0.0.2", 0))
            writer.write(b"GET / HTTP/1.1\r\nHost: 127.0.0.1")  # and never finish
            held.append((reader, writer))
        for source in ("127.0.0.3", "127.0.0.4"):
            for _ in range(MAX_CONNECTIONS_PER_ADDRESS):
                held.append(await asyncio.open_connection("127.0.0.1", port,
                                                          local_addr=(source, 0)))
        await asyncio.wait_for(
            _until(lambda: server.gate.refused >= 40 - MAX_CONNECTIONS_PER_ADDRESS), PATIENCE)
        ws = await well_behaved(server, http)  # another address is served meanwhile
        await asyncio.wait_for(_until(lambda: server.gate.open_connections <= 2), PATIENCE)
        assert server.gate.timeouts >= 3 * MAX_CONNECTIONS_PER_ADDRESS
        assert not ws.closed and (await next_of(ws, "state")) is not None  # a WebSocket stays
        for _, writer in held:
            writer.close()
        await ws.close()


@run
async def test_a_failing_tick_is_reported_and_the_watchdog_stops_the_robot(caplog):
    async with serve() as (server, http):
        ws = await well_behaved(server, http)
        for k in range(10):
            await ws.send_bytes(encode(k, (0.1, 0.0, 0.0)))
            await asyncio.sleep(0.05)
        assert server.latest.velocity.any()
        tick, calls = server.controller.tick, []

        def failing_twice():
            calls.append(1)
            if len(calls) <= 2:
                raise RuntimeError("servo bus on fire")
            return tick()

        server.controller.tick = failing_twice
        fault = await next_of(ws, "fault")
        assert fault["reason"] == "RuntimeError: servo bus on fire"
        for k in range(10, 20):  # frames are refused now
            await ws.send_bytes(encode(k, (0.1, 0.0, 0.0)))
            await asyncio.sleep(0.02)
        await asyncio.wait_for(_until(lambda: not server.latest.velocity.any()), PATIENCE)
        assert server.drops["faults"] >= 2 + 10
        errors = [r for r in caplog.records if r.levelno >= logging.ERROR]
        assert len(errors) == 1 and "control tick failed" in errors[0].getMessage()
        errors[0].expected = True
        state = await next_of(ws, "state")
        assert state["fault"] == fault["reason"]
        await ws.close()
        ws = await well_behaved(server, http)  # still serving
        await ws.close()


def test_teleop_dt_bounds():
    for dt in (1e-9, 0.0, 1e9, float("nan")):
        with pytest.raises(ValueError, match=r"dt must be a finite number in \[0.002, 0.1\]"):
            TeleopServer(ROBOT, dt=dt)


def test_a_dt_this_machine_cannot_keep_up_with_is_refused(monkeypatch):
    monkeypatch.setattr(teleop, "TELEOP_DT_HEADROOM", 1e9)  # as if each tick took ages

    async def start():
        server = TeleopServer(ROBOT, port=0)
        with pytest.raises(ValueError, match=r"dt must be at least .* s on this machine"):
            await server.start()
        assert server.gate is None  # refused before binding

    asyncio.run(start())
