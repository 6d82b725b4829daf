"""Real WordNet 3.0 through nltk's reader, offline.

=====================  ==================================================================
:mod:`.provision`      provisioning the data for nltk (``python -m kg.wordnet --install``)
:mod:`.reader`         the reader and lookups: :func:`wordnet`, :func:`synset`,
                       :func:`resolve_synset`, :func:`gloss`, :func:`label`, :func:`hypernym_paths`
:mod:`.ic`             information content: :func:`information_content`, :func:`ic_of` (SemCor)
:mod:`.hierarchy`      compression of hypernym paths: :class:`Rules`, :func:`compress_paths`,
                       :func:`attach` (the Is-A path of a new class)
:mod:`.errors`         :class:`WordNetMissingError`, :class:`AmbiguousSynsetError`
``__main__``           ``python -m kg.wordnet [--install] [--ic] [WORD ...]``
=====================  ==================================================================

Everything is importable from ``kg.wordnet`` itself; importing it loads no WordNet data and
imports neither nltk nor torch (nltk is imported on the first lookup).
"""
from __future__ import annotations

from kg.vocab import ROOT
from kg.wordnet.errors import INSTALL_HINT, AmbiguousSynsetError, WordNetMissingError
from kg.wordnet.hierarchy import (DEFAULT_RULES, Rules, attach, compress_paths, compressed_paths,
                                  graph_classes)
from kg.wordnet.ic import ic_of, information_content
from kg.wordnet.provision import DEBIAN_DIR, LEXNAMES_MAN, data_root, install, lexnames_text
from kg.wordnet.reader import (POS_NAMES, SYNSET_RE, corpus_dir, gloss, hypernym_paths, label, resolve_synset,
                               synset, wordnet)

__all__ = [
    "ROOT", "INSTALL_HINT", "AmbiguousSynsetError", "WordNetMissingError",
    "DEFAULT_RULES", "Rules", "attach", "compress_paths", "compressed_paths", "graph_classes",
    "ic_of", "information_content",
    "DEBIAN_DIR", "LEXNAMES_MAN", "data_root", "install", "lexnames_text",
    "POS_NAMES", "SYNSET_RE", "corpus_dir", "gloss", "hypernym_paths", "label", "resolve_synset", "synset",
    "wordnet",
]
