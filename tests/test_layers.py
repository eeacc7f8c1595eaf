"""The package's layers: each module imports only from its layer and those below.

The layers are the design's (base, core, blocks, laws, analysis,
estimation, loops, plotting, scenarios, recordings, studies, cli), with the private helpers
(validation, names, labels, files, tables, the version), `tlfm.metrics` and
the compiled core's kernels (``tlfm._compiled``: arrays in, arrays out) in
the base layer under all of them; ``tlfm.output_feedback``, the earlier name of
``tlfm.scenarios.output_feedback``, is in the scenarios layer with it.  Every
``import`` and ``from ... import`` of every module is read
from its source (also those inside functions), so that an upward import or
an import cycle fails here whether or not it runs at import time.
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: Layer of each module prefix, lowest first (the longest prefix applies).
LAYERS = {
    "tlfm._validation": 0, "tlfm._names": 0, "tlfm._linalg": 0, "tlfm._files": 0,
    "tlfm._tables": 0, "tlfm.readings": 0, "tlfm._integrate": 0, "tlfm.metrics": 0, "tlfm._algebra": 0,
    "tlfm._compiled": 0, "tlfm._labels": 0, "tlfm._version": 0, "tlfm._moves": 0,
    "tlfm._compat": 1,
    "tlfm.parameters": 1, "tlfm.modes": 1, "tlfm._dynamics": 1, "tlfm._kinematics": 1,
    "tlfm._rest": 1, "tlfm._energy": 1,
    "tlfm.model": 1, "tlfm.uncertainty": 1,
    "tlfm.arm": 2, "tlfm.projection": 2, "tlfm.drives": 2, "tlfm.trajectories": 2, "tlfm.signals": 2,
    "tlfm.sampling": 2, "tlfm.shapers": 2, "tlfm.references": 2,
    "tlfm.controllers": 3,
    "tlfm.analysis": 4,
    "tlfm.estimation": 5,
    "tlfm.loops": 6,
    "tlfm.plotting": 7,
    "tlfm.scenarios": 8, "tlfm.output_feedback": 8,
    "tlfm.recordings": 9,
    "tlfm.studies": 10,
    "tlfm.cli": 11, "tlfm.__main__": 11,
}
NAMES = ("base", "core", "blocks", "laws", "analysis", "estimation", "loops",
         "plotting", "scenarios", "recordings", "studies", "cli")


def _module_name(path, src=SRC):
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _layer(name):
    matches = [p for p in LAYERS if name == p or name.startswith(p + ".")]
    return LAYERS[max(matches, key=len)] if matches else None


def _imports(path, src=SRC):
    """The tlfm modules (or module.name) that ``path`` imports."""
    name = _module_name(path, src)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names if a.name.split(".")[0] == "tlfm")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "tlfm":
                continue
            if target == "tlfm":
                # ``from . import x`` in a top-level module imports tlfm.x.
                yield from (f"tlfm.{a.name}" for a in node.names)
            else:
                yield target


def _upward(path, src=SRC):
    """What ``path`` imports from layers above its own."""
    name = _module_name(path, src)
    own = _layer(name)
    found = []
    for target in _imports(path, src):
        layer = _layer(target)
        if layer is None:
            found.append(f"{target} (no layer)")
        elif layer > own:
            found.append(f"{target} ({NAMES[layer]})")
    return found


MODULES = sorted((SRC / "tlfm").rglob("*.py"))


def test_every_module_has_a_layer():
    missing = [_module_name(p) for p in MODULES
               if _module_name(p) != "tlfm" and _layer(_module_name(p)) is None]
    assert not missing, f"modules without a layer in LAYERS: {missing}"


@pytest.mark.parametrize("path", [p for p in MODULES if _module_name(p) != "tlfm"],
                         ids=_module_name)
def test_no_module_imports_from_a_higher_layer(path):
    # (The package root, which re-exports every layer, is left out.)
    upward = _upward(path)
    name = _module_name(path)
    assert not upward, f"{name} ({NAMES[_layer(name)]}) imports from above: {upward}"


def test_the_check_sees_upward_imports(tmp_path):
    package = tmp_path / "tlfm"
    (package / "controllers").mkdir(parents=True)
    model = package / "model.py"
    model.write_text("from .studies import run_comparison\n"
                     "def f():\n    from . import loops\n"
                     "from .parameters import TLFMParameters\n")
    law = package / "controllers" / "pd.py"
    law.write_text("import tlfm.estimation.kalman\nfrom ..model import TLFMModel\n")
    assert _upward(model, tmp_path) == ["tlfm.studies (studies)", "tlfm.loops (loops)"]
    assert _upward(law, tmp_path) == ["tlfm.estimation.kalman (estimation)"]


# ----------------------------------------------------------------------
# No import cycle among the package's modules
# ----------------------------------------------------------------------
def _import_graph(src=SRC):
    """Each module and the package modules it imports (``from m import x``
    counts as importing ``m.x`` when that is a module, else ``m``)."""
    modules = {_module_name(p, src): p for p in (src / "tlfm").rglob("*.py")}

    def module_of(target):
        while target and target not in modules:
            target = target.rpartition(".")[0]
        return target

    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                deps |= {module_of(a.name) for a in node.names
                         if a.name.split(".")[0] == "tlfm"}
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target.split(".")[0] != "tlfm":
                    continue
                for alias in node.names:
                    full = f"{target}.{alias.name}"
                    deps.add(full if full in modules else module_of(target))
        deps.discard(name)
        graph[name] = deps
    return graph


def _cycles(graph):
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
                on_stack.discard(component[-1])
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle_among_the_packages_modules():
    cycles = _cycles(_import_graph())
    assert not cycles, f"import cycles (imports inside functions count): {cycles}"


def test_no_module_imports_the_package_root():
    # The root re-exports every layer: importing it from a module below
    # would close a cycle through everything.
    graph = _import_graph()
    importers = sorted(m for m, deps in graph.items() if "tlfm" in deps and m != "tlfm")
    assert not importers, f"modules importing the package root: {importers}"


def test_the_cycle_check_sees_cycles_through_function_imports(tmp_path):
    package = tmp_path / "tlfm"
    (package / "loops").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "loops" / "__init__.py").write_text("from .fused import Loop\n")
    (package / "loops" / "fused.py").write_text("from .bridge import kernel\n")
    (package / "loops" / "bridge.py").write_text(
        "def warm():\n    from .fused import Loop\n")
    (package / "model.py").write_text("from . import loops\n")
    graph = _import_graph(tmp_path)
    assert graph["tlfm.loops.bridge"] == {"tlfm.loops.fused"}
    assert _cycles(graph) == [["tlfm.loops.bridge", "tlfm.loops.fused"]]


# ----------------------------------------------------------------------
# Modules talk through public names: no ``other._private`` reach
# ----------------------------------------------------------------------
#: Private names that are public API (of named tuples).
PUBLIC_UNDERSCORED = {"_replace", "_asdict", "_fields", "_make"}


#: The package's private modules, which its other modules may import.
PRIVATE_MODULES = {p.stem if p.is_file() else p.name
                   for p in (SRC / "tlfm").rglob("_*")
                   if (p.is_dir() and p.name != "__pycache__") or p.suffix == ".py"}


def _private(name):
    return name.startswith("_") and not name.startswith("__")


def _private_reaches(path):
    """``x._name`` in ``path`` where ``x`` is not the object itself.

    ``self._x``, ``cls._x`` and ``super()._x`` are the object's own; any
    other private attribute belongs to another object or module.
    python-control's private simulation hooks are overridden (not reached)
    by `tlfm._compat`, the one place that knows them.
    """
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            # ``from .m import _name``, unless ``_name`` is a module of the
            # package's own (``from . import _compiled``)
            found += [f"line {node.lineno}: from {node.module} import {a.name}"
                      for a in node.names if _private(a.name)
                      and a.name not in PRIVATE_MODULES]
            continue
        if not (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                and not node.attr.startswith("__")
                and node.attr not in PUBLIC_UNDERSCORED):
            continue
        owner = node.value
        if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
            continue
        if (isinstance(owner, ast.Call) and isinstance(owner.func, ast.Name)
                and owner.func.id == "super"):
            continue
        found.append(f"line {node.lineno}: {ast.unparse(node)}")
    return found


@pytest.mark.parametrize("path", sorted((SRC / "tlfm").rglob("*.py")), ids=_module_name)
def test_no_module_reaches_into_another_objects_private_names(path):
    reaches = _private_reaches(path)
    assert not reaches, f"{_module_name(path)} reaches private names: {reaches}"


def test_the_check_sees_private_reaches(tmp_path):
    source = tmp_path / "m.py"
    source.write_text("from . import _validation\nfrom .model import _PADE, expm\n"
                      "class A:\n    def f(self, other):\n"
                      "        self._own(); super()._base()\n"
                      "        return other._state(1), model._K, x._asdict(), y.__len__()\n")
    assert sorted(_private_reaches(source)) == [
        "line 2: from model import _PADE", "line 6: model._K", "line 6: other._state"]
