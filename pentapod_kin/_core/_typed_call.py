"""A kernel's call site bound to the compiled function of its argument types.

The Numba dispatcher types every argument of every call to pick the compiled
function (about 30-60 ns an argument on the development VM): for the
planner's kernels, with 11 to 30 arguments, 0.8-1.5 us of a 40-50 us control
tick. Where a call site passes the same types every time (the planner's own
arrays, floats and flags, fixed when it is made), :class:`TypedCall` pays
that once: its first call goes through the dispatcher (which compiles or
loads the function and checks the arguments), and every later one calls the
compiled function of those types directly (:attr:`CompileResult.entry_point`),
which converts each argument to its type without asking what it is.

That is only safe while the types stay: an array of another dtype or
dimension would be misread. So a :class:`TypedCall` belongs to one call site
of one planner or servo frame (made in its ``__init__``), never to a module, and
``tests/test_typed_call.py`` runs planners through every path they take
(posed, sensing contacts and tilt, crawling, on terrain) and a servo frame
through writeable and read-only angles, checking that each call's types are
those it was bound to.
"""

from __future__ import annotations

from typing import Any

from numba import typeof

__all__ = ["TypedCall"]


class TypedCall:
    """Call ``kernel`` through the dispatcher once, then through the compiled function.

    Parameters
    ----------
    kernel : numba dispatcher
        An ``@njit`` function.

    Attributes
    ----------
    call : callable
        What to call with the kernel's arguments.
    signature : tuple of numba types, or None
        The argument types bound to, once the first call has been made
        (None until then, or if the dispatcher chose a function of other
        types, in which case every call keeps going through it).
    """

    __slots__ = ("call", "kernel", "signature")

    def __init__(self, kernel: Any) -> None:
        self.kernel = kernel
        self.signature: tuple[Any, ...] | None = None
        self.call = self._first

    def _first(self, *args: Any) -> Any:
        result = self.kernel(*args)
        signature = tuple(typeof(a) for a in args)
        compiled = self.kernel.overloads.get(signature)
        self.call = self.kernel if compiled is None else compiled.entry_point
        self.signature = None if compiled is None else signature
        return result
