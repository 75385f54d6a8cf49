"""What every subcommand of the command line shares: errors, argument types, robot, output.

A user error is a :class:`CliError`: :func:`pentapod_kin.cli.main` prints it
as one line on stderr and exits with :data:`EXIT_USAGE`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NoReturn

from ..robot import Robot

if TYPE_CHECKING:
    from ..terrain import Terrain

__all__ = [
    "EXIT_USAGE",
    "CliError",
    "OneLineErrorParser",
    "ProgressBar",
    "add_subcommand",
    "finite_float",
    "int_in",
    "load_robot",
    "parse_terrain",
    "save_figure",
]

#: Exit status of a user error.
EXIT_USAGE = 2


class CliError(Exception):
    """A user error: reported as one line on stderr, exit status 2."""


class OneLineErrorParser(argparse.ArgumentParser):
    """An argument parser whose errors are a :class:`CliError` (one line, not usage + error)."""

    def error(self, message: str) -> NoReturn:
        """Raise ``message`` as a :class:`CliError`."""
        raise CliError(message)


def add_subcommand(subparsers: argparse._SubParsersAction, common: argparse.ArgumentParser,
                   name: str, run: Callable[[argparse.Namespace, Robot], None],
                   help: str) -> argparse.ArgumentParser:
    """Add subcommand ``name``, with the ``common`` options, that calls ``run(args, robot)``.

    Parameters
    ----------
    subparsers : argparse subparsers action
        What ``parser.add_subparsers()`` returned.
    common : argparse.ArgumentParser
        The parent parser with the options every subcommand takes.
    name : str
    run : callable
        The command, the parser's ``run`` default.
    help : str
        One line for ``pentapod-kin --help``.

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser, to add its own options to.
    """
    parser = subparsers.add_parser(name, parents=[common], help=help)
    parser.set_defaults(run=run)
    return parser


def finite_float(text: str) -> float:
    """Parse a finite float (argparse type); NaN and inf are refused."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def int_in(low: int, high: int) -> Callable[[str], int]:
    """Return an argparse type that takes an integer in ``low..high``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be in {low}..{high}, got {value}")
        return value

    return parse


def load_robot(path: str | None) -> Robot:
    """Load the robot described by a JSON file, or the default robot."""
    if path is None:
        return Robot()
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except OSError as exc:
        raise CliError(f"cannot read robot file {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise CliError(f"robot file {path} is not valid JSON: {exc}") from None
    try:
        return Robot.from_dict(data)
    except (TypeError, ValueError) as exc:
        raise CliError(f"robot file {path}: {exc}") from None


def parse_terrain(text: str) -> Terrain:
    """Terrain from ``flat``, ``incline:GRADE[:HEADING_DEG]`` or ``rough[:MAX_HEIGHT_M]``."""
    from .. import terrain

    name, _, rest = text.partition(":")
    try:
        values = [float(v) for v in rest.split(":")] if rest else []
        if name == "flat" and not values:
            return terrain.flat()
        if name == "incline" and len(values) in (1, 2):
            return terrain.incline(values[0], math.radians(values[1]) if len(values) > 1 else 0.0)
        if name == "rough" and len(values) <= 1:
            return terrain.random_blocks(max_height=values[0] if values else 0.02)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"bad terrain {text!r}: {exc}") from None
    raise argparse.ArgumentTypeError(
        f"unknown terrain {text!r}; use flat, incline:GRADE[:HEADING_DEG] or rough[:MAX_HEIGHT_M]"
    )


class ProgressBar:
    """A one-line text progress bar on stderr (matplotlib's ``progress_callback``)."""

    def __init__(self, label: str, width: int = 30) -> None:
        self.label, self.width = label, width

    def __call__(self, done: int, total: int) -> None:
        filled = self.width * (done + 1) // max(total, 1)
        end = "\n" if done + 1 >= total else ""
        print(f"\r{self.label} [{'#' * filled}{'.' * (self.width - filled)}] {done + 1}/{total}",
              end=end, file=sys.stderr, flush=True)


def save_figure(fig: Any, path: str) -> None:
    """Write a matplotlib figure to ``path``; a failure is a :class:`CliError`."""
    try:
        fig.savefig(path, dpi=110)
    except (OSError, ValueError) as exc:
        raise CliError(f"cannot write {path}: {exc}") from None
