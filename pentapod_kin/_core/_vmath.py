"""Branch-free ``atan2`` and ``sincos`` that LLVM can vectorise.

Numba has no vector math library here, so ``math.atan2``/``math.sin`` in a loop
stay scalar libm calls and the loop does not vectorise. These versions use only
arithmetic, range reductions and selects, so a loop calling them
becomes packed SIMD code. Both are accurate to a few units in the last place
(``tests/test_core_accuracy.py`` measures them against libm).
"""

import math
from typing import Any, cast

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic, overload

from ._config import JIT, VECTOR_BITS

#: atan(x) = x - x * P(x**2) on |x| <= 0.4375, fdlibm ``s_atan.c`` (< 1 ulp).
_AT0 = 3.33333333333329318027e-01
_AT1 = -1.99999999998764832476e-01
_AT2 = 1.42857142725034663711e-01
_AT3 = -1.11111104054623557880e-01
_AT4 = 9.09088713343650656196e-02
_AT5 = -7.69187620504482999495e-02
_AT6 = 6.66107313738753120669e-02
_AT7 = -5.83357013379057348645e-02
_AT8 = 4.97687799461593236017e-02
_AT9 = -3.65315727442169155270e-02
_AT10 = 1.62858201153657823623e-02

_TAN_PI_8 = 0.41421356237309503  # tan(pi/8): ratios above it reduce around pi/4
_PI = math.pi
_PI_2 = 0.5 * math.pi
_PI_4 = 0.25 * math.pi

#: sin and cos on |r| <= pi/4, fdlibm ``k_sin.c``/``k_cos.c`` (< 1 ulp).
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11

#: pi/2 in three parts of 33 significant bits (fdlibm ``e_rem_pio2.c``), so
#: ``n * part`` is exact for |n| < 2**20: Cody-Waite reduction.
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
_TWO_OVER_PI = 2.0 / math.pi

#: Largest |x| for which :func:`sincos` is accurate (|n| < 2**19); callers send
#: larger arguments to libm.
SINCOS_MAX_ARG = 2.0**19 * _PI_2


def fma(a, b, c):
    """Return ``a * b + c``, fused where the CPU has FMA (``llvm.fmuladd``).

    ``contract`` is not among the kernels' fastmath flags, so LLVM fuses only
    here, the same way in scalar and vector code: the serial, parallel and
    single-pose paths give bit-identical results. Called from Python (as with
    ``NUMBA_DISABLE_JIT=1``) it is the unfused expression.
    """
    return a * b + c


@overload(fma, jit_options={"inline": "always"})
def _fma_jit(a, b, c):
    return lambda a, b, c: _fmuladd(a, b, c)


def floor(x):
    """Return ``floor(x)`` as a float, NaN and inf kept (``math.floor`` raises)."""
    return float(math.floor(x)) if math.isfinite(x) else x


@overload(floor, jit_options={"inline": "always"})
def _floor_jit(x):
    return lambda x: np.floor(x)


@intrinsic
def _fmuladd(typingctx, a, b, c):
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        fmuladd = builder.module.declare_intrinsic(
            "llvm.fmuladd", [double], ir.FunctionType(double, [double, double, double])
        )
        return builder.call(fmuladd, args)

    return sig, codegen


#: The constants of :func:`atan2`, in the order :func:`atan2_with` takes them.
ATAN2_CONSTANTS = (_AT0, _AT1, _AT2, _AT3, _AT4, _AT5, _AT6, _AT7, _AT8, _AT9, _AT10,
                   _TAN_PI_8, _PI_4, _PI_2, _PI)


@njit(inline="always", **JIT)
def atan2(y, x):
    """``math.atan2(y, x)`` within 2 ulp; NaN for NaN or two infinite arguments.

    One division: the smaller of ``|x|, |y|`` over the larger is in [0, 1];
    above tan(pi/8) it is taken around pi/4, ``(lo - hi) / (lo + hi)``, so the
    polynomial only sees ``|t| <= tan(pi/8)``. Quadrant and sign follow by
    selects, signed zeros as libm.
    """
    return atan2_with(y, x, ATAN2_CONSTANTS)


@njit(inline="always", **JIT)
def atan2_with(y, x, k):
    """:func:`atan2` with its constants ``k`` (:data:`ATAN2_CONSTANTS`) passed in.

    As :func:`sincos_with`: a loop that passes :func:`opaque` of them reads
    them from registers or the stack, not from the constant pool each time.
    """
    at0, at1, at2, at3, at4, at5, at6, at7, at8, at9, at10, tan_pi_8, pi_4, pi_2, pi = k
    ax = abs(x)
    ay = abs(y)
    swap = ay > ax
    hi = ay if swap else ax
    lo = ax if swap else ay
    big = lo > tan_pi_8 * hi
    num = lo - hi if big else lo
    den = lo + hi if big else hi
    # atan2(+-0, +-0): 0 / 1 keeps the libm answers 0 and pi below
    t = num / (1.0 if hi == 0.0 else den)
    z = t * t
    w = z * z
    odd = z * fma(w, fma(w, fma(w, fma(w, fma(w, at10, at8), at6), at4), at2), at0)
    even = w * fma(w, fma(w, fma(w, fma(w, at9, at7), at5), at3), at1)
    a = fma(-t, odd + even, t)
    a = a + pi_4 if big else a
    a = pi_2 - a if swap else a
    a = pi - a if math.copysign(1.0, x) < 0.0 else a
    return math.copysign(a, y)


#: The constants of :func:`sincos`, in the order :func:`sincos_with` takes them.
SINCOS_CONSTANTS = (_S1, _S2, _S3, _S4, _S5, _S6, _C1, _C2, _C3, _C4, _C5, _C6,
                    _PIO2_1, _PIO2_2, _PIO2_3, _TWO_OVER_PI)


@njit(inline="always", **JIT)
def sincos(x):
    """Return ``(sin(x), cos(x))`` for |x| <= SINCOS_MAX_ARG, within 2 ulp.

    NaN gives NaN; a larger ``x``, inf included, gives a wrong answer, so
    callers check first and send those to libm.
    """
    return sincos_with(x, SINCOS_CONSTANTS)


@njit(inline="always", **JIT)
def sincos_with(x, k):
    """:func:`sincos` with its constants ``k`` (:data:`SINCOS_CONSTANTS`) passed in.

    A loop that passes :func:`opaque` of them keeps them in registers or on
    the stack instead of rebuilding each from the constant pool each time.
    """
    s1, s2, s3, s4, s5, s6, c1, c2, c3, c4, c5, c6, pio2_1, pio2_2, pio2_3, two_over_pi = k
    n = floor(x * two_over_pi + 0.5)
    r = ((x - n * pio2_1) - n * pio2_2) - n * pio2_3
    z = r * r
    s = fma(r * z, fma(z, fma(z, fma(z, fma(z, fma(z, s6, s5), s4), s3), s2), s1), r)
    c = fma(z * z, fma(z, fma(z, fma(z, fma(z, fma(z, c6, c5), c4), c3), c2), c1),
            fma(-0.5, z, 1.0))
    # quadrant n mod 4 from the float n, without an integer conversion
    quadrant = n - 4.0 * floor(n * 0.25)
    odd = quadrant == 1.0 or quadrant == 3.0
    sin_x = c if odd else s
    cos_x = s if odd else c
    sin_x = -sin_x if quadrant >= 2.0 else sin_x
    cos_x = -cos_x if quadrant == 1.0 or quadrant == 2.0 else cos_x
    return sin_x, cos_x


def prefer_vector_width():
    """Ask LLVM to vectorise the calling kernel with :data:`VECTOR_BITS`-bit vectors.

    Compiled, it sets the ``prefer-vector-width`` attribute of the LLVM
    function it is lowered into (the kernel, as the helpers it sits in are
    inlined), through :func:`add_string_attribute`. From Python it does nothing.
    """


@overload(prefer_vector_width, inline="always")
def _prefer_vector_width_jit():
    return lambda: _set_vector_width()


#: The function attribute that :func:`prefer_vector_width` sets.
VECTOR_WIDTH_ATTRIBUTE = f'"prefer-vector-width"="{VECTOR_BITS}"'


def add_string_attribute(function: Any, attribute: str) -> bool:
    """Add the quoted string attribute ``attribute`` to the llvmlite ``function``.

    Numba has no option for the preferred vector width and llvmlite's
    attribute set accepts only a fixed list of names, so the text goes into
    the set directly (``set.add``), which llvmlite 0.4x writes out verbatim
    among the function's other attributes. An llvmlite whose attribute set is
    no longer a ``set``, or that would not write the text out as given, gets
    nothing and no error: the kernel compiles at LLVM's default width (256
    bits on AVX-512 CPUs). Returns whether the attribute was added.
    """
    attributes: Any = getattr(function, "attributes", None)
    if not isinstance(attributes, set):
        return False
    set.add(attributes, attribute)
    try:  # llvmlite writes the set out through this: check that it still takes the text
        written = cast(Any, attributes)._to_list(function.ftype.return_type)
    except Exception:  # noqa: BLE001 - any failure means this llvmlite cannot take it
        written = ()
    if attribute not in written:
        set.discard(attributes, attribute)
        return False
    return True


@intrinsic
def _set_vector_width(typingctx):
    def codegen(context, builder, signature, args):
        add_string_attribute(builder.function, VECTOR_WIDTH_ATTRIBUTE)
        return context.get_dummy_value()

    return types.none(), codegen


def opaque(values):
    """Return ``values`` (a tuple of floats), hidden from the optimiser when compiled.

    Each passes through an empty inline ``asm``, so LLVM cannot rebuild it from
    the constant pool inside a loop (a 64-bit address load and a broadcast,
    each time it runs out of registers) and keeps it in a register or a stack
    slot that the arithmetic reads directly. The values are unchanged.
    """
    return values


@overload(opaque, inline="always")
def _opaque_jit(values):
    return lambda values: _opaque(values)


@intrinsic
def _opaque(typingctx, values):
    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        hide = ir.FunctionType(double, [double])
        out = args[0]
        for i in range(len(signature.args[0])):
            value = builder.asm(hide, "", "=x,0", [builder.extract_value(out, i)], False)
            out = builder.insert_value(out, value, i)
        return out

    return values(values), codegen
