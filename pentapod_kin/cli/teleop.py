"""``pentapod-kin teleop``: serve the phone joystick (:mod:`pentapod_kin.teleop`) until Ctrl-C."""

from __future__ import annotations

import argparse
import asyncio
import secrets

from ..gait import crawl_robot
from ..limits import MAX_LEGS, MAX_TELEOP_DT, MIN_TELEOP_DT
from ..remote import MAX_WIRE_SPEED, MAX_WIRE_TURN_RATE
from ..robot import Robot
from ..teleop import DEFAULT_PORT, LOOPBACK_HOSTS, TeleopServer, open_serial
from ._common import CliError, add_subcommand, float_in, int_in

__all__ = ["add_parser", "cmd_teleop"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``teleop`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "teleop", cmd_teleop,
                       "serve a phone joystick that drives the simulated robot")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to bind (default 127.0.0.1; any other needs a token)")
    p.add_argument("--port", type=int_in(0, 65535), default=DEFAULT_PORT, help="TCP port")
    p.add_argument("--token", help="secret the page must present (generated off loopback; "
                                   "given on loopback, it is required there too)")
    p.add_argument("--allowed-host", action="append", default=[], metavar="NAME",
                   help="a host name the page may be opened by, besides this machine's own "
                        "addresses (repeatable)")
    p.add_argument("--dt", type=float_in(MIN_TELEOP_DT, MAX_TELEOP_DT), default=0.02,
                   help=f"control period, s, in [{MIN_TELEOP_DT:g}, {MAX_TELEOP_DT:g}] and at "
                        "least a few planner ticks of this machine")
    p.add_argument("--max-speed", type=float_in(0.0, MAX_WIRE_SPEED, low_open=True),
                   default=0.2, help=f"m/s, at most {MAX_WIRE_SPEED:g}")
    p.add_argument("--max-turn-rate", type=float_in(0.0, MAX_WIRE_TURN_RATE, low_open=True),
                   default=1.0, help="rad/s, at most 2 pi")
    p.add_argument("--disabled-legs", type=int_in(0, MAX_LEGS - 1), nargs="+", default=(),
                   metavar="LEG",
                   help="legs out of use: the others crawl (as for simulate)")
    p.add_argument("--max-watchers", type=int_in(0, 1000), default=4,
                   help="clients that may watch beside the controlling one")
    p.add_argument("--serial", metavar="PORT",
                   help="forward servo pulses to this serial port (pyserial URL)")
    p.add_argument("--baud", type=int_in(1, 100_000_000), default=115200,
                   help="serial baud rate")
    return p


async def _serve_forever(server: TeleopServer) -> None:
    url = await server.start()
    print(f"pentapod-kin teleop: open {url} (Ctrl-C stops)", flush=True)
    try:
        await asyncio.Event().wait()
    finally:
        await server.close()


def cmd_teleop(args: argparse.Namespace, robot: Robot) -> None:
    """Run ``pentapod-kin teleop`` until Ctrl-C."""
    token = args.token
    if args.host not in LOOPBACK_HOSTS and not token:
        token = secrets.token_urlsafe(12)
    port = None
    try:
        if args.serial is not None:
            frame_bits = 10 * (7 + 2 * 3 * robot.n_legs)
            if frame_bits / args.baud > args.dt:
                raise CliError(f"--baud {args.baud} cannot carry a {frame_bits // 10}-byte "
                               f"pulse frame every {args.dt} s")
            port = open_serial(args.serial, args.baud, args.dt)
        robot = crawl_robot(robot, args.disabled_legs)
        options = {"disabled_legs": tuple(args.disabled_legs)}
        server = TeleopServer(robot, dt=args.dt, host=args.host, port=args.port, token=token,
                              max_speed=args.max_speed, max_turn_rate=args.max_turn_rate,
                              planner_options=options, max_watchers=args.max_watchers,
                              serial=port, allowed_hosts=args.allowed_host)
        asyncio.run(_serve_forever(server))
    except KeyboardInterrupt:
        pass
    except (ImportError, ValueError) as exc:
        raise CliError(str(exc)) from None
    except OSError as exc:
        raise CliError(f"teleop: {exc}") from None
    finally:
        if port is not None:
            port.close()
