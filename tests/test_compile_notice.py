"""The cold-cache notice: one line on a terminal, nothing in scripts and pipes."""

import io
import os
import sys

from pentapod_kin._core import _notice


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_terminal_on_a_cold_cache_gets_one_line(tmp_path):
    stream = Terminal()
    assert _notice.notify_if_cold(stream, dirs=[tmp_path])
    assert stream.getvalue().count("\n") == 1 and "compiling the Numba kernels" in stream.getvalue()


def test_a_pipe_gets_nothing(tmp_path):
    stream = io.StringIO()  # not a terminal: scripts keep their one-line errors
    assert not _notice.notify_if_cold(stream, dirs=[tmp_path])
    assert stream.getvalue() == ""


def test_a_warm_cache_gets_nothing(tmp_path):
    source = tmp_path / "_kernels.py"
    source.write_text("")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    tag = f"py{sys.version_info.major}{sys.version_info.minor}"
    entry = cache / f"_kernels.inverse_pose_kernel-171.{tag}.nbi"
    entry.write_text("")
    assert _notice.kernels_cached([cache], source)
    old = source.stat().st_mtime - 3600  # an entry older than its source is stale
    os.utime(entry, (old, old))
    assert not _notice.kernels_cached([cache], source)


def test_the_installed_package_finds_its_own_cache():
    # the test session has imported (and so compiled or loaded) the kernels already
    assert _notice.kernels_cached()
