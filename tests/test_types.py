"""A user's typed code type-checks against the package (``py.typed`` is a promise)."""

import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "tests" / "typed_user.py"


def test_a_typed_user_script_passes_mypy_strict():
    pytest.importorskip("mypy", reason="mypy is in the dev extra")
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--follow-imports=silent",
         "--config-file", str(ROOT / "pyproject.toml"), str(SCRIPT)],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_typed_user_script_runs(capsys):
    import tests.typed_user as user

    user.main()
    assert capsys.readouterr().out.startswith("5 True")


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_nothing_silences_the_checker_without_a_reason():
    """Every ``type: ignore`` in the package carries a reason on its line."""
    listed = subprocess.run(["git", "ls-files", "pentapod_kin"], cwd=ROOT, capture_output=True,
                            text=True, check=False).stdout.split()
    bare = []
    for name in listed:
        if not name.endswith(".py"):
            continue
        for number, line in enumerate((ROOT / name).read_text().splitlines(), 1):
            if "type: ignore" in line and "#" not in line.split("type: ignore", 1)[1]:
                bare.append(f"{name}:{number}: {line.strip()}")
    assert not bare, "type: ignore without a reason:\n" + "\n".join(bare)
