"""Information content of WordNet synsets from WordNet's own SemCor counts (``cntlist.rev``).

nltk's IC format (``{'n': {offset: count, 0: root count}, 'v': ...}``): add-one smoothing, counts
propagated to hypernyms; computed once and cached on disk (``<cache>/wordnet/ic-semcor-KEY.json``,
written with the atomic writer).
"""
from __future__ import annotations

import hashlib
import json
import math
from collections import defaultdict
from pathlib import Path

from kg.files import atomic_write, cache_dir
from kg.wordnet.reader import corpus_dir, synset, wordnet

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
    corpus = corpus_dir()
    sig = hashlib.sha1(f"v{IC_VERSION}".encode())
    for f in ("cntlist.rev", "index.sense", "data.noun", "data.verb"):
        st = (corpus / f).stat()
        sig.update(f"{f}:{st.st_size};".encode())
    key = sig.hexdigest()[:20]
    if key in _IC:
        return _IC[key]
    path = cache_dir("wordnet") / f"ic-semcor-{key}.json"
    ic = None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        ic = {pos: {int(k): float(v) for k, v in d.items()} for pos, d in doc.items()}
    except (OSError, ValueError, AttributeError):
        ic = None
    if ic is None:
        ic = _compute_ic(corpus)
        try:
            atomic_write(path, json.dumps({pos: {str(k): v for k, v in d.items()} for pos, d in ic.items()}))
        except OSError:
            pass  # a cache that cannot be written only costs time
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
