"""Entry point of the ``tog`` command.

Global options are defined here once; each command group is a module of its own
(``cli/kg/``, ``cli/grasps.py``, ...) loaded lazily so that query commands stay light. Options that
several commands share live in :mod:`cli.options`, error translation in :mod:`cli.common`.
"""
from __future__ import annotations

import sys

import click

from cli.lazy import LazyGroup

# name -> "module:attribute"; a group is imported only when it is invoked.
COMMAND_GROUPS = {
    "kg": "cli.kg:kg",
    "grasps": "cli.grasps:grasps",
    "data": "cli.data:data",
    "train": "cli.experiments:train",
    "eval": "cli.experiments:evaluate",
    "ablate": "cli.experiments:ablate",
    "report": "cli.experiments:report",
    "infer": "cli.infer:infer",
    "serve": "cli.serve:serve",
}


@click.group(cls=LazyGroup, lazy_subcommands=COMMAND_GROUPS, context_settings={"help_option_names": ["-h", "--help"]})
@click.option(
    "--kg",
    "kg_spec",
    envvar="TOG_KG",
    default=None,
    metavar="SPEC",
    help="Knowledge-graph backend: networkx | FILE.ttl | rdflib[:FILE] | oxigraph:DIR | http(s)://ENDPOINT "
    "(env TOG_KG). Default: the shipped ontology, read-only, in networkx.",
)
@click.option(
    "--kg-update",
    "kg_update_url",
    envvar="TOG_KG_UPDATE",
    default=None,
    metavar="URL",
    help="Separate SPARQL update URL for an http(s) endpoint (env TOG_KG_UPDATE).",
)
@click.option(
    "--debug",
    is_flag=True,
    envvar="TOG_DEBUG",
    help="On an error, print its traceback before the one-line message (env TOG_DEBUG=1).",
)
@click.version_option(package_name="tog")
@click.pass_context
def cli(ctx: click.Context, kg_spec: str | None, kg_update_url: str | None, debug: bool) -> None:
    """tog: task-oriented grasping with semantic knowledge."""
    ctx.ensure_object(dict)
    ctx.obj["kg_spec"] = kg_spec
    ctx.obj["debug"] = debug
    ctx.obj["kg_options"] = {"update_url": kg_update_url} if kg_update_url else {}


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point."""
    try:
        cli.main(args=argv, prog_name="tog", standalone_mode=True)
    except KeyboardInterrupt:
        click.echo("tog: interrupted", err=True)
        sys.exit(130)
    except BrokenPipeError:  # `tog ... | head`: the reader left; not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(0)


if __name__ == "__main__":
    main()
