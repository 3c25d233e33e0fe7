"""The ``bevgraph`` command: eval, explain, order, nodes, graph, check.

Every error is one line on stderr and a non-zero exit (2 for bad input, 1 for a failed
computation); set ``BEVGRAPH_DEBUG=1`` to see a traceback.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import click

from . import report
from .cache import ResultCache, default_cache_dir
from .errors import BevgraphError, InputError, NodeEvaluationError
from .explore.commands import register as register_exploration
from .model import Model, load

FORMATS = click.Choice(["table", "json", "csv"])


def parse_sets(pairs: tuple[str, ...]) -> dict[str, str]:
    out = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise InputError(f"--set needs NAME=VALUE, got {pair!r}")
        out[name.strip()] = value.strip()
    return out


def open_model(model: str | None, profile: str | None, sets: tuple[str, ...], no_cache: bool) -> Model:
    cache = ResultCache(None) if no_cache else ResultCache(default_cache_dir())
    return load(model, profile, cache=cache, set=parse_sets(sets))


def model_options(fn):
    fn = click.option("--no-cache", is_flag=True, help="Bypass the disk cache of expensive results.")(fn)
    fn = click.option("--set", "sets", multiple=True, metavar="NAME=VALUE", help="Set an input (repeatable), e.g. battery_capacity=40kWh.")(fn)
    fn = click.option("--profile", help="legacy or corrected (default: the model file's, else corrected).")(fn)
    fn = click.option("--model", type=click.Path(dir_okay=False), help="Model file (default: the final design, corrected).")(fn)
    return fn


class UserError(click.ClickException):
    """A BevgraphError on its way out: one line on stderr, exit 2 (bad input) or 1 (failed run)."""

    def __init__(self, message: str, exit_code: int = 2):
        super().__init__(message)
        self.exit_code = exit_code

    def show(self, file=None) -> None:
        click.echo(f"bevgraph: error: {self.format_message()}", err=True)


class Cli(click.Group):
    """The command group; turns every error of a command into a UserError (no traceback)."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except (click.ClickException, click.exceptions.Exit, click.Abort, KeyboardInterrupt, BrokenPipeError):
            raise
        except BevgraphError as exc:
            if os.environ.get("BEVGRAPH_DEBUG"):
                raise
            raise UserError(str(exc), 1 if isinstance(exc, NodeEvaluationError) else 2) from None
        except Exception as exc:  # a bug: still one line, with a hint how to see more
            if os.environ.get("BEVGRAPH_DEBUG"):
                raise
            raise UserError(f"internal error: {type(exc).__name__}: {exc} (BEVGRAPH_DEBUG=1 shows the traceback)",
                            1) from None


@click.group(cls=Cli, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="bevgraph")
def cli():
    """bevgraph: battery-electric-vehicle concept design as an equation graph with units."""


@cli.command("eval")
@click.argument("nodes", nargs=-1)
@model_options
@click.option("--format", "fmt", type=FORMATS, default="table", show_default=True)
def eval_cmd(nodes, model, profile, sets, no_cache, fmt):
    """Evaluate NODES (default: the headline outputs and every requirement check)."""
    m = open_model(model, profile, sets, no_cache)
    names = [m.graph.resolve(n) for n in nodes] if nodes else m.outputs()
    rows = [(n, m.value(n), m.unit(n)) for n in names]
    if fmt == "json":
        click.echo(report.values_json(m.name, m.profile, rows))
    elif fmt == "csv":
        click.echo(report.values_csv(rows))
    else:
        click.echo(f"{m.name} [{m.profile}]")
        click.echo(report.values_table(rows, {n: m.node(n).description for n in names}))
        checks = [n for n, v, _ in rows if "check" in m.node(n).tags]
        failed = [n for n in checks if not m.value(n)]
        if checks:
            verdict = f"FAILS {len(failed)} of {len(checks)} requirement checks: {', '.join(failed)}" if failed \
                else f"passes all {len(checks)} requirement checks it evaluates"
            click.echo(f"\n{m.name} [{m.profile}] {verdict}")
            if m.not_checked():
                click.echo(f"not checked under {m.profile}: {'; '.join(m.not_checked())}")


@cli.command()
@click.argument("node")
@model_options
@click.option("--depth", type=click.IntRange(min=0), help="Show at most this many levels.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
def explain(node, model, profile, sets, no_cache, depth, fmt):
    """The dependency tree of NODE with values, units, origins and formulas."""
    m = open_model(model, profile, sets, no_cache)
    tree = m.explain(node, depth)
    click.echo(report.explain_json(tree) if fmt == "json" else report.explain_text(tree))


@cli.command()
@click.argument("nodes", nargs=-1)
@click.option("--model", type=click.Path(dir_okay=False))
@click.option("--profile")
@click.option("--inputs", "with_inputs", is_flag=True, help="List the inputs too.")
@click.option("--generations", is_flag=True, help="Topological generations (each node as early as possible) instead.")
def order(nodes, model, profile, with_inputs, generations):
    """The computational order of NODES' ancestry (default: all), in stages.

    Each stage needs only earlier stages. By default a stage is one subsystem's models
    (mass, frame rail, CG, cost ...) in the order they must run.
    """
    m = load(model, profile, cache=False)
    targets = nodes or None
    stages = [("", s) for s in m.graph.generations(targets)] if generations else m.order(targets)
    number = 0
    for group, names in stages:
        shown = [n for n in names if with_inputs or not m.graph.nodes[n].is_input]
        if not shown:
            continue
        number += 1
        label = f" ({group})" if group else ""
        click.echo(f"stage {number}{label}: {', '.join(shown)}")


@cli.command()
@click.option("--model", type=click.Path(dir_okay=False))
@click.option("--profile")
@click.option("--format", "fmt", type=click.Choice(["table", "markdown"]), default="table", show_default=True)
def nodes(model, profile, fmt):
    """Every node with its unit, kind, variant and description."""
    m = load(model, profile, cache=False)
    rows = []
    for n in m.nodes():
        name = n.name
        alias = f" ({', '.join(n.aliases)})" if n.aliases else ""
        rows.append((name + alias, report.fmt_unit(n.unit), n.kind, n.variant, n.description))
    if fmt == "markdown":
        click.echo("| node | unit | kind | variant | description |\n|---|---|---|---|---|")
        for r in rows:
            click.echo("| " + " | ".join(c.replace("|", "\\|") for c in r) + " |")
        return
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    for r in rows:
        click.echo("  ".join(c.ljust(w) for c, w in zip(r[:4], widths)) + "  " + r[4])


@cli.command()
@click.argument("node", required=False)
@click.option("--model", type=click.Path(dir_okay=False))
@click.option("--profile")
@click.option("--format", "fmt", type=click.Choice(["dot", "mermaid"]), default="dot", show_default=True)
def graph(node, model, profile, fmt):
    """The graph (or NODE's ancestry) as Graphviz dot or Mermaid."""
    m = load(model, profile, cache=False)
    if node:
        target = m.graph.resolve(node)
        names = set(m.graph.ancestors(target)) | {target}
    else:
        names = set(m.graph.nodes)
    click.echo((report.graph_dot if fmt == "dot" else report.graph_mermaid)(m.graph, names))


@cli.command()
@click.option("--model", type=click.Path(dir_okay=False))
@click.option("--profile")
@click.option("--set", "sets", multiple=True, metavar="NAME=VALUE")
def check(model, profile, sets):
    """Validate the graph and the model file without running anything expensive."""
    m = load(model, profile, cache=False, set=parse_sets(sets))
    cheap, expensive = m.check()
    click.echo(f"ok: {m.name} [{m.profile}]: {len(m.graph.nodes)} nodes valid, {cheap} cheap nodes evaluated, "
               f"{expensive} expensive nodes not run")


@cli.command()
@click.argument("outputs", nargs=-1)
@click.option("--model", type=click.Path(dir_okay=False), help="Model file (default: the final design).")
@click.option("--base", default="legacy", show_default=True, help="Profile to start from.")
@click.option("--other", default="corrected", show_default=True, help="Profile whose variants are switched in.")
@click.option("--set", "sets", multiple=True, metavar="NAME=VALUE")
@click.option("--all", "show_all", is_flag=True, help="Also list corrections that move none of the outputs.")
@click.option("--format", "fmt", type=click.Choice(["table", "csv", "json"]), default="table", show_default=True)
def diff(outputs, model, base, other, sets, show_all, fmt):
    """What each correction moves: OUTPUTS (default: the model file's `diff_outputs`, else its
    outputs) under BASE, then with one correction (node variant, or a group that shares data)
    switched to OTHER at a time, then under OTHER."""
    from .compare import compare

    if not outputs:
        spec = load(model, base, cache=False).spec
        outputs = spec.diff_outputs or spec.outputs
    c = compare(model, list(outputs), base, other, values=parse_sets(sets))
    base_values = c.rows[0][1]
    if fmt == "json":
        import json

        click.echo(json.dumps({"base": c.base, "other": c.other, "units": c.units, "errors": c.errors,
                               "rows": [{"correction": label, "nodes": c.groups.get(label, []),
                                         "values": {o: report.plain(v)[0] for o, v in vals.items()}}
                                        for label, vals in c.rows]}, indent=2))
        return
    if fmt == "csv":
        click.echo(",".join(["correction", *c.outputs]))
        for label, vals in c.rows:
            click.echo(",".join([label, *(str(report.plain(vals.get(o))[0] or "") for o in c.outputs)]))
        return
    header = ["correction", *(f"{o} [{report.fmt_unit(c.units[o])}]" if report.fmt_unit(c.units[o]) else o
                              for o in c.outputs)]
    table = []
    for i, (label, vals) in enumerate(c.rows):
        absolute = i in (0, len(c.rows) - 1)
        if label in c.errors:
            table.append([label, f"fails: {c.errors[label]}"])
            continue
        cells = []
        moved = False
        for o in c.outputs:
            v, b = vals.get(o), base_values.get(o)
            if absolute or not isinstance(v, (int, float)) or isinstance(v, bool):
                cells.append(report.fmt_value(v))
            else:
                delta = v - b
                if abs(delta) <= 1e-12 * max(1.0, abs(b)):  # rounding noise of a reordered sum
                    cells.append("·")
                else:
                    moved = True
                    cells.append(f"{delta:+.4g}")
        if absolute or moved or show_all:
            table.append([label if absolute else f"  {label}", *cells])
    widths = [max(len(r[k]) for r in [header, *table] if k < len(r)) for k in range(len(header))]
    click.echo(f"{c.base} -> {c.other}: one correction at a time (changes against {c.base}; · = unchanged)")
    for r in [header, *table]:
        click.echo("  ".join(cell.rjust(w) if k else cell.ljust(w) for k, (cell, w) in enumerate(zip(r, widths))))


register_exploration(cli)


def main(argv: list[str] | None = None) -> None:
    """Console entry point: one-line errors (usage errors too), never a traceback."""
    try:
        cli.main(args=argv, prog_name="bevgraph", standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("bevgraph: aborted", err=True)
        sys.exit(130)
    except UserError as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        click.echo(f"bevgraph: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        click.echo("bevgraph: interrupted", err=True)
        sys.exit(130)
    except BrokenPipeError:  # the reader (e.g. `| head`) has gone: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(0)
