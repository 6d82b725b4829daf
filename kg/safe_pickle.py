"""Reading pickles that may come from anyone: plain containers and scalars only.

The released TaskGrasp ships ``misc.pkl`` (a tuple of dicts of strings). ``pickle.load``
on such a file would run any code the file names; this unpickler refuses every global
except a few harmless builtin container types, so a hostile pickle fails with a clear error.
"""
from __future__ import annotations

import io
import pickle
from pathlib import Path

from kg.errors import TogError

ALLOWED = {("builtins", "set"), ("builtins", "frozenset"), ("builtins", "dict"), ("builtins", "list"),
           ("builtins", "tuple"), ("collections", "OrderedDict")}


class UnsafePickleError(TogError):
    pass


class _Restricted(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        if (module, name) in ALLOWED:
            return super().find_class(module, name)
        raise UnsafePickleError(f"refused to unpickle {module}.{name}: only plain containers and strings are allowed")


def loads(data: bytes, origin: str = "pickle"):
    try:
        return _Restricted(io.BytesIO(data)).load()
    except UnsafePickleError as exc:
        raise UnsafePickleError(f"{origin}: {exc}") from None
    except Exception as exc:  # truncated or corrupt stream
        raise UnsafePickleError(f"{origin}: not a readable pickle ({type(exc).__name__}: {exc})") from None


def load(path: str | Path):
    path = Path(path)
    return loads(path.read_bytes(), origin=str(path))
