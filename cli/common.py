"""Options and output shared by every command group: ``--json``, error translation.

Library errors derive from :class:`kg.errors.TogError`; commands never let one escape as a
traceback: :func:`handle_errors` turns it into a :class:`click.ClickException` (one line on
stderr, exit status 1).
"""
from __future__ import annotations

import functools
import json
import sys
from typing import Any, Callable

import click

from kg.errors import TogError

json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON document (stable shape, see README).")


def handle_errors(func: Callable) -> Callable:
    """Decorator: library errors and bad files become one clear ``Error: ...`` line."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except (click.ClickException, BrokenPipeError):
            raise
        except TogError as exc:
            raise click.ClickException(str(exc)) from None
        except (OSError, ValueError) as exc:  # unreadable file, bad number...: still one line
            raise click.ClickException(f"{type(exc).__name__}: {exc}") from None

    return wrapper


def emit_json(doc: Any) -> None:
    """Write ``doc`` as indented JSON on stdout."""
    json.dump(doc, sys.stdout, indent=2, sort_keys=False, default=str)
    sys.stdout.write("\n")
