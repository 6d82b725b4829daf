"""What produced a procedural dataset: one digest of every input of the generator.

The embedded dataset is cached under a folder named by this digest, so a change of the generating
code (the sampler, a shape family, the part rules...), of the preset, the seed, the parameters, the
shipped ontology or of the numerical libraries builds a new dataset instead of silently reusing an
old one. The digest covers:

- the source of every ``grasp`` module the generator imports, found by following the import
  statements (module level and inside functions) from :mod:`grasp.data.procedural`, so that moving
  or adding a module needs no list to be kept by hand;
- the shipped ontology (the classes, their instance counts and Used-For edges plan the objects);
- the preset's parameters and the seed;
- the versions of the libraries whose floating-point results enter the data (numpy, scipy, open3d,
  numba: the sampler's compiled loops).

Everything read here is plain text: computing the digest imports nothing heavy.
"""
from __future__ import annotations

import hashlib
import importlib.metadata as md
import json
import re
from pathlib import Path

ROOT_MODULE = "grasp.data.procedural"
PACKAGE = "grasp"  # only this package's own modules are followed
NUMERIC_LIBRARIES = ("numpy", "scipy", "open3d-cpu", "open3d", "numba")


def _module_file(name: str, root: Path) -> Path | None:
    """The source file of module ``name`` under ``root`` (the folder holding the packages)."""
    base = root.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


_FROM = re.compile(r"^[ \t]*from[ \t]+(\.*)([\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#]+)", re.M)
_IMPORT = re.compile(r"^[ \t]*import[ \t]+([\w., \t]+)", re.M)


def _imports(path: Path, name: str) -> set[str]:
    """Modules named by the import statements of one source file (absolute names), module level and
    inside functions. (A regular expression over the source: ``ast`` is ten times slower here, and
    the test that runs a build checks that nothing it imports is missed.)"""
    text = path.read_text(encoding="utf-8")
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for m in _IMPORT.finditer(text):
        found.update(part.split()[0] for part in m.group(1).split(",") if part.strip())
    for m in _FROM.finditer(text):
        dots, mod, names = m.groups()
        if dots:
            parts = package.split(".")
            base = ".".join(parts[: len(parts) - len(dots) + 1])
            mod = f"{base}.{mod}" if mod else base
        found.add(mod)
        for item in names.strip("()").split(","):  # `from pkg import module`
            if item.split():
                found.add(f"{mod}.{item.split()[0]}")
    return found


def generator_modules(root: Path | None = None) -> dict[str, Path]:
    """Every ``grasp`` module reachable by imports from the generator, with its parents' ``__init__``."""
    root = Path(root) if root is not None else Path(__file__).resolve().parents[2]
    seen: dict[str, Path] = {}
    todo = [ROOT_MODULE]
    while todo:
        name = todo.pop()
        if name in seen or not (name == PACKAGE or name.startswith(PACKAGE + ".")):
            continue
        path = _module_file(name, root)
        if path is None:  # `from grasp.x import some_function`: not a module
            continue
        seen[name] = path
        parts = name.split(".")
        todo.extend(".".join(parts[:i]) for i in range(1, len(parts)))  # importing a module runs its parents
        todo.extend(_imports(path, name))
    return dict(sorted(seen.items()))


def _versions() -> dict[str, str]:
    out = {}
    for pkg in NUMERIC_LIBRARIES:
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out


def _ontology_file() -> Path:
    return Path(__file__).resolve().parents[2] / "ontologies" / "taskgrasp.ttl"


def generator_digest(params: dict, root: Path | None = None, ontology: Path | None = None,
                     versions: dict[str, str] | None = None) -> str:
    """``sha256`` hex digest of the generator's code, ``params`` (preset, seed...), the ontology
    and the numerical libraries' versions."""
    return _digest(json.dumps(params, sort_keys=True, default=str), str(root) if root else None,
                   str(ontology or _ontology_file()), json.dumps(versions if versions is not None else _versions(),
                                                                  sort_keys=True))


def _digest(params: str, root: str | None, ontology: str, versions: str) -> str:
    h = hashlib.sha256()
    h.update(b"params\0" + params.encode() + b"\0")
    for name, path in generator_modules(Path(root) if root else None).items():
        h.update(f"module\0{name}\0".encode())
        h.update(path.read_bytes())
    h.update(b"ontology\0" + Path(ontology).read_bytes())
    h.update(b"versions\0" + versions.encode())
    return h.hexdigest()
