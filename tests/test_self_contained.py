"""The repository stands on its own: no file refers to a path outside it.

A user who clones only this repository cannot follow a reference to a
sibling folder, to notes kept elsewhere, to one development machine's
absolute paths, or to an entry of a work tracker the reader has no access to;
each such place must state the requirement or the reason itself (the patterns
are in ``FORBIDDEN``). Every tracked text
file is scanned (images and other binary files are skipped).
"""

import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent

#: What may not appear, with why, built from pieces so this file does not match itself.
FORBIDDEN = {
    "a sibling folder outside the repository": r"\.\./" + "shared",
    "the shared tools folder": r"\bshared/" + r"(tools|seed)\b",
    "design notes kept outside the repository": r"(?-i:\bDESIGN" + r"\.md)",
    "an absolute path of a development machine": r"/work" + r"/|/home/\w+/",
    "a virtual environment's absolute path": r"(?<![.\w-])/\w[\w/.-]*/venv" + r"/bin/",
    "a work-tracker entry a reader cannot see": r"\bthe " + r"issue(?:'s|s)?\b",
}
PATTERN = re.compile("|".join(f"(?:{p})" for p in FORBIDDEN.values()), re.I)
BINARY_SUFFIXES = {".png", ".gif", ".jpg", ".jpeg", ".ico", ".svg", ".pdf", ".woff", ".woff2"}


def tracked_text_files():
    try:
        listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                                check=True).stdout.decode().split("\0")
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    for name in filter(None, listed):
        path = ROOT / name
        if path.suffix.lower() in BINARY_SUFFIXES or not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data[:8192]:
            continue
        yield name, data.decode("utf-8", errors="replace")


def find_references(text):
    """(line number, matched text) of each forbidden reference in ``text``."""
    return [(text.count("\n", 0, m.start()) + 1, m.group(0)) for m in PATTERN.finditer(text)]


def test_no_file_refers_outside_the_repository():
    found = [f"{name}:{line}: {match!r}" for name, text in tracked_text_files()
             for line, match in find_references(text)]
    assert not found, "references outside the repository:\n" + "\n".join(found)


#: One example of each kind, built from pieces as the patterns are; the paths are
#: made-up ones of no real machine.
CAUGHT = [
    "see ../" + "sha" + "red/seed/report.txt", "repaired as in DESIGN" + ".md",
    "notes in /home/" + "alice/robot.txt", "run /opt/ci/venv" + "/bin/pytest",
    "the " + "issue's margin", "python " + "sha" + "red/tools/x.py",
]


@pytest.mark.parametrize("text", CAUGHT)
def test_the_scan_catches_each_kind(text):
    assert find_references(text)


def test_every_kind_has_an_example():
    for why, pattern in FORBIDDEN.items():
        assert any(re.search(pattern, text, re.I) for text in CAUGHT), why


@pytest.mark.parametrize("text", [
    ". .venv/bin/activate", ". .ci-venv/bin/activate", "docs/design.md", "an issue tracker",
])
def test_the_scan_leaves_ordinary_text(text):
    assert not find_references(text)
