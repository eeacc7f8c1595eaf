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
from api_reference import api_sections, render_api_index, resolve  # noqa: E402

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
    """(name, object) of the API page, as autosummary reads and imports it."""
    lines = render_api_index().splitlines()
    entries = find_autosummary_in_lines(lines, filename=str(DOCS / "api" / "index.rst"))
    resolved = []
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
