"""``tog kg stats | affords | used-for | show | ancestors | descendants | neighbours | export | sparql``.

The commands that read the graph. Imports only the knowledge layer (no torch, no open3d) so that
queries start fast.
"""
from __future__ import annotations

import click

from cli.common import emit_json, handle_errors
from cli.kg.group import instances_option, query_variant, query_variant_option
from cli.options import json_option, min_score_option, open_kg


@click.command()
@query_variant_option
@min_score_option()
@instances_option
@json_option
@click.pass_context
@handle_errors
def stats(ctx, variant, min_score, instances_dir, as_json):
    """Nodes and edges of a graph variant, by type, relation and source."""
    if instances_dir and variant is None:
        variant = "tasks+wordnet+instances"
    elif instances_dir and "instances" not in variant:
        variant += "+instances"
    with open_kg(ctx, instances_dir) as g:
        s = g.stats(variant, min_score)
    if as_json:
        return emit_json(s)
    click.echo(f"{s['variant']} ({s['backend']}): {s['nodes']} nodes, {s['edges']} edges")
    click.echo("  nodes: " + ", ".join(f"{k} {v}" for k, v in s["nodes_by_type"].items()))
    click.echo("  edges: " + ", ".join(f"{k} {v}" for k, v in s["edges_by_relation"].items()))
    click.echo("  sources: " + ", ".join(f"{k} {v}" for k, v in s["edges_by_source"].items()))


@click.command()
@click.argument("name")
@click.option("--explain", is_flag=True, help="Show the edge or Is-A path behind each task.")
@query_variant_option
@min_score_option()
@json_option
@click.pass_context
@handle_errors
def affords(ctx, name, explain, variant, min_score, as_json):
    """Tasks an object class (or any concept) can be used for."""
    with open_kg(ctx) as g:
        result = g.affords(name, query_variant(variant, None), min_score)
        node = g.resolve(name, ("class", "concept")) if not as_json or result else name
    if as_json:
        return emit_json({"node": node, "affordances": [a.to_json() for a in result]})
    if not result:
        click.echo(f"{node}: no task found (no Used-For edge on it or on related classes)")
        return
    if not explain:
        click.echo(", ".join(a.label for a in result))
        return
    for a in result:
        if a.direct:
            srcs = ", ".join(e["source"] + (f" score {e['score']:.2f}" if e["score"] is not None else "") for e in a.evidence)
            click.echo(f"{a.label:<12} {a.score:.2f}  {node} -used_for-> {a.task}  [{srcs}]")
        else:
            top = a.evidence[0]
            more = f" (+{len(a.evidence) - 1} more)" if len(a.evidence) > 1 else ""
            click.echo(f"{a.label:<12} {a.score:.2f}  via {' -> '.join(top['path'])} -used_for-> {a.task}{more}")


@click.command("used-for")
@click.argument("task")
@query_variant_option
@min_score_option()
@json_option
@click.pass_context
@handle_errors
def used_for(ctx, task, variant, min_score, as_json):
    """Object classes that can be used for TASK."""
    with open_kg(ctx) as g:
        edges = g.used_for(task, query_variant(variant, None), min_score)
    if as_json:
        return emit_json({"task": task, "classes": [{"class": e.head, "source": e.source, "score": e.score} for e in edges]})
    click.echo("\n".join(dict.fromkeys(e.head for e in edges)))


@click.command()
@click.argument("name")
@json_option
@click.pass_context
@handle_errors
def show(ctx, name, as_json):
    """One node: type, label, parents, children, tasks."""
    with open_kg(ctx) as g:
        doc = g.show(name)
    if as_json:
        return emit_json(doc)
    for key, value in doc.items():
        if isinstance(value, list):
            value = ", ".join(value) if value else "-"
        click.echo(f"{key:<15}{value}")


def _listing(method: str, help_text: str):
    @click.argument("name")
    @json_option
    @click.pass_context
    @handle_errors
    def command(ctx, name, as_json):
        with open_kg(ctx) as g:
            names = getattr(g, method)(name)
        if as_json:
            return emit_json({"node": name, method: names})
        click.echo("\n".join(names))

    command.__doc__ = help_text
    return click.command(method)(command)


ancestors = _listing("ancestors", "Hypernyms above NAME (transitively).")
descendants = _listing("descendants", "Classes and concepts below NAME (transitively).")


@click.command()
@click.argument("name")
@query_variant_option
@json_option
@click.pass_context
@handle_errors
def neighbours(ctx, name, variant, as_json):
    """Every edge touching NAME."""
    with open_kg(ctx) as g:
        rows = g.neighbours(name, query_variant(variant, None))
    if as_json:
        return emit_json({"node": name, "edges": rows})
    for r in rows:
        arrow = f"-{r['relation']}->" if r["direction"] == "out" else f"<-{r['relation']}-"
        click.echo(f"{arrow:<16}{r['node']}  [{r['source']}]")


@click.command()
@click.option("--format", "fmt", type=click.Choice(["ttl", "nt", "trig", "nq", "jsonld", "graphml", "json"]),
              default="ttl", show_default=True)
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="File to write (default stdout).")
@click.pass_context
@handle_errors
def export(ctx, fmt, output):
    """Write the whole graph in an RDF format, GraphML or tog's JSON."""
    with open_kg(ctx) as g:
        text = g.export(fmt, output)
    if text is not None:
        click.echo(text, nl=False)
    else:
        click.echo(f"wrote {output}", err=True)


@click.command()
@click.argument("query")
@json_option
@click.pass_context
@handle_errors
def sparql(ctx, query, as_json):
    """Run a SPARQL query (use full IRIs: <https://w3id.org/tog/synset/mug.n.04>)."""
    with open_kg(ctx) as g:
        res = g.sparql(query)
    if as_json:
        return emit_json(res.to_json())
    if res.kind == "ask":
        click.echo("true" if res.value else "false")
    elif res.kind == "graph":
        for t in res.triples:
            click.echo(" ".join(x.n3() for x in t) + " .")
    else:
        click.echo("\t".join(res.vars))
        for row in res.rows:
            click.echo("\t".join("" if t is None else str(t) for t in row))
