"""The WordNet 3.0 reader (nltk's, on the provisioned copy) and the lookups tog makes with it.

:func:`wordnet` (the reader, loaded once per data folder), :func:`synset`, :func:`resolve_synset`
(a synset name or a lemma -> a noun synset name), :func:`gloss`, :func:`label`,
:func:`hypernym_paths`.
"""
from __future__ import annotations

import difflib
import os
import re
import sys
from pathlib import Path

from kg.errors import TogError
from kg.wordnet.errors import AmbiguousSynsetError, WordNetMissingError
from kg.wordnet.provision import data_root, use_root

SYNSET_RE = re.compile(r"^(?P<lemma>.+)\.(?P<pos>[a-z])\.(?P<num>\d+)$")
POS_NAMES = {"n": "noun", "v": "verb", "a": "adjective", "s": "adjective satellite", "r": "adverb"}


_READERS: dict[str, object] = {}
_LAST: dict[str, object] = {}  # $TOG_NLTK_DATA value -> reader (skips the file checks on every call)


def _find_wordnet_dir() -> Path:
    """The provisioned corpus folder: $TOG_NLTK_DATA's, else sys.prefix's, else anywhere nltk looks."""
    roots = [data_root(None)] if os.environ.get("TOG_NLTK_DATA") else [data_root(sys.prefix)]
    for root in roots:
        d = root / "corpora" / "wordnet"
        if (d / "data.noun").is_file() and (d / "lexnames").is_file():
            use_root(root)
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


def corpus_dir() -> Path:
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


_PATHS: dict[tuple[int, str], tuple[tuple[str, ...], ...]] = {}


def hypernym_paths(name: str) -> list[list[str]]:
    """All hypernym paths root -> ... -> synset (names), instance hypernyms included (memoized)."""
    key = (id(wordnet()), name)
    if key not in _PATHS:
        _PATHS[key] = tuple(tuple(s.name() for s in p) for p in synset(name).hypernym_paths())
    return [list(p) for p in _PATHS[key]]
