"""What a service instance is started with, and the checks made before it listens.

    >>> cfg = ServiceConfig(spec="oxigraph:/srv/kg", token=read_token("/etc/tog/token"))
    >>> check_bind("0.0.0.0", cfg.token)          # raises ServiceConfigError without a token

The token is held as bytes and never printed: :class:`ServiceConfig`'s ``repr`` hides it.
"""
from __future__ import annotations

import ipaddress
import os
import socket
import stat
from dataclasses import dataclass, field
from pathlib import Path

from kg.errors import TogError

MiB = 1 << 20
MIN_TOKEN_CHARS = 16


class ServiceConfigError(TogError):
    """A setting the service cannot start with (bad token file, unsafe bind address...)."""


@dataclass
class ServiceConfig:
    spec: str | None = None  # knowledge-graph backend spec (None: the shipped ontology, read-only)
    kg_options: dict = field(default_factory=dict)  # options for kg.open (update_url, ...)
    token: bytes | None = field(default=None, repr=False)  # bearer token for writes; None: read-only
    max_body: int = 8 * MiB  # largest request body, bytes (413 above)
    max_cloud: int = 64 * MiB  # largest point cloud for POST /v1/grasps, bytes
    refresh_s: float | None = None  # re-read the store when the snapshot is older (None: auto)
    cache_size: int = 4096  # answers kept per graph version
    checkpoint: str | None = None  # `tog train` run folder for /v1/grasps (None: the default model)
    max_batch: int = 256  # edit requests committed together at most

    def refresh_interval(self, backend_name: str) -> float | None:
        """Seconds after which a read re-loads the store; ``None``: never (the service owns the store).

        Auto: 2 s for a remote SPARQL endpoint (others may write to it), never for a local store.
        """
        if self.refresh_s is not None:
            return self.refresh_s if self.refresh_s >= 0 else None
        return 2.0 if backend_name == "sparql" else None


def read_token(path: str | os.PathLike) -> bytes:
    """The bearer token in ``path`` (surrounding whitespace stripped), at least 16 characters."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ServiceConfigError(f"cannot read the token file {p}: {exc.strerror or exc}") from None
    token = raw.strip()
    if len(token) < MIN_TOKEN_CHARS:
        raise ServiceConfigError(f"the token in {p} is {'empty' if not token else 'too short'}: use at least "
                                 f"{MIN_TOKEN_CHARS} random characters (e.g. `python -c \"import secrets; "
                                 f"print(secrets.token_urlsafe(32))\" > {p}`)")
    if any(c < 0x21 or c > 0x7E for c in token):
        raise ServiceConfigError(f"the token in {p} must be printable ASCII without spaces (it goes in an HTTP header)")
    return token


def token_file_warning(path: str | os.PathLike) -> str | None:
    """A warning when the token file can be read by other users, else None."""
    try:
        mode = Path(path).stat().st_mode
    except OSError:
        return None
    if mode & (stat.S_IRGRP | stat.S_IROTH):
        return f"the token file {path} is readable by other users (chmod 600 it)"
    return None


def is_loopback(host: str) -> bool:
    """True when every address ``host`` resolves to is a loopback address."""
    h = host.strip().strip("[]")
    try:
        return ipaddress.ip_address(h).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(h, None)
    except OSError:
        return False
    return bool(infos) and all(ipaddress.ip_address(i[4][0].split("%")[0]).is_loopback for i in infos)


def check_bind(host: str, token: bytes | None) -> None:
    """Refuse to listen beyond this machine without a token."""
    if token is None and not is_loopback(host):
        raise ServiceConfigError(
            f"refusing to listen on {host} without --token-file: anyone who can reach it could read the graph "
            "and nothing could protect writes; pass --token-file FILE or bind to 127.0.0.1")
