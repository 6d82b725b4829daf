"""Provisioning WordNet 3.0 for nltk, offline (``python -m kg.wordnet --install``).

Debian's ``wordnet-base`` and ``wordnet-sense-index`` put the WordNet 3.0 database in
``/usr/share/wordnet``; nltk refuses to read it in place, so the files are copied into
``<data>/nltk_data/corpora/wordnet/`` together with the small ``lexnames`` file (written from the
``lexnames(5WN)`` man page). ``<data>`` is ``$TOG_NLTK_DATA`` when set, else ``sys.prefix`` (the
venv: ``<venv>/nltk_data`` is on nltk's default search path). Without the Debian files it falls
back to ``nltk.download('wordnet')``. Every file is written with the atomic writer.
"""
from __future__ import annotations

import gzip
import hashlib
import os
import re
import shutil
import sys
from pathlib import Path

from kg.errors import TogError
from kg.files import atomic_open, atomic_write
from kg.wordnet.errors import WordNetMissingError

DEBIAN_DIR = Path("/usr/share/wordnet")
LEXNAMES_MAN = Path("/usr/share/man/man5/lexnames.5WN.gz")
# files nltk's reader needs (+ the sense index and SemCor counts used for Lemma.count() and IC)
WN_FILES = ("adj.exc", "adv.exc", "noun.exc", "verb.exc", "data.adj", "data.adv", "data.noun", "data.verb",
            "index.adj", "index.adv", "index.noun", "index.verb", "index.sense", "cntlist.rev")
OPTIONAL_FILES = ("cntlist", "frames.vrb", "sentidx.vrb", "sents.vrb")
STAMP = ".tog-provisioned"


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


def use_root(root: Path) -> None:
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
            if not LEXNAMES_MAN.is_file():
                raise TogError(f"{LEXNAMES_MAN} is missing; apt-get install wordnet-base")
            try:
                lex = lexnames_text()
                for f in WN_FILES + OPTIONAL_FILES:
                    if (source / f).is_file():
                        with open(source / f, "rb") as src, atomic_open(target / f, "wb") as dst:
                            shutil.copyfileobj(src, dst)
                atomic_write(target / "lexnames", lex)
                atomic_write(target / STAMP, sig + "\n")  # last: the copy is complete
            except OSError as exc:
                raise TogError(f"cannot write WordNet data to {target}: {exc.strerror or exc}") from exc
            if not quiet:
                print(f"WordNet 3.0 copied from {source} to {target}", file=sys.stderr)
        use_root(root)
        return root
    # no Debian files: the route users expect on a machine with internet
    import nltk

    print(f"Debian WordNet files not found in {source}; falling back to nltk.download('wordnet')", file=sys.stderr)
    root.mkdir(parents=True, exist_ok=True)
    ok = nltk.download("wordnet", download_dir=str(root), quiet=quiet, raise_on_error=False)
    if not ok:
        raise WordNetMissingError("nltk.download('wordnet') failed")
    use_root(root)
    return root
