"""Request checks of the teleop server: Host, Origin, token, framing headers, connection limits.

The threat: a web page of any site, open in a browser on this machine or the
phone, must not reach the server (a cross-site WebSocket, or DNS rebinding:
a site's name re-pointed at 127.0.0.1 so that its page is "same origin"), and
a program on the network must not hold the server's connections or time.

- :class:`HostPolicy`: the ``Host`` header must name the server. On a loopback
  bind: a loopback address or ``localhost`` with the server's port, or a name
  given with ``--allowed-host``; on a LAN or wildcard bind (token required)
  also the address the client connected to and this machine's host name
  (plain and ``.local``). A rebinding page's ``Host`` names its own site, so it
  is refused (403) before any handler runs.
- :func:`origin_refusal`: a browser's ``Origin`` must name the same host and
  port as ``Host``; a malformed one is refused, never an error.
- :func:`token_matches`: a constant-time comparison that any text survives.
- :data:`SECURITY_HEADERS` and :func:`content_security_policy`: the page
  cannot be framed by another site, and loads and connects only to itself.
- :class:`RequestLog`: a request the client malformed is counted, not logged
  as a server traceback.
- :class:`ConnectionGate`: at most :data:`MAX_CONNECTIONS_PER_ADDRESS`
  connections from one client address and :data:`MAX_CONNECTIONS` in all; a
  connection that has not become a WebSocket :data:`HTTP_TIMEOUT_S` after it
  opened is closed (a slow or stalled request, an unfinished handshake).
"""

from __future__ import annotations

import asyncio
import collections
import hmac
import ipaddress
import logging
import re
import socket
import sys
from collections.abc import Callable, Iterable
from typing import Any
from urllib.parse import urlsplit

from .limits import HTTP_TIMEOUT_S, MAX_CONNECTIONS, MAX_CONNECTIONS_PER_ADDRESS

__all__ = [
    "HTTP_TIMEOUT_S",
    "MAX_CONNECTIONS",
    "MAX_CONNECTIONS_PER_ADDRESS",
    "SECURITY_HEADERS",
    "ConnectionGate",
    "HostPolicy",
    "RequestGuard",
    "RequestLog",
    "content_security_policy",
    "origin_refusal",
    "split_host",
    "token_matches",
]

#: Headers of every response: no framing by another site, no type sniffing,
#: no token leaking in a Referer.
SECURITY_HEADERS = {
    "X-Frame-Options": "DENY",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
}

_HOST_NAME = re.compile(r"^[a-z0-9](?:[a-z0-9-]{0,62}\.?)*$")
_LOOPBACK_NAMES = frozenset({"localhost"})
_DEFAULT_PORTS = {"http": 80, "https": 443}


def content_security_policy(host: str | None) -> str:
    """Build the page's Content-Security-Policy: itself only, its WebSocket on ``host``.

    Parameters
    ----------
    host : str or None
        The request's ``Host`` header, once :class:`HostPolicy` accepted it;
        None: only ``'self'``.

    Returns
    -------
    str
    """
    sockets = "" if host is None else f" ws://{host} wss://{host}"
    return ("default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
            f"connect-src 'self'{sockets}; frame-ancestors 'none'; "
            "base-uri 'none'; form-action 'none'")


def split_host(value: Any) -> tuple[str, int | None] | None:
    """Split a ``Host`` header (or an origin's netloc) into a lower-case host and a port.

    Parameters
    ----------
    value : Any
        The header's text: ``name``, ``name:port``, ``1.2.3.4:port`` or
        ``[v6]:port``.

    Returns
    -------
    (str, int or None) or None
        None for anything else (non-ASCII, empty, a bad port, a user part).
    """
    if not isinstance(value, str) or not value.isascii() or not 0 < len(value) <= 261:
        return None
    text = value.strip().lower()
    if text.startswith("["):
        host, bracket, rest = text[1:].partition("]")
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            return None
        if not bracket:
            return None
    else:
        host, colon, port_text = text.partition(":")
        rest = colon + port_text
        if not _HOST_NAME.match(host):
            return None
    if not rest:
        return host, None
    digits = rest[1:]
    if rest[0] != ":" or not digits.isdigit() or len(digits) > 5 or int(digits) > 65535:
        return None
    return host, int(digits)


def _is_loopback(host: str) -> bool:
    if host in _LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class HostPolicy:
    """Which ``Host`` headers the server answers (see the module's description).

    Parameters
    ----------
    bind_host : str
        The address the server binds.
    allowed_hosts : iterable of str, default ()
        More names (``--allowed-host``) that clients may use, without port.

    Raises
    ------
    ValueError
        If an allowed host is not a host name or address.
    """

    def __init__(self, bind_host: str, allowed_hosts: Iterable[str] = ()) -> None:
        self.loopback = _is_loopback(bind_host.lower())
        names = set()
        for name in allowed_hosts:
            parsed = split_host(name)
            if parsed is None or parsed[1] is not None:
                raise ValueError(f"allowed host must be a host name or address without a port, "
                                 f"got {name!r:.80}")
            names.add(parsed[0])
        if not self.loopback:
            machine = socket.gethostname().lower()
            names.update({machine, f"{machine}.local"})
        self.names = frozenset(names)

    def refusal(self, header: str | None, port: int, local_address: str | None) -> str | None:
        """Why a request with ``Host: header`` is refused, or None.

        Parameters
        ----------
        header : str or None
            The request's ``Host`` header.
        port : int
            The server's port.
        local_address : str or None
            The address the client connected to (the socket's own).

        Returns
        -------
        str or None
        """
        parsed = split_host(header)
        if parsed is None:
            return "missing or malformed Host header"
        host, given_port = parsed
        if (80 if given_port is None else given_port) != port:
            return f"Host {header!r:.80} names another port"
        own = local_address is not None and host == local_address.split("%")[0].lower()
        if _is_loopback(host) or host in self.names or (not self.loopback and own):
            return None
        return f"Host {header!r:.80} is not this server (see --allowed-host)"


def origin_refusal(origin: str | None, host: str) -> str | None:
    """Why a request whose ``Origin`` is ``origin`` is refused, or None.

    No ``Origin`` (a program, not a browser page) passes; one must otherwise be
    ``http(s)://`` the same host and port as ``host``.
    """
    if origin is None:
        return None
    try:
        parts = urlsplit(origin)
        scheme, netloc = parts.scheme, parts.netloc
    except ValueError:
        return f"malformed origin {origin!r:.80}"
    theirs, ours = split_host(netloc), split_host(host)
    if scheme not in _DEFAULT_PORTS or theirs is None or ours is None:
        return f"cross-site origin {origin!r:.80}"
    default = _DEFAULT_PORTS[scheme]
    if (theirs[0], theirs[1] or default) != (ours[0], ours[1] or 80):
        return f"cross-site origin {origin!r:.80}"
    return None


def token_matches(given: str, token: str) -> bool:
    """Compare a presented token with the server's in constant time; any text is safe."""
    return hmac.compare_digest(given.encode("utf-8", "surrogatepass"),
                               token.encode("utf-8", "surrogatepass"))


class RequestGuard:
    """The server's request checks, as an aiohttp middleware and response hook.

    Parameters
    ----------
    hosts : HostPolicy
    token : str or None
        The secret a WebSocket request must present as ``?token=``.
    drops : dict
        The server's drop counts: ``bad_host`` and ``refused`` are counted here.

    Attributes
    ----------
    port : int
        The server's port, set once it is bound.
    """

    def __init__(self, hosts: HostPolicy, token: str | None, drops: dict[str, int]) -> None:
        self.hosts, self.token, self.drops, self.port = hosts, token, drops, 0

        async def middleware(request: Any, handler: Any) -> Any:  # aiohttp passes handler=
            return await self._check_host(request, handler)

        middleware.__middleware_version__ = 1  # type: ignore[attr-defined]  # @web.middleware
        #: The middleware to give ``web.Application``.
        self.middleware = middleware

    async def _check_host(self, request: Any, handler: Any) -> Any:
        """Refuse (403) a request whose ``Host`` does not name this server."""
        from aiohttp import web

        refusal = self._host_refusal(request)
        if refusal is not None:
            self.drops["bad_host"] += 1
            return web.Response(status=403, text=f"refused: {refusal}")
        return await handler(request)

    def _host_refusal(self, request: Any) -> str | None:
        transport = request.transport
        sockname = transport.get_extra_info("sockname") if transport is not None else None
        return self.hosts.refusal(request.headers.get("Host"), self.port,
                                  sockname[0] if sockname else None)

    async def add_headers(self, request: Any, response: Any) -> None:
        """Add :data:`SECURITY_HEADERS` and the CSP to ``response`` (``on_response_prepare``)."""
        response.headers.update(SECURITY_HEADERS)
        host = request.headers.get("Host") if self._host_refusal(request) is None else None
        response.headers["Content-Security-Policy"] = content_security_policy(host)

    def websocket_refusal(self, request: Any) -> str | None:
        """Why a WebSocket request is refused (token, Origin), or None."""
        if self.token and not token_matches(request.query.get("token", ""), self.token):
            return "missing or wrong token"
        return origin_refusal(request.headers.get("Origin"), request.headers.get("Host", ""))


class RequestLog(logging.LoggerAdapter):
    """aiohttp's request logger, less the tracebacks of requests a client malformed.

    aiohttp logs every unparsable request (a header line over the limit, too
    many headers, bytes that are not HTTP) as an error with a traceback; here
    such a request is counted in ``drops["bad_request"]`` and logged at debug
    level in one line. Every other error goes on to ``aiohttp.server`` as
    before, traceback and all.

    Parameters
    ----------
    drops : dict
        The server's drop counts.
    """

    def __init__(self, drops: dict[str, int]) -> None:
        super().__init__(logging.getLogger("aiohttp.server"), {})
        self.drops = drops

    def exception(self, msg: Any, *args: Any, exc_info: Any = True, **kwargs: Any) -> None:
        """Log ``msg`` with its traceback, unless the client malformed the request."""
        from aiohttp.http_exceptions import HttpProcessingError

        exc = exc_info if isinstance(exc_info, BaseException) else sys.exc_info()[1]
        if isinstance(exc, HttpProcessingError):
            self.drops["bad_request"] += 1
            self.logger.debug("refused a malformed request: %s", str(exc).replace("\n", " "))
            return
        self.logger.exception(msg, *args, exc_info=exc_info, **kwargs)


class _Gate(asyncio.Protocol):
    """One connection: admitted by the gate, then passed on to aiohttp's handler."""

    def __init__(self, gate: ConnectionGate) -> None:
        self._gate, self._inner, self._address, self._key = gate, None, None, 0
        self._timer: asyncio.TimerHandle | None = None

    def connection_made(self, transport: Any) -> None:
        peer = transport.get_extra_info("peername")
        self._address = peer[0] if peer else None
        self._key = id(transport)
        if not self._gate.admit(self._address, self._key, self):
            self._address = None
            transport.abort()
            return
        self._timer = asyncio.get_running_loop().call_later(self._gate.timeout_s,
                                                            self._expire, transport)
        inner = self._inner = self._gate.make_handler()
        inner.connection_made(transport)

    def _expire(self, transport: Any) -> None:
        self._gate.timeouts += 1
        transport.abort()

    def upgraded(self) -> None:
        if self._timer is not None:
            self._timer.cancel()

    def data_received(self, data: bytes) -> None:
        if self._inner is not None:
            self._inner.data_received(data)

    def eof_received(self) -> bool | None:
        return None if self._inner is None else self._inner.eof_received()

    def pause_writing(self) -> None:
        if self._inner is not None:
            self._inner.pause_writing()

    def resume_writing(self) -> None:
        if self._inner is not None:
            self._inner.resume_writing()

    def connection_lost(self, exc: Exception | None) -> None:
        if self._timer is not None:
            self._timer.cancel()
        self._gate.release(self._address, self._key)
        if self._inner is not None:
            self._inner.connection_lost(exc)


class ConnectionGate:
    """Protocol factory for ``loop.create_server`` that limits connections.

    Parameters
    ----------
    make_handler : callable
        aiohttp's protocol factory (``AppRunner.server``).
    per_address : int, default MAX_CONNECTIONS_PER_ADDRESS
    total : int, default MAX_CONNECTIONS
    timeout_s : float, default HTTP_TIMEOUT_S
        Seconds a connection may stay before :meth:`upgraded` is called for it.
    """

    def __init__(self, make_handler: Callable[[], Any], *,
                 per_address: int = MAX_CONNECTIONS_PER_ADDRESS, total: int = MAX_CONNECTIONS,
                 timeout_s: float = HTTP_TIMEOUT_S) -> None:
        self.make_handler = make_handler
        self.per_address, self.total, self.timeout_s = per_address, total, timeout_s
        self._open: collections.Counter[str | None] = collections.Counter()
        self._by_transport: dict[int, _Gate] = {}
        #: Connections closed at once by a limit, and closed by the timeout.
        self.refused = 0
        self.timeouts = 0

    def __call__(self) -> _Gate:
        """Make the protocol of one new connection."""
        return _Gate(self)

    def admit(self, address: str | None, key: int, gate: _Gate) -> bool:
        """Count connection ``key`` from ``address``; False if it is over a limit."""
        if self._open[address] >= self.per_address or self._open.total() >= self.total:
            self.refused += 1
            return False
        self._open[address] += 1
        self._by_transport[key] = gate
        return True

    def release(self, address: str | None, key: int) -> None:
        """Forget a closed connection (one that was not admitted has no ``address``)."""
        if address is None:
            return
        self._open[address] -= 1
        if self._open[address] <= 0:
            del self._open[address]
        self._by_transport.pop(key, None)

    def upgraded(self, transport: Any) -> None:
        """Stop the HTTP timeout of a connection that became a WebSocket."""
        gate = self._by_transport.get(id(transport))
        if gate is not None:
            gate.upgraded()

    @property
    def open_connections(self) -> int:
        """Connections held now."""
        return self._open.total()
