"""The CPU a benchmark report names: :func:`pentapod_kin.benchmark.machine`."""

import os

import pytest

from pentapod_kin.benchmark import Machine, machine

ZEN5 = """processor\t: 0
vendor_id\t: AuthenticAMD
cpu family\t: 26
model\t\t: 2
model name\t: AMD EPYC
stepping\t: 1
flags\t\t: fpu sse sse2 avx avx2 avx512f avx512_vp2intersect

processor\t: 1
vendor_id\t: AuthenticAMD
cpu family\t: 99
model name\t: another CPU
"""

XEON_AVX2 = """vendor_id : GenuineIntel
cpu family : 6
model : 85
model name : Intel(R) Xeon(R) CPU
stepping : 4
flags : sse2 avx avx2
"""

ARM = """processor : 0
BogoMIPS : 50.00
Features : fp asimd
CPU implementer : 0x41
"""


def test_the_first_processor_is_read_with_its_numbers_and_vectors():
    m = machine(ZEN5)
    assert (m.model_name, m.vendor, m.family, m.model, m.stepping) == (
        "AMD EPYC", "AuthenticAMD", 26, 2, 1)
    assert (m.simd, m.vector_bits) == ("AVX-512", 512)
    assert m.logical_cpus == (os.cpu_count() or 1)
    assert str(m).startswith("AMD EPYC (AuthenticAMD family 26 model 2 stepping 1), ")
    assert str(m).endswith(", AVX-512, 512-bit kernel vectors")


def test_a_cpu_without_avx512_gets_its_own_width():
    m = machine(XEON_AVX2)
    assert (m.family, m.model, m.simd, m.vector_bits) == (6, 85, "AVX2", 256)


@pytest.mark.parametrize("text", [ARM, "", "\x00\xff garbage : : :\n", "cpu family : -3\n",
                                  "cpu family : 99999999999999999999\nmodel : 1e9\n"])
def test_unknown_or_odd_text_gives_none_not_an_error(text):
    m = machine(text)
    assert isinstance(m, Machine)
    assert m.family is None and m.model is None and m.stepping is None
    assert m.simd == "unknown" and m.vector_bits is None
    assert m.model_name  # the platform's name or "unknown CPU", never empty
    assert "kernel vectors" not in str(m)


def test_this_machine_is_described():
    assert str(machine()).count("logical CPUs") == 1


@pytest.mark.parametrize("bad", [b"cpu family : 26\n", 26, ["model : 2"]])
def test_cpuinfo_that_is_not_text_is_refused(bad):
    with pytest.raises(TypeError, match=rf"^cpuinfo must be a str .* got {type(bad).__name__}$"):
        machine(bad)
