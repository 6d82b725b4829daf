"""Run the service on uvicorn (httptools parser, uvloop event loop when installed), one process.

One process on purpose: it owns the store (Oxigraph allows a single process per store) and
serialises writes; reads are answered concurrently from cached answers on its event loop.
The listening socket is bound here first, so that ``--port 0`` works and the startup line,
``tog serve: listening on http://HOST:PORT ...`` on stderr, is written only once connections are
accepted (requests that arrive before uvicorn's loop runs wait in the socket's backlog).
"""
from __future__ import annotations

import signal
import socket
import sys

from service.config import ServiceConfig, ServiceConfigError, check_bind

LOG_FORMAT = "tog serve: %(levelname)s %(message)s"


def log_config(access_log: bool) -> dict:
    """uvicorn's loggers and ours, one plain line each on stderr (the access log prints paths, never headers)."""
    handlers = {"stderr": {"class": "logging.StreamHandler", "stream": "ext://sys.stderr", "formatter": "plain"}}
    return {
        "version": 1, "disable_existing_loggers": False,
        "formatters": {"plain": {"format": LOG_FORMAT}},
        "handlers": handlers,
        "loggers": {
            "uvicorn": {"handlers": ["stderr"], "level": "WARNING", "propagate": False},
            "uvicorn.error": {"handlers": ["stderr"], "level": "WARNING", "propagate": False},
            "uvicorn.access": {"handlers": ["stderr"], "level": "INFO" if access_log else "WARNING", "propagate": False},
            "tog.service": {"handlers": ["stderr"], "level": "INFO", "propagate": False},
        },
    }


def bind(host: str, port: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host.strip("[]") else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host.strip("[]"), port))
    except OSError as exc:
        sock.close()
        raise ServiceConfigError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    sock.listen(2048)
    sock.set_inheritable(True)
    return sock


def _has(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def serve(config: ServiceConfig, host: str = "127.0.0.1", port: int = 8700, access_log: bool = False) -> None:
    """Open the store, bind, print the startup line and serve until SIGINT / SIGTERM."""
    import logging.config

    import uvicorn

    from service.app import create_app

    check_bind(host, config.token)
    logging.config.dictConfig(log_config(access_log))
    app = create_app(config)
    state = app.state.graph
    state.start()
    sock = bind(host, port)
    actual = sock.getsockname()[1]
    shown = f"[{host.strip('[]')}]" if ":" in host.strip("[]") else host
    mode = "edits with a bearer token" if config.token is not None and state.store_writable else "read-only"
    try:
        version = state.snapshot().version
    except Exception:
        version = "unavailable"
    sys.stderr.write(f"tog serve: listening on http://{shown}:{actual} (backend {state.where}, version {version}, "
                     f"{mode}; docs at /docs)\n")
    sys.stderr.flush()
    from service.answers import CachedReads

    uv = uvicorn.Config(CachedReads(app, state), http="httptools" if _has("httptools") else "auto",
                        loop="uvloop" if _has("uvloop") else "asyncio", lifespan="on", access_log=access_log,
                        log_config=None, server_header=False, timeout_keep_alive=30, backlog=2048)
    # uvicorn shuts down gracefully on SIGINT/SIGTERM, then re-raises the signal to the handler it found:
    # this one, so that a stopped service exits 0 (and runs its exit handlers) instead of dying of it
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _stopped)
    uvicorn.Server(uv).run(sockets=[sock])


def _stopped(signum, frame):
    sys.stderr.write("tog serve: stopped\n")
    sys.stderr.flush()
    raise SystemExit(0)
