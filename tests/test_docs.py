"""The documentation covers the public API, and its docstrings are numpydoc.

* Every name of ``tlfm.__all__`` is an entry of the generated API reference,
  read back with autosummary's own parser and importer (what Sphinx will
  document), and the reference is in the site's table of contents.
* Every public docstring passes `numpydoc.validate.validate` with the
  checks of `CHECKS`; functions and classes of the reference also need an
  Examples section, and those examples run (`doctest`).
* The code shown on the narrative pages runs.

Docstrings of modules owned elsewhere that do not pass yet are listed in
`KNOWN_FAILURES` with the exact checks they fail; the test expects exactly
those failures (xfail), so a fix, or a new failure, makes it fail until the
list is updated.
"""

import doctest
import inspect
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from numpydoc.docscrape import get_doc_object
from numpydoc.validate import validate
from sphinx.ext.autosummary import import_by_name
from sphinx.ext.autosummary.generate import find_autosummary_in_lines

import tlfm

DOCS = Path(__file__).resolve().parents[1] / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
from api_reference import api_pages, api_sections, resolve  # noqa: E402

#: numpydoc checks every public docstring must pass: all, except
#:
#: * ES01 (extended summary) and SA01 (See Also): optional sections;
#: * SS05 (summary starts with an infinitive): summaries here name what is
#:   returned ("Mass matrix N(q) of eq (3)."), python-control style, and the
#:   check only looks for a trailing "s", so it flags every plural noun;
#: * RT03 (a description for each return value): a Returns entry may give
#:   the type alone when the summary says what is returned;
#: * EX01 (Examples): required of the functions and classes of the API
#:   reference (`test_api_objects_have_examples`), not of every method.
EXCLUDED_CHECKS = {"ES01", "SA01", "SS05", "RT03", "EX01"}

#: Docstrings in modules this documentation does not own, with the checks
#: they fail today (owner in the comment).  Keep exact: see the module doc.
#: Empty: every public docstring passes.
KNOWN_FAILURES = {}

#: Functions and classes of the reference without an Examples section yet,
#: owned elsewhere.  Empty: every one has examples.
KNOWN_WITHOUT_EXAMPLES = {}


# ----------------------------------------------------------------------
# The API reference
# ----------------------------------------------------------------------
def _reference_entries():
    """(name, object) of the API pages, as autosummary reads and imports them."""
    resolved = []
    for path, text in api_pages().items():
        entries = find_autosummary_in_lines(text.splitlines(),
                                            filename=str(DOCS / path))
        for entry in entries:
            name, obj, _, _ = import_by_name(entry.name)
            resolved.append((name, obj))
    return resolved


REFERENCE = _reference_entries()

#: The objects of the reference, as autosummary imports them.  numpydoc's
#: own import by name would find the module ``tlfm.plant`` (``tlfm.sampled``)
#: where the reference documents the function of that name.
REFERENCE_OBJECTS = dict(REFERENCE)


def _validate(name):
    """numpydoc's report on the docstring that the reference shows as ``name``."""
    obj = REFERENCE_OBJECTS.get(name)
    return validate(name if obj is None else get_doc_object(obj))


def test_every_exported_name_is_in_the_api_reference():
    documented = {name for name, _ in REFERENCE}
    missing = [n for n in tlfm.__all__ if f"tlfm.{n}" not in documented]
    assert not missing, f"tlfm.__all__ names missing from the API reference: {missing}"
    # ... documented under the short path users import it from, and once.
    objects = [id(obj) for _, obj in REFERENCE]
    assert len(objects) == len(set(objects))
    for name in tlfm.__all__:
        assert any(n == f"tlfm.{name}" and obj is getattr(tlfm, name)
                   for n, obj in REFERENCE)


def test_module_names_are_in_the_api_reference():
    # Public names that only a module's __all__ exports are there too.
    documented = {id(obj) for _, obj in REFERENCE}
    import tlfm.metrics
    for name in tlfm.metrics.__all__:
        assert id(getattr(tlfm.metrics, name)) in documented, name


def test_api_reference_is_in_the_table_of_contents():
    index = (DOCS / "index.rst").read_text()
    toctree = index[index.index(".. toctree::"):]
    assert re.search(r"^\s+api/index\s*$", toctree, re.M)
    assert re.search(r"^\s+auto_examples/index\s*$", toctree, re.M)


def test_sections_follow_the_modules():
    sections = api_sections()
    modules = [s.module for s in sections]
    assert len(modules) == len(set(modules))
    assert modules.index("tlfm.parameters") < modules.index("tlfm.scenarios")
    for sec in sections:
        for name in sec.names:
            obj = resolve(f"tlfm.{name}")
            if "." in name:
                # Listed by a module's own __all__: under that module.
                assert f"tlfm.{name}".startswith(sec.module + "."), (name, sec.module)
            elif inspect.isclass(obj) or inspect.isfunction(obj):
                # Exported by tlfm: under the module that defines it.
                assert obj.__module__ == sec.module, (name, sec.module)


# ----------------------------------------------------------------------
# numpydoc validation
# ----------------------------------------------------------------------
def _members(cls):
    """Public methods and properties a tlfm class defines (and __call__).

    An override without a docstring of its own shows (in Sphinx and in
    ``help``) the docstring of the method it overrides, which is validated
    where it is defined.
    """
    for name, value in vars(cls).items():
        if name.startswith("_") and name != "__call__":
            continue
        if isinstance(value, (staticmethod, classmethod)):
            value = value.__func__
        if not (isinstance(value, property) or inspect.isfunction(value)):
            continue
        inherited = any(name in vars(base) and getattr(base, name).__doc__
                        for base in cls.__mro__[1:])
        if value.__doc__ is None and inherited:
            continue
        yield name


def _validation_targets():
    targets = []
    for name, obj in REFERENCE:
        if inspect.isclass(obj):
            targets.append(name)
            targets += [f"{name}.{m}" for m in _members(obj)]
        elif callable(obj):
            targets.append(name)
    return targets


TARGETS = _validation_targets()


def _errors(name):
    return {code for code, _ in _validate(name)["errors"]} - EXCLUDED_CHECKS


def _compare(name, errors, known, what):
    unexpected, fixed = errors - known, known - errors
    assert not unexpected, (f"{name}: {what} {sorted(unexpected)}: "
                            + "; ".join(msg for code, msg in _validate(name)["errors"]
                                        if code in unexpected))
    assert not fixed, f"{name} now passes {sorted(fixed)}: update the known list"
    if known:
        pytest.xfail(f"{name}: {sorted(known)} (owned elsewhere)")


@pytest.mark.parametrize("name", TARGETS)
def test_docstring_passes_numpydoc_validation(name):
    _compare(name, _errors(name), KNOWN_FAILURES.get(name, set()),
             "numpydoc checks fail")


@pytest.mark.parametrize("name", [n for n, obj in REFERENCE
                                  if inspect.isclass(obj) or callable(obj)])
def test_api_objects_have_examples(name):
    has = {code for code, _ in _validate(name)["errors"]} & {"EX01"}
    _compare(name, has, KNOWN_WITHOUT_EXAMPLES.get(name, set()), "no Examples")


def test_validation_covers_methods():
    # The targets include methods and properties, not only the entries.
    assert "tlfm.TLFMModel.mass_matrix" in TARGETS
    assert "tlfm.ModeShapes.__call__" in TARGETS
    assert "tlfm.ModeShapes.n_modes" in TARGETS


def test_validation_reads_the_documented_objects():
    # ``tlfm.plant`` and ``tlfm.sampled`` name both a function and a module:
    # the reference documents the functions, so they are what is checked.
    for name in ("tlfm.plant", "tlfm.sampled"):
        assert _validate(name)["type"] == "function"
        assert REFERENCE_OBJECTS[name] is getattr(tlfm, name.split(".")[1])


@pytest.mark.parametrize("name", [n for n, obj in REFERENCE
                                  if inspect.isclass(obj) or callable(obj)])
def test_docstring_examples_run(name):
    obj = REFERENCE_OBJECTS[name]
    finder = doctest.DocTestFinder(recurse=inspect.isclass(obj))
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS
                                   | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in finder.find(obj, name, globs={"np": np}) if t.examples]
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} docstring example(s) of {name} failed"


# ----------------------------------------------------------------------
# Narrative pages
# ----------------------------------------------------------------------
def _python_blocks(page):
    text = (DOCS / page).read_text()
    blocks = re.findall(r"^\.\. code-block:: python\n\n((?:^(?:   .*)?\n)+)", text, re.M)
    return ["\n".join(line[3:] for line in block.splitlines()) for block in blocks]


def test_getting_started_code_runs(capsys):
    blocks = _python_blocks("getting_started.rst")
    assert blocks, "no python code block found on the page"
    for code in blocks:
        exec(compile(code, "getting_started.rst", "exec"), {})
    printed = capsys.readouterr().out.split()
    # The first simulation prints link 2's final tracking error [rad].
    assert abs(float(printed[-1])) < 1e-8


# ----------------------------------------------------------------------
# The API reference's pages and grouping
# ----------------------------------------------------------------------
def test_every_module_with_names_has_a_page_with_its_documentation():
    from api_reference import INDEX, _public_modules

    pages = api_pages()
    index = pages[INDEX]
    modules = _public_modules("tlfm")
    for sec in api_sections():
        page = pages[Path("api") / f"{sec.module}.rst"]
        # The module's docstring is shown (automodule), and its page is in a
        # captioned table of contents of the index (the grouped side bar).
        assert f".. automodule:: {sec.module}\n" in page
        assert re.search(rf"^   {re.escape(sec.module)}$", index, re.M), sec.module
    documented = {sec.module for sec in api_sections()}
    with_names = {m for m, mod in modules.items()
                  if m != "tlfm" and getattr(mod, "__all__", None)}
    # A module whose names all live elsewhere may have no page; none with
    # its own names is missing.
    own = {name for sec in api_sections() for name in sec.names}
    for m in with_names - documented:
        relative = m[len("tlfm."):]
        assert not any(n.startswith(relative + ".") for n in own), m
    assert index.count(":caption:") >= 5


def test_the_grouping_files_new_and_moved_modules_without_edits():
    from api_reference import GROUPS, OTHER, group_of

    captions = [g[0] for g in GROUPS]
    def caption(module):
        g = group_of(module)[0]
        return captions[g] if g < len(GROUPS) else OTHER
    # Subpackages the package may grow, and renamed modules, find their topic.
    assert caption("tlfm.controllers.backstepping") == "Control"
    assert caption("tlfm.analysis.linear") == "Analysis"
    assert caption("tlfm.studies.comparison") == "Studies"
    assert caption("tlfm.arm") == caption("tlfm.drives.motors") == "Model"
    assert caption("tlfm.loops.fused") == "Control"
    assert caption("tlfm.sampling") == "Estimation and sampled data"
    assert caption("tlfm.something_new") == OTHER
    # Within a topic, the prefixes' order, then the name.
    assert group_of("tlfm.parameters") < group_of("tlfm.modes") < group_of("tlfm.model")
    assert group_of("tlfm.controllers") < group_of("tlfm.controllers.backstepping")


def test_no_module_is_shadowed_by_a_package_attribute():
    # import tlfm.X as m must give the module: no function or class of the
    # package carries a module's name (tlfm.plant and tlfm.sampled once did),
    # and every module page declares its module.
    import importlib
    import pkgutil
    for info in pkgutil.walk_packages(tlfm.__path__, "tlfm."):
        if info.name.endswith("__main__"):
            continue                    # running it would run the command
        parent, _, leaf = info.name.rpartition(".")
        module = importlib.import_module(info.name)
        attribute = getattr(importlib.import_module(parent), leaf, module)
        assert attribute is module, info.name
    for path, page in api_pages().items():
        assert ":no-index:" not in page, path


def test_names_in_docstrings_resolve_as_python_resolves_them():
    from api_reference import _Documented, _python_candidates

    documented = _Documented()

    def meaning(target, contexts):
        return list(_python_candidates(target, contexts, documented))

    # A module-level name on the page of a function of that module.
    assert meaning("METRICS", ["tlfm", "tlfm.studies.comparison"]) == [
        ("internal", "tlfm.studies.comparison.METRICS")]
    # Any import path of an object links to where it is documented.
    assert meaning("tlfm.studies.ComparisonResult", ["tlfm"]) == [
        ("internal", "tlfm.ComparisonResult")]
    # A method, in the namespace of its class.
    assert meaning("mass_matrix", ["tlfm.TLFMModel", "tlfm.model"]) == [
        ("internal", "tlfm.TLFMModel.mass_matrix")]
    # Another project's object under its defining module's path.
    (kind, (obj, name)), = meaning("control.nlsys.NonlinearIOSystem", ["tlfm"])
    import control
    assert kind == "external" and obj is control.NonlinearIOSystem
    assert meaning("no_such_name", ["tlfm", "tlfm.studies.comparison"]) == []


# ----------------------------------------------------------------------
# Offline inventories
# ----------------------------------------------------------------------
def test_inventories_cover_the_names_the_docstrings_use():
    import offline_inventories as inv

    python = {e[0]: e for e in inv.inventory_entries("python")}
    assert python["concurrent.futures.Executor"][2] == \
        "library/concurrent.futures.html#concurrent.futures.Executor"
    filterpy = {e[0] for e in inv.inventory_entries("filterpy")}
    assert {"filterpy.kalman", "filterpy.kalman.update",
            "filterpy.kalman.predict"} <= filterpy
    control = {e[0]: e for e in inv.inventory_entries("control")}
    # The path autodoc writes for a base class, on the page of the public name.
    assert control["control.nlsys.NonlinearIOSystem"][2] == \
        control["control.NonlinearIOSystem"][2]
    aliases = inv.type_aliases(["control", "matplotlib"])
    # A role, not a bare name: numpydoc leaves a name mapped to itself plain.
    assert aliases["control.StateSpace"] == ":obj:`control.StateSpace`"
    assert aliases["matplotlib.figure.Figure"] == ":obj:`matplotlib.figure.Figure`"


# ----------------------------------------------------------------------
# The check of the built HTML for unlinked references
# ----------------------------------------------------------------------
def _targets():
    from html_links import Targets
    return Targets(["tlfm.plant", "tlfm.TLFMModel", "tlfm.metrics.iae",
                    "control.NonlinearIOSystem", "filterpy.kalman"])


def _page(body):
    return f"<html><body><article>{body}</article></body></html>"


def test_the_html_check_finds_unlinked_references():
    from html_links import unlinked_in_page

    targets = _targets()
    found = unlinked_in_page(_page(
        # A failed cross-reference ("Bases: ..."), found by its short name.
        '<p>Bases: <code class="xref py py-class docutils literal notranslate">'
        '<span class="pre">NonlinearIOSystem</span></code></p>'
        # A literal that names a documented object.
        '<p>see <code class="docutils literal notranslate"><span class="pre">'
        'filterpy.kalman</span></code></p>'
        # A type of a Returns list, plain text.
        '<dt><strong>sys</strong><span class="classifier">'
        'control.NonlinearIOSystem or None</span></dt>'), targets)
    assert [(f.kind, f.target) for f in found] == [
        ("reference", "control.NonlinearIOSystem"), ("literal", "filterpy.kalman"),
        ("type", "control.NonlinearIOSystem")]


def test_the_html_check_passes_links_code_and_names_without_target():
    from html_links import unlinked_in_page

    html = _page(
        '<a class="reference internal" href="x.html#tlfm.plant">'
        '<code class="xref py py-obj docutils literal notranslate">'
        '<span class="pre">tlfm.plant</span></code></a>'
        '<span class="classifier"><a href="y.html"><code>TLFMModel</code></a>, '
        'optional</span>'
        '<pre>tlfm.plant()  # code blocks are not read</pre>'
        '<code class="docutils literal notranslate">theta[i]</code>'
        '<code class="xref py py-obj docutils literal">no_target_here</code>'
        '<dt class="sig sig-object py"><code class="sig-prename">tlfm.</code>'
        '<code class="sig-name">plant</code></dt>')
    assert unlinked_in_page(html, _targets()) == []


def test_the_html_check_reads_a_built_site(tmp_path):
    # On a folder with objects.inv, as the build and the command line run it.
    import zlib

    from html_links import load_targets, main, unlinked_references

    body = "tlfm.plant py:function 1 api/tlfm.plant.html -\n"
    (tmp_path / "objects.inv").write_bytes(
        b"# Sphinx inventory version 2\n# Project: t\n# Version: 1\n"
        b"# The remainder of this file is compressed using zlib.\n"
        + zlib.compress(body.encode()))
    (tmp_path / "page.html").write_text(_page(
        '<code class="docutils literal notranslate">tlfm.plant</code>'))
    targets = load_targets([tmp_path / "objects.inv"])
    assert targets.names == {"tlfm.plant"}
    assert len(unlinked_references(tmp_path, targets)) == 1
    assert main([str(tmp_path)]) == 1
    (tmp_path / "page.html").write_text(_page(
        '<a href="api/tlfm.plant.html"><code>tlfm.plant</code></a>'))
    assert main([str(tmp_path)]) == 0


# ----------------------------------------------------------------------
# The cache of the computed pages
# ----------------------------------------------------------------------
def test_computed_pages_are_cached_by_the_content_of_their_code(tmp_path):
    from page_cache import CachedPage

    source = tmp_path / "src" / "module.py"
    source.parent.mkdir()
    source.write_text("VALUE = 1\n")
    out = tmp_path / "generated" / "page"
    runs = []

    def compute():
        runs.append(source.read_text())
        out.mkdir(parents=True, exist_ok=True)
        (out / "numbers.rst").write_text(f"computed from {source.read_text()}")

    def build():
        return CachedPage(out, [source], extra={"numpy": "1"}).run(compute)

    assert build() and len(runs) == 1            # first build computes
    assert not build() and len(runs) == 1        # nothing changed: reused
    source.write_text("VALUE = 2\n")             # the code changes
    assert build() and runs[-1] == "VALUE = 2\n"
    (out / "numbers.rst").unlink()               # an output is lost
    assert build() and len(runs) == 3
    (out / "numbers.rst").write_text("edited")   # an output is edited
    assert build() and len(runs) == 4
    assert not CachedPage(out, [source], extra={"numpy": "1"}).run(compute)
    # Other library versions are other inputs.
    assert CachedPage(out, [source], extra={"numpy": "2"}).run(compute)


def test_the_page_cache_covers_the_package_source():
    from computed_pages import PAGES, page_code
    from page_cache import package_files

    files = package_files()
    assert Path(tlfm.__file__).resolve() in files
    assert any(p.parent.name == "plotting" for p in files)
    for page in PAGES:
        code = page_code(page)
        assert set(files) <= set(code) and (DOCS / "_ext" / f"{page}_page.py") in code
    from reproduction import runs_cache
    assert set(files) <= set(runs_cache(DOCS).code)


def test_the_gallery_reruns_when_the_package_changes(tmp_path, monkeypatch):
    import page_cache

    gallery = tmp_path / "auto_examples" / "model"
    gallery.mkdir(parents=True)
    md5 = gallery / "plot_x.py.md5"
    md5.write_text("abc")
    package = {"key": "one"}
    monkeypatch.setattr(page_cache, "digest", lambda files, extra=None: package["key"])
    page_cache.invalidate_gallery(tmp_path / "auto_examples")
    md5.write_text("abc")                        # sphinx-gallery ran again
    assert not page_cache.invalidate_gallery(tmp_path / "auto_examples")
    assert md5.exists()                          # same package: kept
    package["key"] = "two"
    assert page_cache.invalidate_gallery(tmp_path / "auto_examples")
    assert not md5.exists()                      # changed package: rerun


# ----------------------------------------------------------------------
# The reproduction page: claims typeset with units
# ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def short_claims():
    from tlfm.studies.reproduce import paper_claims, paper_metrics, run_paper_variant

    run = run_paper_variant("table2", tlfm.paper_scenario(t_final=2.0), step=2e-3)
    metrics = paper_metrics(run)
    metrics["claims"] = paper_claims(run, metrics)
    return {"table2": metrics, "no_joint_damping": metrics}


def test_every_claim_is_typeset_with_math_and_units(short_claims):
    from reproduction import CLAIM_TEXT, claims_rst, explanation_rst, numbers_rst

    warnings = []
    table = claims_rst(short_claims, warnings.append)
    numbers = numbers_rst(short_claims, warnings.append)
    assert warnings == []
    claims = short_claims["table2"]["claims"]
    assert {c["key"] for c in claims} == set(CLAIM_TEXT)
    for claim in claims:
        text = explanation_rst(claim)
        # No ASCII math of the command's text is left.
        for ascii_math in ("|theta_d - theta|", "N22^-1", "exp(-", "dtheta_"):
            assert ascii_math not in text, (claim["key"], ascii_math)
    torque = next(c for c in claims if c["key"] == "torque")
    peak = torque["values"]["peak"]
    assert f"{peak:.3g}" in explanation_rst(torque)
    assert r"\mathrm{N\,m}" in table and r"\mathrm{rad}" in table
    assert re.search(r"^\.\. \|final_error_1\| replace:: :math:`[0-9.]+"
                     r"( \\times 10\^\{-\d+\})?\\ \\mathrm\{rad\}`$", numbers, re.M)


def test_a_claim_without_typeset_text_is_reported(short_claims):
    from reproduction import claims_rst

    results = {"table2": dict(short_claims["table2"])}
    results["table2"]["claims"] = [dict(short_claims["table2"]["claims"][0],
                                        key="a_new_claim")]
    warnings = []
    table = claims_rst(results, warnings.append)
    assert warnings and "a_new_claim" in warnings[0]
    assert "oint tracking is achieved within 2 s" in table    # shown as printed


def test_the_documented_normalisation_of_tip_body_shapes_holds():
    # modes.py and the README: clamped-mass shapes have unit integral of
    # phi^2, are orthogonal in the inner product with the tip body, and
    # differ from De Luca & Siciliano's (unit modal mass with the tip body)
    # by a factor per mode; clamped-free shapes are theirs.
    from tlfm.modes import mode_shapes

    mu, sigma, iota = 0.7, 0.05, 0.01
    shapes = mode_shapes(3, mu, sigma, iota)
    i = shapes.integrals
    v, d = i.tip_value, i.tip_slope
    g = (i.mass + mu * np.outer(v, v) + sigma * (np.outer(v, d) + np.outer(d, v))
         + iota * np.outer(d, d))
    assert np.allclose(np.diag(i.mass), 1.0, atol=1e-12)
    assert np.abs(i.mass - np.diag(np.diag(i.mass))).max() > 0.1
    assert np.allclose(g, np.diag(np.diag(g)), atol=1e-9)
    assert np.all(np.diag(g) > 1.0)
    scaled = 1 / np.sqrt(np.diag(g))           # De Luca & Siciliano's shapes
    assert np.allclose(scaled[:, None] * g * scaled[None, :], np.eye(3), atol=1e-9)
    free = mode_shapes(3).integrals
    assert np.allclose(free.mass, np.eye(3), atol=1e-12)


def test_the_built_site_has_no_unlinked_references():
    # The build runs this check itself (docs/_ext/html_links.py, a warning,
    # hence an error under -W); here it runs on the last local build, if any.
    from html_links import inventory_files, load_targets, unlinked_references

    site = DOCS / "_build" / "html"
    if not (site / "objects.inv").is_file():
        pytest.skip("no built site in docs/_build/html")
    found = unlinked_references(site, load_targets(inventory_files(site)))
    assert not found, "\n".join(map(str, found[:20]))


def test_the_rig_model_page_tells_a_gear_ripple_from_a_free_oscillation():
    # The page's reading of the drives' 35 Hz line: a current locked to
    # twice the motor's angle (a ripple of the gears) is all explained by
    # the harmonics; a line of its own near 35 Hz, beside the same motion,
    # is below the share the page calls locked.
    from rig_model_page import LINE_BAND, LOCK_SHARE, _locked_share

    from tlfm.recordings import Recording

    t = np.arange(0.0, 2.0, 0.002)
    spans = [(0.3, 1.8)]
    accel = 0.4 / (spans[0][1] - spans[0][0])
    theta = (1.0 - accel * spans[0][0]) * t + accel * t ** 2 / 2   # 1.0-1.4 rad/s
    kg = tlfm.TLFMParameters.quanser_2dsfl().Kg1
    # twice a motor's turn sweeps 32-45 Hz over the span, inside the band read
    assert LINE_BAND[0] < 2 * kg * 1.0 / (2 * np.pi) < 2 * kg * 1.4 / (2 * np.pi) < LINE_BAND[1]
    ripple = 0.02 * np.sin(2 * kg * theta + 0.3)
    rec = Recording(t, {"theta[0]": theta, "i_m[0]": ripple})
    assert _locked_share(rec, 0, spans) > 0.99
    for f in (31.0, 35.0, 40.0):
        rec = Recording(t, {"theta[0]": theta, "i_m[0]": 0.02 * np.sin(2 * np.pi * f * t)})
        assert _locked_share(rec, 0, spans) < LOCK_SHARE, f


def test_the_rig_model_page_reads_like_moves_peaks_and_their_directions():
    # A run of four moves of stage 1, up, down, up, down, whose current
    # peaks are set by construction: 0.75 and 0.74 A up, 0.68 and 0.69 A
    # down, with a 31 Hz ringing laid down alike in like moves.  The model's
    # run peaks at 0.64 A each way.
    from rig_model_page import DIRECTION_SHARE, _direction_sentence, _like_moves, _repeat_sentence

    from conftest import smooth_steps
    from tlfm.recordings import Recording, excess_by_direction

    dt, duration = 0.002, 0.8
    t = np.arange(0.0, 16.0, dt)
    starts = (1.0, 5.0, 9.0, 13.0)
    ref = smooth_steps(t, starts, (-0.4, 0.4, -0.4, 0.4, -0.4), duration)

    def current(peaks, ring):
        out = np.zeros(t.size)
        for t0, peak, sign in zip(starts, peaks, (1, -1, 1, -1)):
            tau = t - t0
            bump = np.where((tau > 0) & (tau < duration), np.sin(np.pi * tau / duration) ** 2, 0)
            line = ring * np.where(tau > 0, np.exp(-6 * tau) * np.sin(2 * np.pi * 31 * tau), 0)
            out += sign * (peak * bump + line * (tau < duration))
        return out
    rig = Recording(t, {"theta_ref[0]": ref, "i_m[0]": current((0.75, 0.68, 0.74, 0.69),
                                                                 0.01)})
    model = Recording(t, {"theta_ref[0]": ref, "i_m[0]": current((0.64,) * 4, 0.0)})
    like = _like_moves(rig, model, 0)
    # each pair's line, band-passed, is the same ringing: it repeats (but for
    # what the two bumps, of unlike sizes, leak into the band); the moves
    # down ring it with its sign changed
    assert like["line"] == pytest.approx([1.0, 1.0], abs=1e-4)
    assert like["opposite"] == pytest.approx([-1.0] * 4, abs=1e-4)
    said = _repeat_sentence({"unit": {"like": {"i_m[0]": like}}}, "i_m[0]")
    assert re.search(r"Between opposite moves \(the same move back\) it correlates at "
                     r"-1\.0+ on unit, changing sign: odd in the move's direction",
                     said.replace("−", "-"))
    # a line alike both ways, or of no sign: said so, not called odd
    for values, way in (([0.9, 0.8], "keeping its sign"), ([-0.6, 0.1], "no sign of its own")):
        said = _repeat_sentence({"unit": {"like": {"i_m[0]": {**like, "opposite": values}}}},
                                "i_m[0]")
        assert way in said and "odd" not in said
    # the peaks, within the ringing's share of them (at most 0.01 A)
    assert like["up"][0] == pytest.approx(0.745, abs=0.011)
    assert like["down"][0] == pytest.approx(0.685, abs=0.011)
    assert like["up"][1] == like["down"][1] == pytest.approx(0.64, abs=1e-12)
    assert like["spread"] == pytest.approx(0.01 / 0.75, abs=0.011 / 0.68)
    excess = excess_by_direction(rig, model, "i_m[0]")
    # in the moves, the rig's bump less the model's: the mean of sin^2 is 1/2
    # (the ringing's mean over a move is below 0.01 / (6 * 0.8) A)
    assert excess.up == pytest.approx(np.mean([0.75, 0.74]) * 0.5 - 0.32, abs=2e-3)
    assert excess.down == pytest.approx(-(np.mean([0.68, 0.69]) * 0.5 - 0.32), abs=2e-3)
    assert excess.holds == pytest.approx(0.0, abs=1e-12)
    unit = {"like": {"i_m[0]": like}, "excess": {"i_m[0]": excess},
            "params": tlfm.TLFMParameters.quanser_2dsfl(), "free": ()}
    said = _direction_sentence({"unit": unit}, "i_m[0]")
    assert "holds; the fitted steady torque on joint 1, 0 N m, is 0 mA of its current" in said
    # a fitted asymmetry is named with the levels it makes each way
    unit = {**unit, "params": unit["params"].replace(coulomb1=1.0, coulomb_skew1=0.06),
            "free": ("coulomb1", "coulomb_skew1")}
    assert ("the fitted asymmetry of joint 1's friction, 0.060, makes it 106 % of its "
            "level forward and 94 % backward; the fitted steady torque"
            in _direction_sentence({"unit": unit}, "i_m[0]"))
    up, down = (f"{like[way][0]:.3f}" for way in ("up", "down"))
    assert f"on unit {up} A in the moves up and {down} A in the moves down" in said
    assert "(the model's 0.640 and 0.640 A, 0 %)" in said
    # alike both ways on the rig: nothing to say
    rig = Recording(t, {"theta_ref[0]": ref, "i_m[0]": current((0.75,) * 4, 0.01)})
    like = _like_moves(rig, model, 0)
    assert abs(like["up"][0] - like["down"][0]) < DIRECTION_SHARE * like["up"][0]
    unit = {"like": {"i_m[0]": like},
            "excess": {"i_m[0]": excess_by_direction(rig, model, "i_m[0]")},
            "params": tlfm.TLFMParameters.quanser_2dsfl(), "free": ()}
    assert _direction_sentence({"unit": unit}, "i_m[0]") == ""


def test_the_rig_model_page_says_a_lighter_drive_rings_only_where_it_does():
    # Made-up findings: the rig's line against the model's and against the
    # two arms with drive 1 as light as the data sheet's (`_lighter_drives`).
    from rig_model_page import _lighter_sentence

    def unit(rig, light, sheet, bare=0.0034, ratio=0.30, light_ratio=0.37):
        def line(model):
            return {"i_m[0]": {"moves": (rig, model)}}
        return {"line": line(0.001), "ratios": {"i_m[0]": ratio},
                "lighter": {"drive": {"line": line(light), "ratios": {"i_m[0]": light_ratio}},
                            "friction": {"line": line(sheet), "ratios": {}},
                            "sheet": {"line": line(bare), "ratios": {}}}}
    rings = _lighter_sentence({"unit": unit(0.030, 0.0085, 0.024)}, "i_m[0]")
    assert "on unit 8.5 mA on the reading" in rings
    assert "and 24 mA on the data sheet's arm with the reading's joint friction, 3.4 mA" in rings
    assert "(the rig's 30 mA, the reading's 1.0)" in rings
    assert "the joints' slips, as the readings fit them, ring the loop of a drive" in rings
    assert "a reading rings less than the rig" in rings
    assert "goes from 0.30 to 0.37 on unit." in rings
    # as loud without the friction: the slips are not named
    bare = _lighter_sentence({"unit": unit(0.030, 0.0085, 0.024, bare=0.02)}, "i_m[0]")
    assert "slips" not in bare and "the loop of a drive that light rings" in bare
    # neither arm reaches half the rig's line: said so, with no cause claimed
    quiet = _lighter_sentence({"unit": unit(0.030, 0.003, 0.003)}, "i_m[0]")
    assert quiet.endswith("a lighter drive 1 does not ring drive 1 there.")
    assert "slips" not in quiet
    # one unit rings and another does not: the numbers only
    mixed = _lighter_sentence({"a": unit(0.030, 0.0085, 0.024),
                               "b": unit(0.030, 0.003, 0.003)}, "i_m[0]")
    assert mixed.endswith("the reading's 1.0).")


def test_the_rig_model_page_says_link_1_rings_at_the_line_only_where_it_does():
    # Made-up spectra: the rig's gauge 1 with a peak in the line's band (a
    # hundredfold at 35 Hz over the model's flat density), beside drive 1's line.
    from rig_model_page import LINE_BAND, LINE_RESOLUTION, _line_band_sentence

    from tlfm.recordings import Spectrum

    f = np.arange(0.0, 250.0, 0.25)

    def unit(peak, line, modes=()):
        rig = 1.0 + 99.0 * np.exp(-((f - peak) / 0.5) ** 2)
        model = np.ones_like(f)
        return {"spectra": {"rig": {"gauge[0]": Spectrum(f, rig, "gauge[0]")},
                            "model": {"gauge[0]": Spectrum(f, model, "gauge[0]")},
                            "line_modes": list(modes)},
                "line": {"i_m[0]": {"frequency": line}}}
    # the variance ratio in the band: (width + 99 * 0.5 * sqrt(pi)) / width
    width = LINE_BAND[1] - LINE_BAND[0]
    ratio = (width + 99.0 * 0.5 * np.sqrt(np.pi)) / width
    said = _line_band_sentence({"unit": unit(35.0, 35.0 + 0.4 * LINE_RESOLUTION)})
    assert f"on unit at 35.0 Hz, with {ratio:.2g} times the fitted reading's" in said
    assert "the rig's link 1 rings at the drives' line" in said
    # a peak further from the line than half its resolution: not at the line
    far = _line_band_sentence({"unit": unit(35.0, 35.0 + 0.6 * LINE_RESOLUTION)})
    assert "rings at the drives' line" not in far and "peaks away from drive 1's line" in far
    # a reading with a mode in the band: named, and link 1 not said to lack it
    moded = _line_band_sentence({"unit": unit(35.0, 35.0, modes=(33.0,))})
    assert "the fitted reading's modes there with the hubs clamped lie on unit at 33.0 Hz" \
        in moded and "no mode" not in moded
    # drive 1's bullet says so where the rig's line beats the model's
    from rig_model_page import _line_cause

    def finding(modes=()):
        return {**unit(35.0, 35.0, modes), "params": tlfm.TLFMParameters.quanser_2dsfl(),
                "line": {"i_m[0]": {"moves": (0.030, 0.001), "frequency": 35.0}}}
    cause = _line_cause({"unit": finding()}, "i_m[0]")
    assert "So does the rig's link 1: its gauge 1 peaks at 35.0 Hz on unit" in cause
    assert "What excites it in the moves, these runs do not tell" in cause
    cause = _line_cause({"unit": finding(modes=(33.0,))}, "i_m[0]")
    assert "link 1" not in cause
    assert "What the moves excite there and the model lacks, these runs do not tell" in cause
