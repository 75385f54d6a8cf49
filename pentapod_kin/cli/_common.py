"""What every subcommand of the command line shares: errors, argument types, robot, output.

A user error is a :class:`CliError`: :func:`pentapod_kin.cli.main` prints it
as one line on stderr and exits with :data:`EXIT_USAGE`.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NoReturn

from .._jsonfile import read_json
from .._scalars import _received, integer, real
from ..robot import Robot

if TYPE_CHECKING:
    from ..terrain import Terrain

__all__ = [
    "EXIT_USAGE",
    "CliError",
    "OneLineErrorParser",
    "DefaultsHelpFormatter",
    "ProgressBar",
    "add_subcommand",
    "finite_float",
    "float_in",
    "int_in",
    "load_robot",
    "parse_terrain",
    "save_figure",
]

#: Exit status of a user error.
EXIT_USAGE = 2


class CliError(Exception):
    """A user error: reported as one line on stderr, exit status 2."""


#: What argparse must read as a value, not an option, after an option that takes
#: one: any number a user may type, ``-inf``, ``-1e5`` and ``-.5`` included, so
#: that ``--vx -inf`` is refused as a value just as ``--vx=-inf`` is.
_NEGATIVE_NUMBER = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)


class OneLineErrorParser(argparse.ArgumentParser):
    """An argument parser whose errors are a :class:`CliError` (one line, not usage + error).

    Every argument that starts with ``-`` and then a number (``-1e5``, ``-.5``,
    ``-inf``, ``-nan``) is read as a value.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> Any:
        # Python 3.11 drops the value of ``--vx=--`` and hands the option [] unchecked
        if action.option_strings and "--" in arg_strings:
            self.error(f"argument {'/'.join(action.option_strings)}: '--' is not a value")
        return super()._get_values(action, arg_strings)

    def error(self, message: str) -> NoReturn:
        """Raise ``message`` as a :class:`CliError`."""
        raise CliError(message)


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` shows each option's default, where it has one worth saying."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.default is False or action.help is None:
            return action.help  # no default, a flag's off, or said in the help itself
        return super()._get_help_string(action)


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
    parser = subparsers.add_parser(name, parents=[common], help=help,
                                   formatter_class=DefaultsHelpFormatter)
    parser.set_defaults(run=run)
    return parser


def _refusal(exc: ValueError) -> argparse.ArgumentTypeError:
    """Turn a :mod:`~pentapod_kin._scalars` refusal into argparse's message."""
    return argparse.ArgumentTypeError(str(exc).removeprefix("value "))


def _as_float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {_received(text)}") from None


def finite_float(text: str) -> float:
    """Parse a finite float (argparse type); NaN and inf are refused."""
    try:
        return real(_as_float(text), "value")
    except ValueError as exc:
        raise _refusal(exc) from None


def float_in(low: float = -math.inf, high: float = math.inf, *, low_open: bool = False,
             high_open: bool = False) -> Callable[[str], float]:
    """Return an argparse type that takes a finite float in ``[low, high]``.

    The ends are open where asked, as for :func:`pentapod_kin._scalars.real`;
    a refusal names the value and the range.
    """

    def parse(text: str) -> float:
        try:
            return real(_as_float(text), "value", low=low, high=high, low_open=low_open,
                        high_open=high_open)
        except ValueError as exc:
            raise _refusal(exc) from None

    return parse


def int_in(low: int, high: int) -> Callable[[str], int]:
    """Return an argparse type that takes an integer in ``low..high``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:  # also an integer of more digits than Python converts
            raise argparse.ArgumentTypeError(f"not an integer: {_received(text)}") from None
        try:
            return integer(value, "value", low=low, high=high)
        except ValueError as exc:
            raise _refusal(exc) from None

    return parse


def load_robot(path: str | None) -> Robot:
    """Load the robot described by a JSON file, or the default robot."""
    if path is None:
        return Robot()
    try:
        data = read_json(path)
    except OSError as exc:
        raise CliError(f"cannot read robot file {path}: {exc.strerror}") from None
    except ValueError as exc:
        raise CliError(f"robot file {path} is refused: {exc}") from None
    try:
        return Robot.from_dict(data)
    except (TypeError, ValueError) as exc:
        raise CliError(f"robot file {path}: {exc}") from None


def parse_terrain(text: str) -> Terrain:
    """Terrain from ``flat``, ``incline:GRADE[:HEADING_DEG]`` or ``rough[:MAX_HEIGHT_M]``."""
    from .. import terrain

    name, _, rest = text.partition(":")
    try:
        values = [finite_float(v) for v in rest.split(":")] if rest else []
        if name == "flat" and not values:
            return terrain.flat()
        if name == "incline" and len(values) in (1, 2):
            return terrain.incline(values[0], math.radians(values[1]) if len(values) > 1 else 0.0)
        if name == "rough" and len(values) <= 1:
            return terrain.random_blocks(max_height=values[0] if values else 0.02)
    except (ValueError, argparse.ArgumentTypeError) as exc:
        raise argparse.ArgumentTypeError(f"bad terrain {_received(text)}: {exc}") from None
    raise argparse.ArgumentTypeError(
        f"unknown terrain {text!r}; use flat, incline:GRADE[:HEADING_DEG] or rough[:MAX_HEIGHT_M]"
    )


class ProgressBar:
    """A progress bar on stderr (tqdm) fed as matplotlib's ``progress_callback``.

    Called with ``(done, total)``, ``done`` counting from 0 (the item just
    finished); the bar closes after the last.
    """

    def __init__(self, label: str, unit: str = "frame") -> None:
        self.label, self.unit = label, unit
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        from tqdm import tqdm

        if self._bar is None:
            self._bar = tqdm(total=total, desc=self.label, unit=self.unit, file=sys.stderr,
                             ascii=True, dynamic_ncols=True)
        self._bar.update(done + 1 - self._bar.n)
        if done + 1 >= total:
            self._bar.close()


def save_figure(fig: Any, path: str) -> str:
    """Write a matplotlib figure to ``path``; a failure is a :class:`CliError`.

    Returns
    -------
    str
        The file really written: matplotlib adds its default extension
        (``savefig.format``, ``.png``) to a name that has none.
    """
    import matplotlib

    if not os.path.splitext(path)[1]:
        path = f"{path}.{matplotlib.rcParams['savefig.format']}"
    try:
        fig.savefig(path, dpi=110)
    except (OSError, ValueError) as exc:
        raise CliError(f"cannot write {path}: {exc}") from None
    return path
