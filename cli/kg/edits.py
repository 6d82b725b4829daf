"""``tog kg init | add-class | add-task | link | unlink | remove-* | validate | diff | suggest | import-edges``.

The commands that fill or change the graph (and check it). Every edit is computed by
:mod:`kg.edit` as one change and stored atomically by the backend.
"""
from __future__ import annotations

import sys

import click

from cli.common import emit_json, handle_errors
from cli.options import json_option, kg_spec, min_score_option, open_kg


def _report(cs, as_json: bool, verb: str) -> None:
    doc = {
        "added_nodes": [n.name for n in cs.add_nodes if n.name not in {m.name for m in cs.remove_nodes}],
        "removed_nodes": [n.name for n in cs.remove_nodes if n.name not in {m.name for m in cs.add_nodes}],
        "changed_nodes": sorted({n.name for n in cs.add_nodes} & {n.name for n in cs.remove_nodes}),
        "added_edges": [[e.head, e.relation, e.tail, e.source] + ([e.score] if e.score is not None else []) for e in cs.add_edges],
        "removed_edges": [[e.head, e.relation, e.tail, e.source] for e in cs.remove_edges],
    }
    if as_json:
        return emit_json(doc)
    click.echo(f"{verb}: " + ", ".join(f"{len(v)} {k.replace('_', ' ')}" for k, v in doc.items() if v))
    for e in doc["added_edges"]:
        click.echo(f"  + {e[0]} -{e[1]}-> {e[2]}  [{e[3]}]")
    for e in doc["removed_edges"]:
        click.echo(f"  - {e[0]} -{e[1]}-> {e[2]}  [{e[3]}]")


@click.command()
@click.option("--from", "source", type=click.Path(dir_okay=False, exists=True), default=None,
              help="Ontology file to copy (default: the shipped TaskGrasp ontology).")
@click.option("--force", is_flag=True, help="Replace a graph the store already holds.")
@click.pass_context
@handle_errors
def init(ctx, source, force):
    """Copy the shipped ontology (or --from FILE) into the store named by --kg."""
    from kg.cache import read_ontology
    from kg.errors import TogError
    from ontologies import SHIPPED

    if not kg_spec(ctx):
        raise TogError("name the store to initialise: tog --kg oxigraph:DIR|FILE.ttl|http://... kg init")
    data = read_ontology(source or SHIPPED)
    g = open_kg(ctx, create=True)
    with g:
        if not g.backend.is_empty() and not force:
            raise TogError(f"{g.backend.describe()} already holds a graph; use --force to replace it")
        g.replace(data)
        n = len(data.nodes)
        e = len(data.edges)
        click.echo(f"initialised {g.backend.describe()}: {n} nodes, {e} edges from {source or SHIPPED.name}")


def _edit(ctx, make_change, as_json: bool, verb: str) -> None:
    """Open the graph, check it can be written, compute ``make_change(graph)``, apply it atomically."""
    with open_kg(ctx) as g:
        g.backend.check_writable()
        cs = make_change(g)
        g.apply(cs)
    _report(cs, as_json, verb)


@click.command("add-class")
@click.argument("synset")
@click.option("--label", default=None, help="Label to use instead of the lemma.")
@json_option
@click.pass_context
@handle_errors
def add_class(ctx, synset, label, as_json):
    """Add an object class from WordNet (SYNSET or an unambiguous lemma), attached to the hierarchy."""
    from kg import edit

    _edit(ctx, lambda g: edit.add_class(g.data(), synset, label), as_json, "added class")


@click.command("add-task")
@click.argument("name")
@click.option("--like", default=None, metavar="TASK", help="Copy the Used-For edges of an existing task.")
@click.option("--label", default=None)
@json_option
@click.pass_context
@handle_errors
def add_task(ctx, name, like, label, as_json):
    """Add a task (optionally used for the same classes as TASK)."""
    from kg import edit

    _edit(ctx, lambda g: edit.add_task(g.data(), name, like, label), as_json, "added task")


def _used_for_edit(name: str, verb: str, help_text: str):
    """``link`` and ``unlink``: one Used-For edit between a class and a task."""

    @click.argument("cls", metavar="CLASS")
    @click.argument("task")
    @json_option
    @click.pass_context
    @handle_errors
    def command(ctx, cls, task, as_json):
        from kg import edit

        change = getattr(edit, name)
        _edit(ctx, lambda g: change(g.data(), g.resolve(cls, ("class", "concept")), task), as_json, verb)

    command.__doc__ = help_text
    return click.command(name)(command)


link = _used_for_edit("link", "linked", "Add a Used-For edge CLASS -> TASK (source: user edit).")
unlink = _used_for_edit("unlink", "unlinked", "Remove the Used-For edges CLASS -> TASK (every source).")


@click.command("remove-class")
@click.argument("cls", metavar="CLASS")
@json_option
@click.pass_context
@handle_errors
def remove_class(ctx, cls, as_json):
    """Remove a class (its children are re-attached to its parents)."""
    from kg import edit

    _edit(ctx, lambda g: edit.remove_class(g.data(), g.resolve(cls, ("class", "concept"))), as_json, "removed class")


@click.command("remove-task")
@click.argument("task")
@json_option
@click.pass_context
@handle_errors
def remove_task(ctx, task, as_json):
    """Remove a task and its Used-For edges."""
    from kg import edit

    _edit(ctx, lambda g: edit.remove_task(g.data(), g.resolve(task, ("task",))), as_json, "removed task")


@click.command()
@json_option
@click.pass_context
@handle_errors
def validate(ctx, as_json):
    """Check the graph; print every problem, one per line; exit 1 if there is any."""
    from kg import edit

    with open_kg(ctx) as g:
        problems = edit.validate(g.data())
        where = g.backend.describe()
    if as_json:
        emit_json({"backend": where, "valid": not problems, "problems": problems})
    else:
        for p in problems:
            click.echo(p)
        if not problems:
            click.echo(f"{where}: valid")
    if problems:
        sys.exit(1)


@click.command()
@click.argument("a", metavar="SPEC_A")
@click.argument("b", metavar="SPEC_B")
@json_option
@handle_errors
def diff(a, b, as_json):
    """Nodes and edges added and removed from SPEC_A to SPEC_B, by source."""
    import kg as kglib
    from kg import edit

    with kglib.open(a) as ga, kglib.open(b) as gb:
        d = edit.diff(ga.data(), gb.data())
    if as_json:
        return emit_json({k: {src: [getattr(x, "name", None) or list(x.key) for x in items] for src, items in v.items()}
                          for k, v in d.items()})
    empty = True
    for kind, by_source in d.items():
        for src, items in by_source.items():
            empty = False
            sign = "+" if kind.endswith("added") else "-"
            for x in items:
                what = x.name if hasattr(x, "name") else f"{x.head} -{x.relation}-> {x.tail}"
                click.echo(f"{sign} {kind.split('_')[0][:-1]:<4} [{src}] {what}")
    if empty:
        click.echo("no difference")


@click.command()
@click.argument("cls", metavar="[CLASS]", required=False)
@click.option("--task", default=None, help="Suggest classes for this task instead.")
@click.option("--top-k", type=click.IntRange(1), default=10, show_default=True)
@min_score_option("Propose only edges scored at least this.")
@click.option("--method", type=click.Choice(["embedding", "wordnet", "both"]), default="both", show_default=True)
@click.option("--accept", is_flag=True, help="Store the suggestions as generated edges with their scores.")
@json_option
@click.pass_context
@handle_errors
def suggest(ctx, cls, task, top_k, min_score, method, accept, as_json):
    """Propose Used-For edges for a class (or, with --task, classes for a task)."""
    from kg import edit, generators
    from kg.errors import TogError

    if (cls is None) == (task is None):
        raise TogError("give a CLASS or --task TASK (not both)")
    with open_kg(ctx) as g:
        data = g.data()
        head = g.resolve(cls, ("class", "concept")) if cls else None
        tname = g.resolve(task, ("task",)) if task else None
        proposals = generators.get(method).propose(data, head=head, task=tname, top_k=top_k, min_score=min_score)
        if accept and proposals:
            cs = edit.accept(proposals, method, existing=data)
            g.apply(cs)
    rows = [{"head": p.head, "relation": p.relation, "tail": p.tail, "score": round(float(p.score), 4),
             "evidence": p.evidence} for p in proposals]
    if as_json:
        return emit_json({"method": method, "accepted": bool(accept), "proposals": rows})
    for r in rows:
        click.echo(f"{r['score']:.3f}  {r['head']} -{r['relation']}-> {r['tail']}  ({r['evidence']})")
    if accept:
        click.echo(f"accepted {len(rows)} edges as generated:{method}", err=True)


@click.command("import-edges")
@click.argument("path", type=click.Path(dir_okay=False, exists=True))
@min_score_option("Import only rows scored at least this (rows without a score are kept).")
@click.option("--source", "source_name", default="comet", show_default=True,
              help="Generator name recorded as the source generated:NAME.")
@json_option
@click.pass_context
@handle_errors
def import_edges(ctx, path, min_score, source_name, as_json):
    """Import COMET / COMET-ATOMIC output (TSV or JSONL: head, relation, tail[, score])."""
    from kg import edit
    from kg.generators import import_file

    with open_kg(ctx) as g:
        g.backend.check_writable()
        data = g.data()
        proposals, unresolved = import_file.read_edges(path, data)
        kept = [p for p in proposals if p.score is None or float(p.score) >= min_score]
        cs = edit.accept(kept, source_name, existing=data)
        if cs:
            g.apply(cs)
    if as_json:
        return emit_json({"imported": len(cs.add_edges), "below_min_score": len(proposals) - len(kept),
                          "unresolved": [u.to_json() for u in unresolved]})
    click.echo(f"imported {len(cs.add_edges)} edges as generated:{source_name}; "
               f"{len(proposals) - len(kept)} below --min-score; {len(unresolved)} rows unresolved")
    for u in unresolved:
        click.echo(f"  unresolved: {u}", err=True)
