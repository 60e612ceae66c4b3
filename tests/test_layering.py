"""The layering of ``framework/`` (DESIGN.md, section Layers), checked on the source.

Every module under ``framework/`` is parsed (never imported) and every import statement in
it, at module level or inside a function, is mapped to the module it loads. The rules:

(a) ``mantra.interfaces.*`` imports only ``mantra.geometry``, ``mantra.kinematics``,
    ``mantra.errors``, ``mantra.component``, ``mantra.npz_file`` (and other interfaces);
(b) ``mantra.geometry`` imports only geometry, errors, component; ``mantra.kinematics``
    only kinematics, geometry, errors, component;
(c) no framework module imports ``mantra.plugins.*`` (the kernel reaches plugins through
    ``mantra.registry`` only);
(d) the graph of module-level imports (the ones run at import time, not those inside
    functions or under ``if TYPE_CHECKING``) has no cycle, except registry <-> plugin
    manager;
(e) nothing below the top layer (``cli``, ``eval``, ``bench``, ``ros``: the ROS 2 node and
    the bag reader, which only the CLI imports) imports it.

Failures name the module, the line and the import.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

FRAMEWORK = Path(__file__).resolve().parents[1] / "framework"

#: where each rule allows a layer to import from (module prefixes, "mantra." omitted)
ALLOWED = {
    "interfaces": ("interfaces", "geometry", "kinematics", "errors", "component", "npz_file"),
    "geometry": ("geometry", "errors", "component"),
    "kinematics": ("kinematics", "geometry", "errors", "component"),
}
TOP = ("cli", "eval", "bench", "ros")
#: the one cycle the design allows: the registry loads plugins through the plugin manager
ALLOWED_CYCLES = {frozenset({"mantra.registry", "mantra.plugin_manager"})}

#: violations in modules that part B of issue 9 restructures (objects, eval, bench, sensors,
#: the backend interface); removed when layer-b lands. Entries: (rule, module, imported).
KNOWN_VIOLATIONS_PART_B: set[tuple[str, str, str]] = set()


@dataclass(frozen=True)
class Import:
    module: str    # importing module
    target: str    # imported mantra module
    line: int
    text: str      # the statement as written
    runtime: bool  # executed when the module is imported (not in a function/TYPE_CHECKING)

    def describe(self) -> str:
        rel = self.module.replace("mantra.", "", 1).replace(".", "/")
        return f"{self.module} (framework/{rel}.py:{self.line}): {self.text!r}"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(FRAMEWORK).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(["mantra", *parts])


MODULES = {module_name(p): p for p in sorted(FRAMEWORK.rglob("*.py"))}
PACKAGES = {module_name(p) for p in FRAMEWORK.rglob("__init__.py")}


def _is_module(name: str) -> bool:
    if name in MODULES:
        return True
    if name.startswith("mantra.plugins"):  # plugins/ installs as mantra.plugins
        rel = name.split(".")[2:]
        base = FRAMEWORK.parent / "plugins" / Path(*rel) if rel else FRAMEWORK.parent / "plugins"
        return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()
    return False


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if node.level:
        pkg = module if module in PACKAGES else module.rsplit(".", 1)[0]
        for _ in range(node.level - 1):
            pkg = pkg.rsplit(".", 1)[0]
        return f"{pkg}.{node.module}" if node.module else pkg
    return node.module or ""


def _type_checking_lines(tree: ast.Module) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for sub in node.body:
                lines.update(range(sub.lineno, (sub.end_lineno or sub.lineno) + 1))
    return lines


def imports_of(module: str, path: Path) -> list[Import]:
    """Every import of a ``mantra`` module in ``path`` (any depth), resolved to modules."""
    src = path.read_text()
    tree = ast.parse(src)
    in_function: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            in_function.update(range(node.lineno, (node.end_lineno or node.lineno) + 1))
    lazy = in_function | _type_checking_lines(tree)
    out: list[Import] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, node)
            # `from pkg import sub` loads the submodule pkg.sub when there is one
            targets = [f"{base}.{a.name}" if _is_module(f"{base}.{a.name}") else base
                       for a in node.names]
        else:
            continue
        text = ast.get_source_segment(src, node) or ast.unparse(node)
        for t in dict.fromkeys(targets):
            if t == "mantra" or t.startswith("mantra."):
                out.append(Import(module, t, node.lineno, " ".join(text.split()),
                                  node.lineno not in lazy))
    return out


ALL_IMPORTS = [imp for name, path in MODULES.items() for imp in imports_of(name, path)]


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _within(target: str, prefixes: tuple[str, ...]) -> bool:
    return any(target == f"mantra.{p}" or target.startswith(f"mantra.{p}.") for p in prefixes)


def import_cycles(imports: list[Import]) -> list[list[str]]:
    """Strongly connected components (more than one module) of the runtime import graph."""
    graph: dict[str, set[str]] = {}
    for imp in imports:
        graph.setdefault(imp.module, set())
    for imp in imports:
        if imp.runtime and imp.target in graph and imp.target != imp.module:
            graph[imp.module].add(imp.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:  # Tarjan
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def violations(imports: list[Import] = ALL_IMPORTS) -> dict[tuple[str, str, str], list[str]]:
    """``{(rule, module, imported): [descriptions]}`` of every broken rule."""
    found: dict[tuple[str, str, str], list[str]] = {}

    def add(rule: str, imp: Import, why: str) -> None:
        found.setdefault((rule, imp.module, imp.target), []).append(f"{imp.describe()} {why}")

    for imp in imports:
        layer = _layer(imp.module)
        if layer in ALLOWED and not _within(imp.target, ALLOWED[layer]):
            allowed = ", ".join(f"mantra.{p}" for p in ALLOWED[layer])
            add("a" if layer == "interfaces" else "b", imp,
                f"imports {imp.target}; mantra.{layer} may import only {allowed}")
        if _within(imp.target, ("plugins",)):
            add("c", imp, f"imports the plugin {imp.target}; get components through "
                          "mantra.registry.get(kind, name)")
        if _within(imp.target, TOP) and layer not in TOP:
            add("e", imp, f"imports {imp.target} of the top layer (cli/eval/bench/ros); "
                          "nothing below it may")
    for comp in import_cycles(imports):
        if frozenset(comp) in ALLOWED_CYCLES:
            continue
        members = set(comp)
        edges = [imp for imp in imports
                 if imp.runtime and imp.module in members and imp.target in members]
        key = ("d", " <-> ".join(comp), "")
        found[key] = [f"import cycle between {', '.join(comp)}:"] + [
            f"  {e.describe()}" for e in edges]
    return found


def test_every_framework_module_is_parsed():
    assert "mantra.interfaces.hand" in MODULES and "mantra.geometry.se3" in MODULES
    assert any(imp.module == "mantra.interfaces.expert" for imp in ALL_IMPORTS)


@pytest.mark.parametrize("rule", ["a", "b", "c", "d", "e"])
def test_layering_rule(rule):
    new = {k: v for k, v in violations().items()
           if k[0] == rule and k not in KNOWN_VIOLATIONS_PART_B}
    assert not new, f"rule ({rule}) of the layering (tests/test_layering.py docstring) is " \
        "broken:\n" + "\n".join(line for v in new.values() for line in v)


def test_known_violations_still_occur():
    """A known violation that no longer occurs must be removed from the list."""
    stale = KNOWN_VIOLATIONS_PART_B - set(violations())
    assert not stale, ("these KNOWN_VIOLATIONS_PART_B entries no longer occur; remove them: "
                       f"{sorted(stale)}")


def test_the_checker_catches_each_kind_of_violation(tmp_path):
    """The rules fire on hand-written bad imports (so the checks above can fail)."""
    src = ("from mantra.grasp.synthesis import Grasp\n"
           "def f():\n    from mantra.plugins.hands import wsg50\n")
    p = tmp_path / "m.py"
    p.write_text(src)
    got = imports_of("mantra.interfaces.fake", p)
    assert [(i.target, i.line, i.runtime) for i in got] == [
        ("mantra.grasp.synthesis", 1, True), ("mantra.plugins.hands.wsg50", 3, False)]
    assert not _within("mantra.grasp.synthesis", ALLOWED["interfaces"])
    assert _within("mantra.plugins.hands.wsg50", ("plugins",))
    assert not _within("mantra.geometryx", ("geometry",))


def test_the_checker_reports_each_rule():
    """Synthetic imports break each rule once; the report names module, line and import."""
    def imp(module: str, target: str, runtime: bool = True) -> Import:
        return Import(module, target, 7, f"import {target}", runtime)

    bad = [imp("mantra.interfaces.hand", "mantra.grasp.synthesis"),
           imp("mantra.geometry.se3", "mantra.kinematics.tree"),
           imp("mantra.kinematics.tree", "mantra.interfaces.hand", runtime=False),
           imp("mantra.grasp.synthesis", "mantra.plugins.hands.wsg50"),
           imp("mantra.grasp.synthesis", "mantra.eval.campaign"),
           imp("mantra.eval.campaign", "mantra.grasp.synthesis"),
           imp("mantra.registry", "mantra.plugin_manager"),
           imp("mantra.plugin_manager", "mantra.registry")]
    found = violations(bad)
    assert set(found) == {
        ("a", "mantra.interfaces.hand", "mantra.grasp.synthesis"),
        ("b", "mantra.geometry.se3", "mantra.kinematics.tree"),
        ("b", "mantra.kinematics.tree", "mantra.interfaces.hand"),  # function-level counts
        ("c", "mantra.grasp.synthesis", "mantra.plugins.hands.wsg50"),
        ("e", "mantra.grasp.synthesis", "mantra.eval.campaign"),
        ("d", "mantra.eval.campaign <-> mantra.grasp.synthesis", ""),
    }
    msg = found[("a", "mantra.interfaces.hand", "mantra.grasp.synthesis")][0]
    assert "framework/interfaces/hand.py:7" in msg and "import mantra.grasp.synthesis" in msg
