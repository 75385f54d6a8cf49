"""Teleoperation from a phone: a web joystick, the planner in the loop, a live view.

:class:`TeleopServer` (the ``pentapod-kin teleop`` command, in
:mod:`pentapod_kin.cli.teleop`) serves a single page (``teleop_static/``: plain
JavaScript, no build step) with a touch joystick for translation, a rotation
bar, stand/sit/stop buttons, height and tilt sliders (pose frames,
:mod:`pentapod_kin.remote.pose_frame`) and a live top-down view of the robot. While it is
touched the page sends command frames (:func:`pentapod_kin.remote.encode`, one
frame per binary WebSocket message) at 20 Hz; the server decodes them, runs a
:class:`~pentapod_kin.remote.Controller` around the gait planner every ``dt``
and streams the state back as JSON. The robot is simulated; a serial port
(:func:`~pentapod_kin.teleop_link.open_serial`, ``--serial PORT``, needs
pyserial) also forwards each tick's servo pulse widths to a microcontroller in
the pulse frame of :func:`pentapod_kin.remote.encode_pulse_frame`.

Safety (the request checks are :mod:`pentapod_kin.teleop_security`'s):

- the server binds 127.0.0.1 unless another host is given, and then a token is
  required (one may be required on loopback too): the page must present it
  (``?token=`` in its address, passed on to the WebSocket); every request's
  ``Host`` must name this server (DNS rebinding fails) and a browser's
  ``Origin`` the same host; the page cannot be framed;
- one client controls at a time; the others watch (and may take control once
  it is free), beyond ``max_watchers`` they are refused; a controller that
  sends no frame for ``idle_control_s`` (:data:`CONTROL_IDLE_S`) while
  another client waits loses control to it; a client that does not answer
  the server's pings within ``client_timeout_s`` (:data:`CLIENT_TIMEOUT_S`)
  is disconnected (pongs it sends unasked do not count);
- frames from watchers, malformed text, malformed or oversized binary
  messages are dropped and counted; a message over ``MAX_MESSAGE_BYTES``
  closes that connection;
- when the page closes or the link drops, no fresh commands arrive and the
  planner's watchdog stops the robot after its ``command_timeout``; an
  exception in a control tick is logged once, the frames are refused from
  then on (so the watchdog stops the robot) and every client gets a
  ``{"type": "fault"}`` message.

Sit really sits: the controller stops the walk, steps the feet in, plays the
planner's sit-down down to the body resting on the ground, and stand plays the
stand-up (see :class:`~pentapod_kin.remote.Controller`); the state stream shows
it as ``posture``.

The hello and the state stream the clients get are :mod:`pentapod_kin.teleop_messages`'s;
the serial link is :mod:`pentapod_kin.teleop_link`'s.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import time
from collections.abc import Iterable, Mapping
from importlib import resources
from typing import Any

from ._arrays import check_robot
from ._jsonfile import parse_json
from ._scalars import integer, positive, real
from .gait import Planner
from .limits import (
    CLIENT_TIMEOUT_S,
    CONTROL_IDLE_S,
    HTTP_TIMEOUT_S,
    MAX_MESSAGE_BYTES,
    MAX_TELEOP_DT,
    MIN_TELEOP_DT,
    TELEOP_DT_HEADROOM,
)
from .remote import POSE_SYNC, Controller, Decoder, PoseDecoder
from .robot import Robot
from .servo import ServoMap
from .teleop_clients import Client, Clients
from .teleop_link import PulseLink, open_serial
from .teleop_messages import hello_message, state_message
from .teleop_security import ConnectionGate, HostPolicy, RequestGuard, RequestLog

try:
    from aiohttp import WSMsgType, web
except ImportError:  # the teleop extra is not installed; the CLI still lists the command
    web = None  # type: ignore[assignment]  # checked before use: TeleopServer refuses to start

__all__ = [
    "CLIENT_TIMEOUT_S",
    "CONTROL_IDLE_S",
    "DEFAULT_PORT",
    "LOOPBACK_HOSTS",
    "MAX_MESSAGE_BYTES",
    "TeleopServer",
    "open_serial",
]

DEFAULT_PORT = 8765

#: Hosts that only this machine can reach: no token needed.
LOOPBACK_HOSTS = frozenset({"127.0.0.1", "::1", "localhost"})

_log = logging.getLogger(__name__)

_STATIC_FILES = {
    "/": ("index.html", "text/html"),
    "/app.js": ("app.js", "text/javascript"),
    "/style.css": ("style.css", "text/css"),
}

#: A walk long enough to lift and swing legs: every planner kernel runs once.
_WARM_UP_TICKS = 100
_WARM_UP_COMMAND = (0.1, 0.05, 0.3)


class TeleopServer:
    """HTTP + WebSocket server that runs the planner for a phone joystick.

    Parameters
    ----------
    robot : Robot
    dt : float, default 0.02
        Control period, seconds: the planner steps once per ``dt``, in
        ``[MIN_TELEOP_DT, MAX_TELEOP_DT]`` (:mod:`pentapod_kin.limits`) and at
        least ``TELEOP_DT_HEADROOM`` planner ticks long on this machine
        (timed at :meth:`start`).
    host : str, default "127.0.0.1"
        Address to bind. Anything but loopback needs ``token``.
    port : int, default DEFAULT_PORT
        TCP port; 0 picks a free one (see :attr:`port` after :meth:`start`).
    token : str, optional
        Secret that a client must give as ``?token=``; required off loopback,
        required on loopback too when given.
    allowed_hosts : iterable of str, default ()
        Host names, besides this server's own addresses, that a request's
        ``Host`` may name (:class:`~pentapod_kin.teleop_security.HostPolicy`).
    planner : object, optional
        The planner to drive (default ``gait.Planner(robot, dt)``); its ``dt``
        wins over ``dt``.
    max_speed, max_turn_rate : float, optional
        Passed to :class:`~pentapod_kin.remote.Controller`.
    command_timeout : float, default 0.25
        Watchdog timeout of the default planner, seconds (a given
        ``planner`` keeps its own).
    planner_options : mapping, optional
        More keyword arguments of the default planner (e.g.
        ``disabled_legs``, ``terrain``, ``min_margin``).
    max_watchers : int, default 4
        Clients allowed to watch beside the controlling one.
    state_hz : float, default 25
        Rate of the state stream to each client.
    serial : object, optional
        An open port (``write(bytes)``, e.g. from
        :func:`~pentapod_kin.teleop_link.open_serial`); each tick's pulse
        widths go to it as a pulse frame (:class:`~pentapod_kin.teleop_link.PulseLink`).
    servo_map : ServoMap, optional
        Calibration of the servos for ``serial`` (default ``ServoMap(robot)``).
    idle_control_s : float, default CONTROL_IDLE_S
    client_timeout_s : float, default CLIENT_TIMEOUT_S
    http_timeout_s : float, default HTTP_TIMEOUT_S
        The session timeouts described in the module (tests shorten them).

    Raises
    ------
    ImportError
        If aiohttp (the ``teleop`` extra) is not installed.
    ValueError
        If ``host`` is not loopback and no token is given, or an option is bad.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        dt: float = 0.02,
        host: str = "127.0.0.1",
        port: int = DEFAULT_PORT,
        token: str | None = None,
        planner: Any = None,
        max_speed: float = 0.2,
        max_turn_rate: float = 1.0,
        command_timeout: float = 0.25,
        planner_options: Mapping[str, Any] | None = None,
        max_watchers: int = 4,
        state_hz: float = 25.0,
        serial: Any = None,
        servo_map: Any = None,
        allowed_hosts: Iterable[str] = (),
        idle_control_s: float = CONTROL_IDLE_S,
        client_timeout_s: float = CLIENT_TIMEOUT_S,
        http_timeout_s: float = HTTP_TIMEOUT_S,
    ) -> None:
        if web is None:
            raise ImportError("pentapod-kin teleop needs aiohttp: "
                              "python -m pip install 'pentapod-kin[teleop]'")
        self.robot = check_robot(robot)
        if host not in LOOPBACK_HOSTS and not token:
            raise ValueError(f"binding to {host!r} (not loopback) needs a token")
        state_hz = positive(state_hz, "state_hz")
        max_watchers = integer(max_watchers, "max_watchers", low=0)
        self._http_timeout_s = positive(http_timeout_s, "http_timeout_s")
        self._warm_up = planner is None
        self._planner_options = {"command_timeout": command_timeout, **(planner_options or {})}
        if planner is None:
            dt = real(dt, "dt", low=MIN_TELEOP_DT, high=MAX_TELEOP_DT)
            planner = Planner(robot, dt, **self._planner_options)
        self.controller = Controller(planner, max_speed=max_speed, max_turn_rate=max_turn_rate)
        self.dt = self.controller.dt
        self.host = host
        self.port = port
        self.token = token
        self.decoder = Decoder()
        #: Decoder of the pose frames (the height and tilt sliders).
        self.pose_decoder = PoseDecoder()
        self.serial = serial
        #: Dropped messages by kind, beside the decoder's frame counts.
        self.drops = {"from_watcher": 0, "malformed_text": 0, "too_big": 0, "refused": 0,
                      "serial_errors": 0, "bad_host": 0, "bad_request": 0, "idle_control": 0,
                      "unresponsive": 0, "faults": 0}
        self.link = None if serial is None else PulseLink(
            serial, ServoMap(robot) if servo_map is None else servo_map, self.drops)
        #: Why the control loop stopped trusting its ticks, once one raised; None until then.
        self.fault: str | None = None
        #: The newest state, world frame (replaced whole each tick, safe to read).
        self.latest = self.controller.state
        self.ticks = 0
        self._publish_every = max(1, round(1.0 / (state_hz * self.dt)))
        #: The connected clients and their roles (:mod:`pentapod_kin.teleop_clients`).
        self.clients = Clients(max_watchers, positive(idle_control_s, "idle_control_s"),
                               positive(client_timeout_s, "client_timeout_s"), self.drops,
                               self._new_sender)  # a new sender numbers afresh
        self._runner: Any = None
        self._listener: Any = None
        self.gate: ConnectionGate | None = None
        self._tasks: list[asyncio.Task] = []
        #: The request checks (Host, Origin, token, headers), counting refusals in ``drops``.
        self.guard = RequestGuard(HostPolicy(host, allowed_hosts), token, self.drops)
        self.app = web.Application(middlewares=[self.guard.middleware])
        self.app.on_response_prepare.append(self.guard.add_headers)
        self.app.router.add_get("/ws", self._websocket)
        for route in _STATIC_FILES:
            self.app.router.add_get(route, self._static)

    # ------------------------------------------------------------ lifecycle

    @property
    def url(self) -> str:
        """Address of the page, with the token when one is needed."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        query = f"?token={self.token}" if self.token else ""
        return f"http://{host}:{self.port}/{query}"

    async def start(self) -> str:
        """Bind, start the control loop and return :attr:`url`.

        Raises
        ------
        ValueError
            If this machine's planner ticks take more than ``dt /
            TELEOP_DT_HEADROOM``: the loop could not keep up.
        OSError
            If the address cannot be bound.
        """
        if self._warm_up:  # compile the planner's kernels now, not while a phone waits
            spare = type(self.controller.planner)(self.robot, self.dt, **self._planner_options)
            spare.step(_WARM_UP_COMMAND)
            began = time.perf_counter()
            for _ in range(_WARM_UP_TICKS):
                spare.step(_WARM_UP_COMMAND)
            tick = (time.perf_counter() - began) / _WARM_UP_TICKS
            if TELEOP_DT_HEADROOM * tick > self.dt:
                raise ValueError(f"dt must be at least {TELEOP_DT_HEADROOM * tick:.3g} s on this "
                                 f"machine ({TELEOP_DT_HEADROOM:g} planner ticks of "
                                 f"{tick * 1e3:.2f} ms), got {self.dt:g}")
        self._runner = web.AppRunner(self.app, handle_signals=False, shutdown_timeout=1.0,
                                     keepalive_timeout=self._http_timeout_s,
                                     max_line_size=4096, max_field_size=4096,
                                     logger=RequestLog(self.drops))
        await self._runner.setup()
        self.gate = ConnectionGate(self._runner.server, timeout_s=self._http_timeout_s)
        loop = asyncio.get_running_loop()
        self._listener = await loop.create_server(self.gate, self.host, self.port,
                                                  reuse_address=True)
        self.port = self.guard.port = self._listener.sockets[0].getsockname()[1]
        self._tasks = [asyncio.create_task(self._control_loop()),
                       asyncio.create_task(self.clients.supervise())]
        return self.url

    async def close(self) -> None:
        """Stop the control loop, close every connection and unbind."""
        for task in self._tasks:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task
        if self._listener is not None:
            self._listener.close()
        self.clients.abort_all()
        if self._runner is not None:
            await self._runner.cleanup()

    # ------------------------------------------------------------ control loop

    async def _control_loop(self) -> None:
        loop = asyncio.get_running_loop()
        deadline = loop.time()
        while True:
            deadline += self.dt
            delay = deadline - loop.time()
            if delay > 0:
                await asyncio.sleep(delay)
            elif delay < -10 * self.dt:  # the machine stalled: resume, do not burst
                deadline = loop.time()
            try:
                state = self.controller.tick()
            except Exception as exc:  # noqa: BLE001  supervised: a bad tick must not freeze us
                self._on_fault(exc)
                continue
            self.latest = state
            self.ticks += 1
            if self.link is not None:
                self.link.send(state.angles)
            if self.ticks % self._publish_every == 0 and self.clients.all:
                self._publish(state)

    def _on_fault(self, exc: Exception) -> None:
        """Log a failed tick once, refuse frames from now on, tell every client."""
        self.drops["faults"] += 1
        if self.fault is not None:
            return
        self.fault = f"{type(exc).__name__}: {exc}"[:200]
        _log.error("teleop: a control tick failed; frames are refused from now on and the "
                   "watchdog stops the robot", exc_info=exc)
        self.clients.post_all(json.dumps({"type": "fault", "reason": self.fault}))

    def state_message(self, state: Any) -> dict[str, Any]:
        """Build the JSON-ready state stream message for a planner state."""
        return state_message(self.robot, state, self.controller,
                             (self.decoder, self.pose_decoder), self.clients, self.drops,
                             self.fault)

    def _publish(self, state: Any) -> None:
        self.clients.post_all(json.dumps(self.state_message(state), allow_nan=False))

    # ------------------------------------------------------------ HTTP

    async def _static(self, request: Any) -> Any:
        name, content_type = _STATIC_FILES[request.path]
        body = resources.files(__package__).joinpath("teleop_static").joinpath(name).read_bytes()
        return web.Response(body=body, content_type=content_type,
                            headers={"Cache-Control": "no-store"})

    async def _websocket(self, request: Any) -> Any:
        refusal = self.guard.websocket_refusal(request)
        if refusal is not None:
            self.drops["refused"] += 1
            raise web.HTTPForbidden(text=f"refused: {refusal}")
        # aiohttp closes a message of max_msg_size bytes: one more lets MAX_MESSAGE_BYTES in
        ws = web.WebSocketResponse(max_msg_size=MAX_MESSAGE_BYTES + 1, autoping=False)
        await ws.prepare(request)
        if self.gate is not None:  # set by start(), before any request
            self.gate.upgraded(request.transport)
        client = self.clients.join(ws, request.transport)
        if client is None:
            await ws.send_json({"type": "refused", "reason": "too many clients"})
            await ws.close(code=1013, message=b"too many clients")
            return ws
        await ws.send_json(hello_message(self.robot, self.controller, client.role, self.dt))
        self.clients.start(client)
        try:
            async for message in ws:
                await self._on_message(client, message)
        finally:
            self.clients.leave(client)
        return ws

    async def _on_message(self, client: Client, message: Any) -> None:
        if message.type == WSMsgType.BINARY:
            client.last_frame = time.monotonic()
            self._on_frame(client, message.data)
        elif message.type == WSMsgType.TEXT:
            await self._on_text(client, message.data)
        elif message.type == WSMsgType.PING:
            with contextlib.suppress(ConnectionError, RuntimeError):  # a closing link
                await client.ws.pong(message.data)
        elif message.type == WSMsgType.PONG:
            client.on_pong(message.data)  # only the answer to our ping keeps a client
        elif message.type == WSMsgType.ERROR:
            self.drops["too_big"] += 1

    def _new_sender(self) -> None:
        """Let both decoders take the frames of a new controlling client, numbered afresh."""
        self.decoder.new_session()
        self.pose_decoder.new_session()

    def _on_frame(self, client: Client, data: bytes) -> None:
        if client is not self.clients.controlling:
            self.drops["from_watcher"] += 1
            return
        if self.fault is not None:  # no commands after a fault: the watchdog stops the robot
            self.drops["faults"] += 1
            return
        if data[:2] == POSE_SYNC:
            pose = self.pose_decoder.feed_frame(data)
            if pose is not None:
                self.controller.submit_pose(pose)
            return
        command = self.decoder.feed_frame(data)
        if command is not None:
            self.controller.submit(command)

    async def _on_text(self, client: Client, text: str) -> None:
        try:
            request = parse_json(text)  # depth-checked: no recursion on "[[[[..."
        except ValueError:
            request = None
        if not isinstance(request, dict) or request.get("type") != "claim":
            self.drops["malformed_text"] += 1
            return
        granted = self.clients.controlling is None
        if granted:
            self.clients.take_control(client)
        await client.ws.send_json({"type": "role", "role": client.role, "granted": granted})

