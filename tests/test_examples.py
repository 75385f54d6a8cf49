"""Smoke test: every example runs headless and writes its image."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("plot_*.py"))
#: Seconds an example may run. The slowest (the design sweep, 26 designs walked)
#: takes about a minute on an idle core; the limit catches a hang, not slowness.
EXAMPLE_TIMEOUT = 300


def test_there_are_examples():
    assert len(EXAMPLES) >= 5


@pytest.mark.parametrize("script", EXAMPLES, ids=[s.stem for s in EXAMPLES])
def test_example_writes_an_image(script, tmp_path):
    # the checkout's own package first, so a work tree beside an installed copy tests itself
    path = os.pathsep.join(filter(None, (str(ROOT), os.environ.get("PYTHONPATH"))))
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": path}
    run = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=EXAMPLE_TIMEOUT, check=False)
    assert run.returncode == 0, run.stderr[-2000:]
    images = [p for p in tmp_path.iterdir() if p.suffix in (".png", ".gif")]
    assert images, f"{script.name} wrote no image"
    for image in images:
        head = image.read_bytes()[:8]
        assert head.startswith((b"\x89PNG", b"GIF8")) and image.stat().st_size > 10_000
