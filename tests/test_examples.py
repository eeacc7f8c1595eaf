"""The gallery examples run, follow the gallery's conventions, and hold.

Every ``examples/plot_*.py`` is found at collection time, so an example
added later is covered without an edit here.  Each runs in a fresh Python
process with ``MPLBACKEND=Agg`` (as sphinx-gallery runs it, but without the
documentation build); an example asserts its own key result, so it passes
only if that result holds.
"""

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import tlfm

EXAMPLES_DIR = Path(__file__).resolve().parents[1] / "examples"
EXAMPLES = sorted(EXAMPLES_DIR.glob("plot_*.py"))


def test_the_gallery_has_examples_and_a_header():
    assert len(EXAMPLES) >= 6
    assert (EXAMPLES_DIR / "README.rst").is_file()


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_opens_with_a_title_and_ends_with_an_assertion(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docstring = ast.get_docstring(tree, clean=False)
    assert docstring, f"{path.name} has no module docstring"
    lines = docstring.strip("\n").splitlines()
    assert len(lines) >= 2 and re.fullmatch(r"=+", lines[1]), \
        f"{path.name}: the docstring must open with an rst title"
    assert len(lines[1]) == len(lines[0]), f"{path.name}: title underline length"
    assert isinstance(tree.body[-1], ast.Assert), \
        f"{path.name} must end by asserting its key result"


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(path, tmp_path):
    # The examples import the tlfm this test imported (installed or not).
    path_entries = [str(Path(tlfm.__file__).resolve().parents[1])]
    if os.environ.get("PYTHONPATH"):
        path_entries.append(os.environ["PYTHONPATH"])
    env = {**os.environ, "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join(path_entries)}
    result = subprocess.run([sys.executable, str(path)], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, (
        f"{path.name} exited with {result.returncode}\n"
        f"--- stdout ---\n{result.stdout[-3000:]}\n"
        f"--- stderr ---\n{result.stderr[-5000:]}")
