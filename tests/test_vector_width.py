"""The ``prefer-vector-width`` attribute: set where llvmlite takes it, skipped where not.

llvmlite has no API for string function attributes, so
:func:`pentapod_kin._core._vmath.add_string_attribute` adds the text to its
attribute set directly; these tests check that a kernel gets it today and
that an llvmlite that would not write it out leaves the kernel at LLVM's
default width, with no error.
"""

import numpy as np
import pytest
from llvmlite import ir
from numba import njit

from pentapod_kin._core import _vmath
from pentapod_kin._core._config import JIT
from pentapod_kin._core._vmath import VECTOR_WIDTH_ATTRIBUTE, add_string_attribute


def _function():
    module = ir.Module()
    function = ir.Function(module, ir.FunctionType(ir.VoidType(), []), "kernel")
    ir.IRBuilder(function.append_basic_block()).ret_void()
    return module, function


def _kernel():
    """A fresh (uncached) kernel that asks for the vector width."""
    def total(a):
        _vmath.prefer_vector_width()
        s = 0.0
        for x in a:
            s += x
        return s

    return njit(**{**JIT, "cache": False})(total)


def test_the_attribute_is_written_into_the_function():
    module, function = _function()
    assert add_string_attribute(function, VECTOR_WIDTH_ATTRIBUTE)
    assert f"@\"kernel\"() {VECTOR_WIDTH_ATTRIBUTE}" in str(module)


def test_an_attribute_set_that_is_not_a_set_is_left_alone():
    class Function:
        attributes = frozenset()

    assert not add_string_attribute(Function(), VECTOR_WIDTH_ATTRIBUTE)
    assert not add_string_attribute(object(), VECTOR_WIDTH_ATTRIBUTE)


@pytest.fixture
def strict_llvmlite(monkeypatch):
    """An llvmlite that writes out only the attribute names it knows."""
    written = ir.values.FunctionAttributes._to_list

    def known_only(self, ret_type):
        return [a for a in written(self, ret_type) if a.split("(")[0] in self._known]

    monkeypatch.setattr(ir.values.FunctionAttributes, "_to_list", known_only)


def test_a_strict_llvmlite_gets_no_attribute(strict_llvmlite):
    module, function = _function()
    assert not add_string_attribute(function, VECTOR_WIDTH_ATTRIBUTE)
    assert VECTOR_WIDTH_ATTRIBUTE not in function.attributes
    assert "prefer-vector-width" not in str(module)


@pytest.mark.parametrize("strict", [False, True])
def test_kernels_compile_either_way(request, strict):
    if strict:
        request.getfixturevalue("strict_llvmlite")
    kernel = _kernel()
    a = np.arange(1000.0)
    assert kernel(a) == a.sum()
    llvm = kernel.inspect_llvm(kernel.signatures[0])
    assert ("prefer-vector-width" in llvm) is not strict
