"""Every Python code block of the README and of the docs pages runs on its own.

Each block runs in a fresh namespace in a scratch folder, so none leans on an
earlier one (a reader may copy any one of them). Shell blocks (installs,
benchmarks, ROS) are not run here; the README's Quick start is run by CI. A
block that imports an optional library that is not installed (Pinocchio,
MuJoCo, Dask: the extras) is skipped, naming it.
"""

import ast
import importlib.util
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).parent.parent
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def missing_imports(block):
    """Top-level modules ``block`` imports that are not installed."""
    names = set()
    for node in ast.walk(ast.parse(block)):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return sorted(n for n in names if importlib.util.find_spec(n) is None)


def blocks(path):
    return FENCE.findall(path.read_text(encoding="utf-8"))


CASES = [pytest.param(page, number, block, id=f"{page.relative_to(ROOT)}-{number}")
         for page in PAGES for number, block in enumerate(blocks(page))]


def test_the_readme_and_the_docs_have_examples():
    assert len(blocks(README)) >= 3
    assert len(blocks(ROOT / "docs" / "guide.md")) >= 5


@pytest.mark.parametrize(("page", "number", "block"), CASES)
def test_python_block_runs_on_its_own(tmp_path, monkeypatch, capsys, page, number, block):
    missing = missing_imports(block)
    if missing:
        pytest.skip(f"needs {', '.join(missing)} (an optional extra)")
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "docs_example"}  # not "__main__": the Dask block keeps its guard
    name = f"{page.relative_to(ROOT)} python block {number}"
    try:
        exec(compile(block, name, "exec"), namespace)
    except Exception as exc:  # name the block that failed
        pytest.fail(f"{name} raised {exc!r}:\n{block}")
    if "decoder.feed(stream)" in block:  # the remote-control example's printed counts
        assert "1 5 7" in capsys.readouterr().out
