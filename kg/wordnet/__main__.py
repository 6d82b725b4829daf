"""``python -m kg.wordnet [--install] [--data-dir DIR] [--ic] [WORD ...]``: provision and inspect WordNet."""
from __future__ import annotations

import argparse
import sys

from kg.errors import TogError
from kg.wordnet.ic import information_content
from kg.wordnet.provision import install
from kg.wordnet.reader import gloss, hypernym_paths, resolve_synset, wordnet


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
