"""The WordNet errors: missing data (with what to run) and an ambiguous lemma (with glosses)."""
from __future__ import annotations

from kg.errors import AmbiguousNameError, TogError

INSTALL_HINT = "run `make setup` (or `apt-get install wordnet-base wordnet-sense-index && python -m kg.wordnet --install`)"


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
