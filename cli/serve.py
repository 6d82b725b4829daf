"""``tog serve``: the knowledge graph as an HTTP service (see :mod:`service`)."""
from __future__ import annotations

import click

from cli.common import handle_errors


@click.command()
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on; anything but loopback needs --token-file.")
@click.option("--port", type=click.IntRange(0, 65535), default=8700, show_default=True, help="0: any free port.")
@click.option("--token-file", type=click.Path(dir_okay=False), default=None,
              help="File holding the bearer token that edits must send; without it the service is read-only.")
@click.option("--max-body", type=click.IntRange(1), default=8 << 20, show_default=True, metavar="BYTES",
              help="Largest request body (413 above).")
@click.option("--max-cloud", type=click.IntRange(1), default=64 << 20, show_default=True, metavar="BYTES",
              help="Largest point cloud for POST /v1/grasps.")
@click.option("--refresh", type=float, default=None, metavar="SECONDS",
              help="Re-read the store when the served graph is older than this (0: on every request; "
                   "-1: never). Default: 2 s for a remote SPARQL endpoint, never for a local store.")
@click.option("--checkpoint", "run_dir", type=click.Path(file_okay=False, exists=True), default=None,
              help="`tog train` run folder for POST /v1/grasps (default: the default GCNGrasp, if trained).")
@click.option("--cache-size", type=click.IntRange(1), default=4096, show_default=True,
              help="Answers kept per graph version.")
@click.option("--access-log", is_flag=True, help="Log one line per request (paths only, never headers).")
@click.pass_context
@handle_errors
def serve(ctx, host, port, token_file, max_body, max_cloud, refresh, run_dir, cache_size, access_log):
    """Serve the knowledge graph (--kg SPEC) over HTTP: JSON reads, SPARQL, atomic edits, grasps.

    OpenAPI at /openapi.json, interactive docs at /docs. Stop with Ctrl-C (or SIGTERM).
    """
    from service.config import ServiceConfig, read_token, token_file_warning
    from service.server import serve as run

    obj = ctx.find_root().obj or {}
    token = None
    if token_file:
        token = read_token(token_file)
        warning = token_file_warning(token_file)
        if warning:
            click.echo(f"tog serve: warning: {warning}", err=True)
    config = ServiceConfig(spec=obj.get("kg_spec"), kg_options=dict(obj.get("kg_options", {})), token=token,
                           max_body=max_body, max_cloud=max_cloud, refresh_s=refresh, cache_size=cache_size,
                           checkpoint=run_dir)
    run(config, host=host, port=port, access_log=access_log)
