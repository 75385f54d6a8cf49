"""The teleop server's clients: roles, liveness pings, idle hand-over, the state fan-out.

One client controls at a time and up to ``max_watchers`` watch. Two rules keep
a slot from being held by a client that does nothing:

- every client is pinged every third of ``client_timeout_s`` with a fresh
  random payload; one that has not answered the latest pings for
  ``client_timeout_s`` (:data:`CLIENT_TIMEOUT_S`) is disconnected. A pong sent
  unasked, or one that answers no ping of ours, does not count, so a client
  that never reads cannot keep its slot;
- a controller that sends no frame for ``idle_control_s``
  (:data:`CONTROL_IDLE_S`) while another client waits loses control to the
  client that has waited longest, and both are told (``{"type": "role"}``).
"""

from __future__ import annotations

import asyncio
import contextlib
import secrets
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from .limits import CLIENT_TIMEOUT_S, CONTROL_IDLE_S

__all__ = ["CLIENT_TIMEOUT_S", "CONTROL_IDLE_S", "Client", "Clients"]


@dataclass
class Client:
    """One WebSocket client: its role, its sending and pinging tasks, its times.

    The times are ``time.monotonic()`` seconds: when it joined, when it last
    answered a ping of ours, when it last sent a frame.
    """

    ws: Any
    role: str
    transport: Any = None
    wake: asyncio.Event = field(default_factory=asyncio.Event)
    message: str | None = None
    tasks: list[asyncio.Task] = field(default_factory=list)
    joined: float = field(default_factory=time.monotonic)
    alive: float = field(default_factory=time.monotonic)
    last_frame: float = field(default_factory=time.monotonic)
    ping: bytes = b""

    def post(self, message: str) -> None:
        """Make ``message`` the next one sent (an older unsent one is dropped)."""
        self.message = message
        self.wake.set()

    def on_pong(self, data: bytes) -> None:
        """Count a pong as alive only when it answers the latest ping."""
        if data == self.ping:
            self.alive = time.monotonic()


class Clients:
    """The connected clients of a teleop server.

    Parameters
    ----------
    max_watchers : int
        Clients allowed to watch beside the controlling one.
    idle_control_s, client_timeout_s : float
        See the module's description.
    drops : dict
        The server's drop counts: ``refused``, ``idle_control`` and
        ``unresponsive`` are counted here.
    new_controller : callable
        Called with no argument whenever a client takes control (the server
        restarts its frame decoder's session).
    """

    def __init__(self, max_watchers: int, idle_control_s: float, client_timeout_s: float,
                 drops: dict[str, int], new_controller: Callable[[], None]) -> None:
        self.max_watchers = max_watchers
        self.idle_control_s, self.client_timeout_s = idle_control_s, client_timeout_s
        self.drops, self._new_controller = drops, new_controller
        #: Every client, in the order they joined.
        self.all: list[Client] = []
        #: The controlling client, or None.
        self.controlling: Client | None = None

    @property
    def watchers(self) -> int:
        """Clients watching now."""
        return sum(c.role == "watch" for c in self.all)

    def join(self, ws: Any, transport: Any) -> Client | None:
        """Admit a new client (control if free, else watch), or None: too many clients."""
        if self.controlling is None:
            role = "control"
        elif self.watchers < self.max_watchers:
            role = "watch"
        else:
            self.drops["refused"] += 1
            return None
        client = Client(ws, role, transport)
        self.all.append(client)
        if role == "control":
            self.take_control(client)
        return client

    def start(self, client: Client) -> None:
        """Start sending ``client`` its messages and pinging it."""
        client.tasks = [asyncio.create_task(self._send(client)),
                        asyncio.create_task(self._ping(client))]

    def leave(self, client: Client) -> None:
        """Forget ``client``; a controller leaving leaves the robot to the watchdog."""
        if client in self.all:
            self.all.remove(client)
        if self.controlling is client:
            self.controlling = None  # no fresh commands now: the watchdog stops the robot
        for task in client.tasks:
            task.cancel()

    def take_control(self, client: Client) -> None:
        """Give control to ``client``."""
        client.role = "control"
        self.controlling = client
        self._new_controller()

    def post_all(self, message: str) -> None:
        """Send ``message`` to every client next."""
        for client in self.all:
            client.post(message)

    def abort_all(self) -> None:
        """Drop every connection at once (the server is closing)."""
        for client in list(self.all):
            client.transport.abort()

    async def supervise(self) -> None:
        """Disconnect clients that answer no ping; hand an idle control to a waiting client."""
        while True:
            await asyncio.sleep(min(self.client_timeout_s, self.idle_control_s) / 4)
            now = time.monotonic()
            for client in list(self.all):
                if now - client.alive > self.client_timeout_s:
                    self.drops["unresponsive"] += 1
                    self.leave(client)
                    client.transport.abort()
            await self._hand_over_idle_control(now)

    async def _hand_over_idle_control(self, now: float) -> None:
        controller = self.controlling
        waiting = [c for c in self.all if c.role == "watch"]
        if controller is None or not waiting or (
                now - max(controller.last_frame, controller.joined) <= self.idle_control_s):
            return
        self.drops["idle_control"] += 1
        controller.role = "watch"
        successor = min(waiting, key=lambda c: c.joined)
        self.take_control(successor)
        for client, granted in ((controller, False), (successor, True)):
            with contextlib.suppress(ConnectionError, RuntimeError):
                await client.ws.send_json({"type": "role", "role": client.role,
                                           "granted": granted})

    async def _ping(self, client: Client) -> None:
        with contextlib.suppress(ConnectionError, RuntimeError):
            while not client.ws.closed:
                client.ping = secrets.token_bytes(8)
                await client.ws.ping(client.ping)
                await asyncio.sleep(self.client_timeout_s / 3)

    async def _send(self, client: Client) -> None:
        with contextlib.suppress(ConnectionError, RuntimeError):
            while not client.ws.closed:
                await client.wake.wait()
                client.wake.clear()
                await client.ws.send_str(client.message)
