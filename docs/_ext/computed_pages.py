"""Run the code behind the Analysis, Estimation and Comparison pages.

When the builder starts, each page's module (``analysis_page``,
``estimation_page``, ``comparison_page``) runs the package on the paper's
arm and writes the numbers, tables and figures the page shows into
``docs/generated/<page>/`` (see `page_data`).  The page includes
``generated/<page>/numbers.rst`` and quotes ``|name|``: no number on these
pages is typed in.

A number computed but not quoted, like a number quoted but not computed (a
docutils error), fails the build: the page and its module stay in step.
"""

from __future__ import annotations

import importlib
import re
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from sphinx.errors import ExtensionError
from sphinx.util import logging

__all__ = ["PAGES", "generate", "unused_numbers", "setup"]

#: The computed pages.
PAGES = ("analysis", "estimation", "comparison")

#: Pages computed in a separate process, alongside the others.
BACKGROUND = ("comparison",)

logger = logging.getLogger(__name__)


def unused_numbers(page_text, numbers_text):
    """Substitutions defined in ``numbers.rst`` that the page never quotes.

    Parameters
    ----------
    page_text : str
        The page's rst source.
    numbers_text : str
        Its generated ``numbers.rst``.

    Returns
    -------
    list of str
    """
    defined = re.findall(r"^\.\. \|([^|]+)\| replace::", numbers_text, re.M)
    return [name for name in defined if f"|{name}|" not in page_text]


def _generate_page(page, srcdir):
    """Run one page's module; returns the wall time [s]."""
    import matplotlib

    matplotlib.use("Agg")
    start = time.perf_counter()
    importlib.import_module(f"{page}_page").generate(srcdir)
    return time.perf_counter() - start


def _check_quoted(page, srcdir):
    numbers = (srcdir / "generated" / page / "numbers.rst").read_text(encoding="utf-8")
    unused = unused_numbers((srcdir / f"{page}.rst").read_text(encoding="utf-8"),
                            numbers)
    if unused:
        raise ExtensionError(f"{page}.rst quotes none of {unused}, which "
                             f"docs/_ext/{page}_page.py computes: quote or "
                             "drop them")


def generate(app):
    """Compute every page's data (``builder-inited``).

    The comparison study runs in a separate process (which spreads its runs
    over its own worker processes) while the other pages are computed here:
    on two cores the three take about the time of the longest.
    """
    srcdir = Path(app.srcdir)
    with ProcessPoolExecutor(max_workers=1) as pool:
        background = {page: pool.submit(_generate_page, page, srcdir)
                      for page in BACKGROUND}
        for page in PAGES:
            if page not in background:
                logger.info(f"computed the numbers of {page}.rst in "
                            f"{_generate_page(page, srcdir):.1f} s")
        for page, future in background.items():
            logger.info(f"computed the numbers of {page}.rst in "
                        f"{future.result():.1f} s (in parallel)")
    for page in PAGES:
        _check_quoted(page, srcdir)


def setup(app):
    """Compute the pages' data when the builder starts."""
    app.connect("builder-inited", generate)
    return {"version": "1.0", "parallel_read_safe": True,
            "parallel_write_safe": True}
