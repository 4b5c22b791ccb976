"""The API reference builds with warnings as errors, and every README Python snippet runs."""
from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: the README's Python blocks, except those deriving a model (run in tests/derivation/test_user_models.py)
SNIPPETS = [b for b in re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
            if "from derivation" not in b]


DOCS = ROOT / "docs"
#: the Python examples of the docs pages (``.. code-block:: python``); ``text`` blocks are outlines
DOC_SNIPPETS = [textwrap.dedent(b) for page in sorted(DOCS.glob("*.rst"))
                for b in re.findall(r"\.\. code-block:: python\n\n((?:    .*\n|\n)+)", page.read_text())]


@pytest.fixture(scope="module")
def html(tmp_path_factory) -> Path:
    """The docs built once, with warnings as errors."""
    out = tmp_path_factory.mktemp("docs") / "html"
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                           str(DOCS), str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


def test_api_reference_builds_without_warnings(html):
    for page in ("index", "getting_started", "howto", "api", "plots", "derivation"):
        assert (html / f"{page}.html").exists(), page


def _ids(html: Path) -> set[str]:
    return {i for page in html.glob("*.html") for i in re.findall(r'<dt class="sig[^"]*" id="([^"]+)"', page.read_text())}


def test_every_documented_class_shows_its_members(html):
    """Each class of an ``autoclass`` or ``automodule`` page has at least one documented member
    (method, attribute or property) in the built HTML; System and Trajectory show the ones a
    user looks for first."""
    ids = _ids(html)
    classes = {m for page in html.glob("*.html")
               for m in re.findall(r'<dl class="py class">\s*<dt class="sig[^"]*" id="([^"]+)"', page.read_text())}
    assert len(classes) >= 20
    bare = sorted(c for c in classes if not any(i.startswith(c + ".") for i in ids))
    assert bare == [], f"classes documented without members: {bare}"
    for name in ("stickslip.system.System.load", "stickslip.system.System.state_names",
                 "stickslip.trajectory.Trajectory.to_xarray", "stickslip.trajectory.Trajectory.save",
                 "stickslip.lyapunov.LyapunovResult.save", "stickslip.equilibria.FixedPoint.load"):
        assert name in ids, name
    api = (html / "api.html").read_text()
    assert "System.load" in api and "Trajectory.to_xarray" in api


def _module_attribute(dotted: str):
    """The object ``module.name`` names, or None when the prefix is no module (a class member)."""
    module, _, name = dotted.rpartition(".")
    try:
        return getattr(importlib.import_module(module), name, None)
    except ImportError:
        return None


def test_every_public_name_is_documented_and_the_namespace_list_is_true(html):
    """Every name of ``stickslip.__all__`` has an entry (modules: a page), and the list the API
    page gives of the ``stickslip`` namespace is exactly ``stickslip.__all__``."""
    import stickslip

    ids = _ids(html) | {i for page in html.glob("*.html") for i in re.findall(r'id="module-([^"]+)"', page.read_text())}
    for name in stickslip.__all__:
        if name == "__version__":
            continue
        obj = getattr(stickslip, name)
        if isinstance(obj, type(stickslip)):
            assert obj.__name__ in ids, f"the module stickslip.{name} has no page"
            continue
        entries = [i for i in ids if i.rpartition(".")[2] == name and _module_attribute(i) is obj]
        assert entries, f"stickslip.{name} ({obj.__module__}) is not documented"
    text = (DOCS / "api.rst").read_text()
    listed = re.findall(r"``(\w+)``", text.split(".. namespace-start")[1].split(".. namespace-end")[0])
    assert sorted(listed) == sorted(n for n in stickslip.__all__ if n != "__version__")


def test_the_docs_link_the_notebooks_and_the_how_tos(html):
    start = (html / "getting_started.html").read_text()
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        assert nb.name in start and list(html.glob(f"_downloads/*/{nb.name}")), nb.name
    howto = (html / "howto.html").read_text()
    for title in ("Derive a changed model", "Run a sweep on Dask", "Embed the C", "Read a report"):
        assert title in howto, title
    assert "stickslip_jacobian_dense" in howto  # the embedding example is included from examples/


@pytest.mark.parametrize("code", DOC_SNIPPETS, ids=lambda c: c.strip().splitlines()[0][:40])
def test_docs_snippet_runs(code, tmp_path):
    """Each Python example of the docs pages, in a fresh interpreter in an empty folder."""
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                          env={**os.environ, "MPLBACKEND": "Agg"}, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]


def test_the_readme_has_python_snippets():
    assert len(SNIPPETS) >= 1


@pytest.mark.parametrize("code", SNIPPETS, ids=lambda c: c.strip().splitlines()[0][:40])
def test_readme_snippet_runs(code, tmp_path):
    """Each ```python block of the README, as a reader would paste it (fresh interpreter, empty folder)."""
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                          env={**__import__("os").environ, "MPLBACKEND": "Agg"}, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
