"""Sphinx configuration of the pentapod_kin site.

Build from the repository root: ``python -m sphinx -W -b html docs docs/_build/html``.
"""

import importlib
import inspect
import os
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")

import pentapod_kin  # noqa: E402

project = "pentapod_kin"
author = "the pentapod_kin developers"
copyright = "2026, the pentapod_kin developers"  # noqa: A001
release = version = pentapod_kin.__version__

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "images/README.md", "**.ipynb_checkpoints"]
templates_path = ["_templates"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]

autosummary_generate = True

#: The modules api.rst documents (keep in step with it).
DOCUMENTED = ["pentapod_kin.gait", "pentapod_kin.servo", "pentapod_kin.design",
              "pentapod_kin.terrain", "pentapod_kin.workspace", "pentapod_kin.frames",
              "pentapod_kin.remote", "pentapod_kin.models", "pentapod_kin.firmware",
              "pentapod_kin.teleop", "pentapod_kin.plotting", "pentapod_kin.baselines",
              "pentapod_kin.native", "pentapod_kin.benchmark"]


def _reexports() -> list[str]:
    """Classes a documented module re-exports from another documented one (remote.Posture).

    Their pages are written without an index entry (``:no-index:``), so the class is
    registered once, under the module it comes from.
    """
    out = []
    for name in DOCUMENTED:
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if not inspect.isclass(obj) or obj.__module__.startswith(name):
                continue
            if any(obj.__module__.startswith(home + ".") for home in DOCUMENTED if home != name):
                out.append(f"{name}.{attr}")
    return out


autosummary_context = {"reexports": _reexports()}
autosummary_ignore_module_all = False
autodoc_default_options = {"members": False}
autodoc_typehints = "none"  # numpydoc's parameter lists carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# The site must build offline (CI machines may have no network), so no inventories are fetched.
intersphinx_mapping: dict[str, tuple[str, None]] = {}

#: Examples run when the site is built (the rest are slow; they show pre-made figures).
FAST_EXAMPLES = r"plot_(workspace|stride_capacity|servo_frame|gait|terrain|crawl)\.py$"

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": FAST_EXAMPLES,
    # speed_table prints a table (minutes of walks); render_model needs MuJoCo (the reference extra)
    "ignore_pattern": r"(speed_table|render_model|slippery_study)\.py$",
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
}

html_theme = "pydata_sphinx_theme"
html_title = "pentapod_kin"
html_static_path = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
}
html_context = {"default_mode": "light"}
