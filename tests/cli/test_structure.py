"""The CLI's own layout: no import cycle, every lazy command resolves, shared options declared once."""
from __future__ import annotations

import ast
from pathlib import Path

import click
import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[2]


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def import_graph(package: Path) -> nx.DiGraph:
    """Module -> module it imports, for the modules of ``package`` (a folder under its root).

    Every import counts, also those inside functions (they run too), and importing ``a.b.c``
    also runs ``a.b``'s ``__init__``: an edge to each parent package is added.
    """
    root = package.parent
    files = {module_name(p, root): p for p in package.rglob("*.py")}
    g = nx.DiGraph()
    g.add_nodes_from(files)
    for name, path in files.items():
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:  # relative: from .x import y / from . import y
                    base = name.split(".") if is_pkg else name.split(".")[:-1]
                    base = base[: len(base) - (node.level - 1)]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module
                targets = [mod] + [f"{mod}.{a.name}" for a in node.names]  # `from pkg import module`
            for t in targets:
                while t:
                    if t in files and t != name:
                        g.add_edge(name, t)
                    t = t.rpartition(".")[0]  # the parent packages run first
    return g


def test_cli_has_no_import_cycle():
    g = import_graph(ROOT / "cli")
    assert g.number_of_nodes() >= 10 and g.number_of_edges() >= 10
    assert g.has_edge("cli.kg.queries", "cli.kg.group") and g.has_edge("cli.kg.queries", "cli.kg")
    cycles = list(nx.simple_cycles(g))
    assert not cycles, cycles


def test_the_cycle_check_finds_a_cycle(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from pkg.sub import b\n")
    (pkg / "sub" / "b.py").write_text("def f():\n    from . import c\n")
    (pkg / "sub" / "c.py").write_text("import pkg.sub.b\n")
    cycles = {frozenset(c) for c in nx.simple_cycles(import_graph(pkg))}
    assert {"pkg.sub.b", "pkg.sub.c"} in cycles  # through an import inside a function
    assert {"pkg.sub", "pkg.sub.b"} in cycles  # through the parent package's __init__
    assert all("pkg" not in c for c in cycles)


def _lazy_tables():
    from cli.kg.group import KG_COMMANDS
    from cli.main import COMMAND_GROUPS

    return [("tog", COMMAND_GROUPS), ("tog kg", KG_COMMANDS)]


@pytest.mark.parametrize("group,name,target", [(g, n, t) for g, table in _lazy_tables() for n, t in table.items()])
def test_every_lazy_command_resolves_to_a_command_of_its_name(group, name, target):
    import importlib

    module, attr = target.split(":")
    command = getattr(importlib.import_module(module), attr)
    assert isinstance(command, click.Command) and command.name == name


def test_kg_commands_are_all_listed():
    from cli.kg import edits, queries
    from cli.kg.group import KG_COMMANDS

    defined = {c.name for m in (queries, edits) for c in vars(m).values() if isinstance(c, click.Command)}
    assert defined == set(KG_COMMANDS)


SHARED = ("--seed", "--data", "--preset", "--variant", "--json", "--min-score", "--quiet")


def test_shared_options_are_declared_once():
    """Each shared option is spelled in cli/options.py only (as many click.option calls as meanings)."""
    where: dict[str, list[str]] = {}
    for path in sorted((ROOT / "cli").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "option":
                for arg in node.args:
                    if isinstance(arg, ast.Constant) and arg.value in SHARED:
                        where.setdefault(arg.value, []).append(str(path.relative_to(ROOT)))
    assert set(where) == set(SHARED)
    assert {opt: set(files) for opt, files in where.items()} == {opt: {"cli/options.py"} for opt in SHARED}
    assert len(where["--preset"]) == 2 and all(len(where[o]) == 1 for o in SHARED if o != "--preset")


def test_option_choices_agree_with_the_library():
    from cli.options import DATA_PRESETS
    from grasp.data.procedural import PRESETS as DATA
    from grasp.model.registry import MODELS

    assert DATA_PRESETS == tuple(DATA)
    train = __import__("cli.experiments", fromlist=["train"]).train
    model = next(p for p in train.params if p.name == "model")
    assert tuple(model.type.choices) == tuple(MODELS)
