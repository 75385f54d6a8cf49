"""The command watchdog: which command a tick follows when messages are lost.

A remote control sends its command at some 10-50 Hz over a link that drops
messages. Each tick the planner follows a fresh command if one came, else the
last one for ``command_timeout`` seconds after it arrived, then a stop (every
foot down): a lost message does not jerk the robot, a lost link stops it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CommandWatchdog"]

#: Rounding allowance on times summed tick by tick, seconds.
TIME_TOL = 1e-9


class CommandWatchdog:
    """Pick each tick's command from the ones received.

    Parameters
    ----------
    timeout : float
        How long the last command goes on after it arrived, seconds.
    """

    __slots__ = ("_arrived", "_last", "_timeout")

    def __init__(self, timeout: float) -> None:
        self._timeout = timeout
        self._last = np.zeros(3)
        self._arrived: float | None = None

    def follow(self, command: np.ndarray | None, t: float) -> np.ndarray:
        """Return the command to follow at time ``t``: ``command`` if fresh (not None).

        Else the last fresh one, until ``timeout`` after it arrived; then
        zeros (stop).
        """
        if command is not None:
            self._last, self._arrived = command, t
            return command
        if self._arrived is not None and t - self._arrived < self._timeout - TIME_TOL:
            return self._last
        return np.zeros(3)
