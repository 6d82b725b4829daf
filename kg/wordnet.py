"""Real WordNet 3.0 through nltk's reader, offline.

Provisioning (:func:`install`, ``python -m kg.wordnet --install``): Debian's ``wordnet-base`` and
``wordnet-sense-index`` put the WordNet 3.0 database in ``/usr/share/wordnet``; nltk refuses to
read it in place, so the files are copied into ``<data>/nltk_data/corpora/wordnet/`` together with
the small ``lexnames`` file (written from the ``lexnames(5WN)`` man page). ``<data>`` is
``$TOG_NLTK_DATA`` when set, else ``sys.prefix`` (the venv: ``<venv>/nltk_data`` is on nltk's
default search path). Without the Debian files it falls back to ``nltk.download('wordnet')``.

Queries: :func:`wordnet` (the reader), :func:`resolve_synset` (a synset name or a lemma -> a noun
synset name), :func:`gloss`, :func:`information_content` (nltk's IC format, from WordNet's own
SemCor counts in ``cntlist.rev``: add-one smoothing, propagated to hypernyms, cached on disk) and
:func:`attach` (the compressed Is-A path of a new class, ending in nodes already in a graph).

Compression (the public TaskGrasp release's three rules, applied to the union of the classes'
hypernym paths): drop low-IC concepts, drop concepts with a single child (except the root and,
as the paper's own hierarchy shows, the root's children), drop concepts whose name contains their
parent's name (``edge_tool`` under ``tool`` once ``cutter`` is gone). :func:`compress_paths`
builds a whole hierarchy this way; ``bench/bench_hierarchy.py`` measures how well it rebuilds the
paper's (see :data:`DEFAULT_RULES`).
"""
from __future__ import annotations

import argparse
import difflib
import gzip
import hashlib
import json
import math
import os
import re
import shutil
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from kg.errors import AmbiguousNameError, TogError
from kg.records import Edge, KGData, Node

DEBIAN_DIR = Path("/usr/share/wordnet")
LEXNAMES_MAN = Path("/usr/share/man/man5/lexnames.5WN.gz")
# files nltk's reader needs (+ the sense index and SemCor counts used for Lemma.count() and IC)
WN_FILES = ("adj.exc", "adv.exc", "noun.exc", "verb.exc", "data.adj", "data.adv", "data.noun", "data.verb",
            "index.adj", "index.adv", "index.noun", "index.verb", "index.sense", "cntlist.rev")
OPTIONAL_FILES = ("cntlist", "frames.vrb", "sentidx.vrb", "sents.vrb")
STAMP = ".tog-provisioned"
ROOT = "entity.n.01"
INSTALL_HINT = "run `make setup` (or `apt-get install wordnet-base wordnet-sense-index && python -m kg.wordnet --install`)"
SYNSET_RE = re.compile(r"^(?P<lemma>.+)\.(?P<pos>[a-z])\.(?P<num>\d+)$")
POS_NAMES = {"n": "noun", "v": "verb", "a": "adjective", "s": "adjective satellite", "r": "adverb"}


class WordNetMissingError(TogError):
    def __init__(self, detail: str = ""):
        super().__init__(f"WordNet 3.0 data not found{(' (' + detail + ')') if detail else ''}; {INSTALL_HINT}")


class AmbiguousSynsetError(AmbiguousNameError):
    """A lemma with several noun synsets; ``candidates`` are synset names, ``glosses`` their definitions."""

    def __init__(self, name: str, candidates: list[str], glosses: list[str]):
        self.glosses = list(glosses)
        AmbiguousNameError.__init__(self, name, candidates)
        listing = "; ".join(f"{c} ({_short(g)})" for c, g in zip(candidates, glosses))
        self.args = (f"{name!r} is ambiguous, give a synset name: {listing}",)


def _short(text: str, n: int = 70) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else text[: n - 3].rstrip() + "..."


# ---------------------------------------------------------------------------- provisioning
def data_root(data_dir: str | Path | None = None) -> Path:
    """The ``nltk_data`` folder tog provisions: ``<data_dir>/nltk_data``."""
    base = data_dir or os.environ.get("TOG_NLTK_DATA") or sys.prefix
    return Path(base) / "nltk_data"


def lexnames_text(man_page: Path = LEXNAMES_MAN) -> str:
    """The 45-line ``lexnames`` file (``NN<TAB>name<TAB>pos``) from the lexnames(5WN) man page."""
    pos = {"adj": 3, "adv": 4, "noun": 1, "verb": 2}
    with gzip.open(man_page, "rt", encoding="utf-8", errors="replace") as fh:
        text = fh.read()
    lines = []
    for line in text.splitlines():
        m = re.match(r"^(\d\d)\t(\w+)\.(\w+)\s*\t", line)
        if m and m.group(2) in pos:
            lines.append(f"{m.group(1)}\t{m.group(2)}.{m.group(3)}\t{pos[m.group(2)]}")
    if len(lines) != 45:
        raise TogError(f"could not read the 45 lexicographer file names from {man_page} (found {len(lines)})")
    return "\n".join(lines) + "\n"


def _signature(src: Path) -> str:
    h = hashlib.sha1()
    for f in WN_FILES:
        st = (src / f).stat()
        h.update(f"{f}:{st.st_size}:{int(st.st_mtime)};".encode())
    return h.hexdigest()


def _use_root(root: Path) -> None:
    import nltk

    r = str(root)
    if r in nltk.data.path:
        nltk.data.path.remove(r)
    nltk.data.path.insert(0, r)


def install(data_dir: str | Path | None = None, *, source: Path = DEBIAN_DIR, quiet: bool = True) -> Path:
    """Provision WordNet 3.0 for nltk under ``<data_dir>/nltk_data``; return that ``nltk_data`` folder.

    Idempotent: a stamp records the source files' sizes and times, so a second call only checks them.
    """
    root = data_root(data_dir)
    target = root / "corpora" / "wordnet"
    have_debian = all((source / f).is_file() for f in WN_FILES)
    if have_debian:
        sig = _signature(source)
        stamp = target / STAMP
        if not (stamp.is_file() and stamp.read_text().strip() == sig and (target / "lexnames").is_file()):
            try:
                target.mkdir(parents=True, exist_ok=True)
                lex = lexnames_text() if LEXNAMES_MAN.is_file() else None
                for f in WN_FILES + OPTIONAL_FILES:
                    if (source / f).is_file():
                        tmp = target / f".{f}.tmp"
                        shutil.copyfile(source / f, tmp)
                        os.replace(tmp, target / f)
                if lex is None:
                    raise TogError(f"{LEXNAMES_MAN} is missing; apt-get install wordnet-base")
                (target / "lexnames").write_text(lex, encoding="utf-8")
                stamp.write_text(sig + "\n", encoding="utf-8")
            except OSError as exc:
                raise TogError(f"cannot write WordNet data to {target}: {exc.strerror or exc}") from exc
            if not quiet:
                print(f"WordNet 3.0 copied from {source} to {target}", file=sys.stderr)
        _use_root(root)
        return root
    # no Debian files: the route users expect on a machine with internet
    import nltk

    print(f"Debian WordNet files not found in {source}; falling back to nltk.download('wordnet')", file=sys.stderr)
    root.mkdir(parents=True, exist_ok=True)
    ok = nltk.download("wordnet", download_dir=str(root), quiet=quiet, raise_on_error=False)
    if not ok:
        raise WordNetMissingError("nltk.download('wordnet') failed")
    _use_root(root)
    return root


# ---------------------------------------------------------------------------- reader
_READERS: dict[str, object] = {}
_LAST: dict[str, object] = {}  # $TOG_NLTK_DATA value -> reader (skips the file checks on every call)


def _find_wordnet_dir() -> Path:
    """The provisioned corpus folder: $TOG_NLTK_DATA's, else sys.prefix's, else anywhere nltk looks."""
    roots = [data_root(None)] if os.environ.get("TOG_NLTK_DATA") else [data_root(sys.prefix)]
    for root in roots:
        d = root / "corpora" / "wordnet"
        if (d / "data.noun").is_file() and (d / "lexnames").is_file():
            _use_root(root)
            return d
    if os.environ.get("TOG_NLTK_DATA"):
        raise WordNetMissingError(f"not in $TOG_NLTK_DATA={os.environ['TOG_NLTK_DATA']}")
    import nltk

    try:
        ptr = nltk.data.find("corpora/wordnet")
    except LookupError:
        try:
            ptr = nltk.data.find("corpora/wordnet.zip/wordnet/")
        except LookupError:
            raise WordNetMissingError() from None
    return ptr  # a nltk path pointer (a user's nltk.download copy)


def wordnet():
    """nltk's WordNet 3.0 reader on the provisioned data (loaded once per data folder)."""
    env = os.environ.get("TOG_NLTK_DATA", "")
    hit = _LAST.get(env)
    if hit is not None:
        return hit
    root = _find_wordnet_dir()
    key = str(root)
    if key not in _READERS:
        from nltk.corpus.reader.wordnet import WordNetCorpusReader

        import warnings

        try:
            with warnings.catch_warnings():  # "multilingual functions are not available": no OMW, as intended
                warnings.simplefilter("ignore", UserWarning)
                reader = WordNetCorpusReader(root if not isinstance(root, Path) else str(root), None)
        except (OSError, LookupError) as exc:
            raise WordNetMissingError(str(exc).splitlines()[0] if str(exc) else "") from exc
        if reader.get_version() != "3.0":
            raise WordNetMissingError(f"found WordNet {reader.get_version()}, need 3.0")
        _READERS[key] = reader
    _LAST[env] = _READERS[key]
    return _READERS[key]


def _corpus_dir() -> Path:
    wn = wordnet()
    return Path(str(wn.root.path if hasattr(wn.root, "path") else wn.root))


def synset(name: str):
    """The nltk synset of an exact synset name, or a TogError."""
    from nltk.corpus.reader.wordnet import WordNetError

    wn = wordnet()
    try:
        return wn.synset(name)
    except (WordNetError, ValueError, KeyError, AttributeError):
        raise _unknown_synset(name) from None


def _unknown_synset(name: str) -> TogError:
    from kg.errors import UnknownNodeError

    wn = wordnet()
    m = SYNSET_RE.match(name)
    lemma = (m.group("lemma") if m else name).lower()
    sugg = [s.name() for s in wn.synsets(lemma, pos="n")][:6]
    if not sugg:
        close = difflib.get_close_matches(lemma, list(_noun_lemma_names()), n=4, cutoff=0.8)
        for c in close:
            sugg += [s.name() for s in wn.synsets(c, pos="n")][:2]
    return UnknownNodeError(name, sugg[:6], kind="WordNet synset")


_NOUN_LEMMAS: list[str] | None = None


def _noun_lemma_names() -> list[str]:
    global _NOUN_LEMMAS
    if _NOUN_LEMMAS is None:
        _NOUN_LEMMAS = sorted(wordnet().all_lemma_names(pos="n"))
    return _NOUN_LEMMAS


def resolve_synset(text: str) -> str:
    """A noun synset name for a synset name (``cleaver.n.01``) or a lemma (``cleaver``, ``rolling pin``).

    Raises :class:`~kg.errors.UnknownNodeError` (with suggestions) for an unknown synset or word,
    :class:`TogError` for a non-noun synset, :class:`AmbiguousSynsetError` (candidates with glosses)
    for a lemma with several noun senses of which none is the one headed by that word alone.
    """
    from kg.errors import UnknownNodeError

    raw = (text or "").strip()
    if not raw:
        raise TogError("empty synset name")
    wn = wordnet()
    m = SYNSET_RE.match(raw)
    if m:
        ss = synset(raw)
        if ss.pos() != "n":
            nouns = [s.name() for s in wn.synsets(m.group("lemma"), pos="n")][:4]
            hint = f" (noun senses: {', '.join(nouns)})" if nouns else ""
            raise TogError(f"{ss.name()} is a {POS_NAMES.get(ss.pos(), ss.pos())} synset; object classes "
                           f"must be noun synsets{hint}")
        return ss.name()
    lemma = "_".join(raw.lower().split())
    cands = wn.synsets(lemma, pos="n")
    if not cands:
        other = wn.synsets(lemma)
        if other:
            raise TogError(f"{raw!r} has no noun sense in WordNet (only {', '.join(s.name() for s in other[:4])}); "
                           "object classes must be noun synsets")
        raise _unknown_synset(lemma) if SYNSET_RE.match(lemma) else UnknownNodeError(
            raw, _close_lemmas(lemma), kind="WordNet noun")
    if len(cands) == 1:
        return cands[0].name()
    # several senses: the word itself may head only one of them (``corkscrew.n.01`` vs ``spiral.n.01``)
    headed = [s for s in cands if s.name().split(".")[0] == wn.morphy(lemma, "n") or s.name().split(".")[0] == lemma]
    if len(headed) == 1:
        return headed[0].name()
    show = headed or cands
    raise AmbiguousSynsetError(raw, [s.name() for s in show], [s.definition() for s in show])


def _close_lemmas(lemma: str) -> list[str]:
    wn = wordnet()
    out = []
    for c in difflib.get_close_matches(lemma, _noun_lemma_names(), n=4, cutoff=0.75):
        out += [s.name() for s in wn.synsets(c, pos="n")][:2]
    return out[:6]


def gloss(name: str) -> str:
    """The WordNet definition of a synset name."""
    return synset(name).definition()


def label(name: str) -> str:
    """``beer_mug.n.01`` -> ``beer mug`` (the synset's first lemma, spaces for underscores)."""
    return synset(name).lemmas()[0].name().replace("_", " ")


# ---------------------------------------------------------------------------- information content
IC_VERSION = 1


def _parse_data(path: Path) -> tuple[dict[int, list[int]], list[int]]:
    """offset -> hypernym offsets (``@`` and ``@i``) of one ``data.*`` file; and all offsets."""
    parents: dict[int, list[int]] = {}
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            if line.startswith("  "):
                continue
            f = line.split(" | ", 1)[0].split()
            off = int(f[0])
            wcnt = int(f[3], 16)
            i = 4 + 2 * wcnt
            pcnt = int(f[i])
            ps = []
            for k in range(pcnt):
                sym, target = f[i + 1 + 4 * k], f[i + 2 + 4 * k]
                if sym in ("@", "@i"):
                    ps.append(int(target))
            parents[off] = ps
    return parents, list(parents)


def _compute_ic(corpus: Path) -> dict:
    counts_by_key: dict[str, int] = {}
    with open(corpus / "cntlist.rev", encoding="utf-8") as fh:
        for line in fh:
            parts = line.split()
            if len(parts) == 3:
                counts_by_key[parts[0]] = int(parts[2])
    own: dict[str, dict[int, float]] = {"n": defaultdict(float), "v": defaultdict(float)}
    ss_type = {"1": "n", "2": "v"}
    with open(corpus / "index.sense", encoding="utf-8") as fh:
        for line in fh:
            parts = line.split()
            if len(parts) < 4:
                continue
            key = parts[0]
            pos = ss_type.get(key.split("%", 1)[1][:1]) if "%" in key else None
            if pos and key in counts_by_key:
                own[pos][int(parts[1])] += counts_by_key[key]
    ic: dict[str, dict[int, float]] = {}
    for pos, fname in (("n", "data.noun"), ("v", "data.verb")):
        parents, offsets = _parse_data(corpus / fname)
        total: dict[int, float] = {o: 0.0 for o in offsets}
        anc_cache: dict[int, frozenset] = {}

        def ancestors(o: int) -> frozenset:
            stack, seen = [o], set()
            while stack:  # iterative closure, memoized per synset
                x = stack.pop()
                if x in seen:
                    continue
                seen.add(x)
                if x in anc_cache and x != o:
                    seen |= anc_cache[x]
                    continue
                stack.extend(parents.get(x, ()))
            res = frozenset(seen)
            anc_cache[o] = res
            return res

        grand = 0.0
        for o in offsets:
            c = own[pos].get(o, 0.0) + 1.0  # add-one smoothing
            grand += c
            for a in ancestors(o):
                total[a] = total.get(a, 0.0) + c
        d = dict(total)
        # nltk's format: ic[pos][0] is the count of the root(s); nouns have one root (entity.n.01)
        d[0] = grand if pos == "v" else max(total.values())
        ic[pos] = d
    return ic


_IC: dict[str, dict] = {}


def information_content() -> dict:
    """nltk IC dict (``{'n': {offset: count, 0: root count}, 'v': ...}``) from SemCor counts; cached."""
    from kg.cache import cache_dir

    corpus = _corpus_dir()
    sig = hashlib.sha1(f"v{IC_VERSION}".encode())
    for f in ("cntlist.rev", "index.sense", "data.noun", "data.verb"):
        st = (corpus / f).stat()
        sig.update(f"{f}:{st.st_size};".encode())
    key = sig.hexdigest()[:20]
    if key in _IC:
        return _IC[key]
    path = cache_dir() / "wordnet" / f"ic-semcor-{key}.json"
    ic = None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        ic = {pos: {int(k): float(v) for k, v in d.items()} for pos, d in doc.items()}
    except (OSError, ValueError, AttributeError):
        ic = None
    if ic is None:
        ic = _compute_ic(corpus)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.{os.getpid()}")
            tmp.write_text(json.dumps({pos: {str(k): v for k, v in d.items()} for pos, d in ic.items()}), encoding="utf-8")
            os.replace(tmp, path)
        except OSError:
            pass
    _IC[key] = ic
    return ic


_IC_OF: dict[tuple[int, str], float] = {}


def ic_of(name: str) -> float:
    """Information content (-log p) of a noun synset with the SemCor counts (memoized)."""
    key = (id(wordnet()), name)
    if key not in _IC_OF:
        _IC_OF[key] = _ic_of(name)
    return _IC_OF[key]


def _ic_of(name: str) -> float:
    ss = synset(name)
    icpos = information_content()[ss.pos() if ss.pos() in ("n", "v") else "n"]
    c = icpos.get(ss.offset(), 0.0)
    return math.inf if c <= 0 else -math.log(c / icpos[0])


# ---------------------------------------------------------------------------- compression
@dataclass(frozen=True)
class Rules:
    """The compression rules; the defaults are the ones ``bench/bench_hierarchy.py`` picked."""

    min_ic: float = 2.5  # drop concepts with SemCor IC below this (0 disables); see DEFAULT_RULES note
    drop_single_child: bool = True
    drop_name_contains_parent: bool = True
    keep_top: bool = True  # the root's children are exempt from the single-child rule
    joint: bool = True  # apply single-child and parent-name rules together until nothing changes

    def describe(self) -> str:
        return (f"min_ic={self.min_ic:g} single_child={int(self.drop_single_child)} "
                f"name_contains_parent={int(self.drop_name_contains_parent)} keep_top={int(self.keep_top)} "
                f"joint={int(self.joint)}")


# IC < 3 on Brown counts in the release; SemCor counts put instrumentality.n.03 (2.97), matter.n.03
# (2.90) and relation.n.01 (2.83) just under 3, so 2.5 is the SemCor threshold that keeps the paper's
# concepts (bench/bench_hierarchy.py compares thresholds).
DEFAULT_RULES = Rules()


_PATHS: dict[tuple[int, str], tuple[tuple[str, ...], ...]] = {}


def hypernym_paths(name: str) -> list[list[str]]:
    """All hypernym paths root -> ... -> synset (names), instance hypernyms included (memoized)."""
    key = (id(wordnet()), name)
    if key not in _PATHS:
        _PATHS[key] = tuple(tuple(s.name() for s in p) for p in synset(name).hypernym_paths())
    return [list(p) for p in _PATHS[key]]


def _contains_parent(child: str, parent: str) -> bool:
    c, p = child.split(".")[0].lower(), parent.split(".")[0].lower()
    return c != p and p in c


def _low_ic(name: str, rules: Rules) -> bool:
    return rules.min_ic > 0 and name != ROOT and ic_of(name) < rules.min_ic


def compressed_paths(classes: list[str], rules: Rules = DEFAULT_RULES) -> dict[str, list[list[str]]]:
    """Each class's hypernym paths (root first) after compressing the union of all classes' paths.

    Classes and the root are never dropped. Low-IC concepts go first; then concepts with a single
    child (except the root's children when ``keep_top``) and concepts whose name contains their
    parent's name (in the path as compressed so far) are dropped, repeatedly until stable.
    """
    cls = set(classes)
    paths: list[tuple[str, list[str]]] = []
    for c in dict.fromkeys(classes):
        for p in hypernym_paths(c):
            paths.append((c, [n for n in p if n in cls or n == ROOT or not _low_ic(n, rules)]))
    protected = lambda n: n in cls or n == ROOT  # noqa: E731
    if not rules.joint and rules.drop_name_contains_parent:
        paths = [(c, _drop_named(p, protected)) for c, p in paths]
    while True:
        drop: set[str] = set()
        if rules.drop_single_child:
            children: dict[str, set] = defaultdict(set)
            top = set()
            for _, p in paths:
                for i in range(len(p) - 1):
                    children[p[i]].add(p[i + 1])
                if len(p) > 1 and p[0] == ROOT:
                    top.add(p[1])
            drop = {n for n, ch in children.items()
                    if len(ch) == 1 and not protected(n) and not (rules.keep_top and n in top)}
        if rules.joint and rules.drop_name_contains_parent and not drop:
            drop = {p[i + 1] for _, p in paths for i in range(len(p) - 1)
                    if not protected(p[i + 1]) and _contains_parent(p[i + 1], p[i])}
        if not drop:
            break
        paths = [(c, [n for n in p if n not in drop]) for c, p in paths]
    out: dict[str, list[list[str]]] = defaultdict(list)
    for c, p in paths:
        if p not in out[c]:
            out[c].append(p)
    return dict(out)


def _drop_named(path: list[str], protected) -> list[str]:
    out: list[str] = []
    for n in path:
        if out and not protected(n) and _contains_parent(n, out[-1]):
            continue
        out.append(n)
    return out


def compress_paths(classes: list[str], rules: Rules = DEFAULT_RULES) -> set[tuple[str, str]]:
    """The compressed Is-A edges (child, parent) of a whole hierarchy built from the classes' paths."""
    return {(p[i + 1], p[i]) for ps in compressed_paths(classes, rules).values() for p in ps for i in range(len(p) - 1)}


def graph_classes(data: KGData) -> list[str]:
    """The graph's classes that are WordNet noun synsets (others cannot take part in compression)."""
    out = []
    for n, nd in sorted(data.nodes.items()):
        if nd.type == "class" and SYNSET_RE.match(n):
            try:
                if synset(n).pos() == "n":
                    out.append(n)
            except TogError:
                continue
    return out


def attach(synset_name: str, existing: KGData, rules: Rules = DEFAULT_RULES) -> tuple[list[Node], list[Edge]]:
    """New concept nodes and Is-A edges that hang a synset under nodes already in ``existing``.

    The synset's paths are compressed together with the paths of the graph's classes (so a concept
    that the new class gives a second child survives, one it would be the only child of does not);
    each compressed path is then walked upward from the synset to the first node the graph already
    has (class or concept) -- the graph's own hierarchy takes over from there. Concepts passed on the
    way become new concept nodes (source ``wordnet``, label from the lemma, gloss set); a path that
    meets no existing node ends at ``entity.n.01``, added when missing. Returns
    ``(new_concept_nodes, isa_edges)``, sorted; the synset itself is not among the nodes (the
    caller adds the class node) and nothing is written.
    """
    name = resolve_synset(synset_name)
    nodes = existing.nodes
    hier = {n for n, nd in nodes.items() if nd.type in ("class", "concept") and n != name}
    classes = [c for c in graph_classes(existing) if c != name] + [name]
    new_nodes: dict[str, Node] = {}
    edges: dict[tuple[str, str], Edge] = {}
    for path in compressed_paths(classes, rules)[name]:
        up = list(reversed(path))  # synset, parent, ..., root
        for child, parent in zip(up, up[1:]):
            edges[(child, parent)] = Edge(child, "is_a", parent, "wordnet")
            if parent in hier:
                break
            if parent not in nodes and parent not in new_nodes:
                new_nodes[parent] = Node(parent, "concept", label(parent), "wordnet", gloss=gloss(parent))
    return sorted(new_nodes.values(), key=lambda n: n.name), sorted(edges.values(), key=lambda e: e.key)


# ---------------------------------------------------------------------------- CLI
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m kg.wordnet", description="WordNet 3.0 for tog (offline)")
    ap.add_argument("--install", action="store_true", help="provision WordNet data for nltk")
    ap.add_argument("--data-dir", help="folder that gets nltk_data/ (default $TOG_NLTK_DATA or the venv)")
    ap.add_argument("--ic", action="store_true", help="also build the information-content cache")
    ap.add_argument("words", nargs="*", help="resolve these synset names or lemmas and print their paths")
    a = ap.parse_args(argv)
    try:
        if a.install:
            root = install(a.data_dir, quiet=False)
            print(f"WordNet 3.0 ready in {root}")
        if a.ic:
            information_content()
        for w in a.words:
            n = resolve_synset(w)
            print(f"{n}\t{gloss(n)}")
            for p in hypernym_paths(n):
                print("  " + " -> ".join(p))
        if not (a.install or a.ic or a.words):
            wordnet()
            print("WordNet 3.0 available")
    except TogError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
