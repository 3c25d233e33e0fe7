"""CLI commands of the exploration drivers (registered on the main ``bevgraph`` group)."""
from __future__ import annotations

import signal
from pathlib import Path

import click



def _sets(pairs: tuple[str, ...]) -> dict[str, str]:
    from ..cli import parse_sets  # lazily: bevgraph.cli imports this module

    return parse_sets(pairs)


def _model(model: str | None, profile: str | None, sets: tuple[str, ...]):
    from ..model import load

    return load(model, profile, cache=False, set=_sets(sets))


def _cache_dir(no_cache: bool):
    from ..cache import default_cache_dir

    return None if no_cache else default_cache_dir()


def _terminate_as_interrupt() -> None:
    """SIGTERM stops a long run like Ctrl-C: workers are stopped, rows written so far kept."""
    def handler(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, handler)


def model_options(fn):
    fn = click.option("--set", "sets", multiple=True, metavar="NAME=VALUE", help="Set an input for every design (repeatable).")(fn)
    fn = click.option("--profile", help="legacy or corrected (default: the model file's, else corrected).")(fn)
    fn = click.option("--model", type=click.Path(dir_okay=False), help="Model file (default: the final design).")(fn)
    return fn


def parallel_options(fn):
    fn = click.option("--no-cache", is_flag=True, help="Do not read or write the disk cache.")(fn)
    fn = click.option("--scheduler", metavar="ADDRESS", help="Run on this Dask distributed scheduler (e.g. tcp://127.0.0.1:8786).")(fn)
    fn = click.option("--workers", type=click.IntRange(min=1), help="Local worker processes [default: CPU count].")(fn)
    return fn


def register(group: click.Group) -> None:
    """Add the exploration commands to ``group``."""

    @group.command()
    @model_options
    @click.option("--grid", "grids", multiple=True, metavar="NAME=VALUES",
                  help="Sweep an input: a list RWD1,RWD2 or a range 30..120:10kWh (repeatable; replaces the "
                       "model file's [sweep] entry of the same name).")
    @click.option("--out", type=click.Path(dir_okay=False), help="Results CSV [default: MODEL-PROFILE-sweep.csv].")
    @click.option("--resume", is_flag=True, help="Skip the designs already in --out and add the rest.")
    @click.option("--overwrite", is_flag=True, help="Replace an existing --out.")
    @click.option("--skip-infeasible", is_flag=True, help="Skip the expensive runs of designs that fail a cheap check (not legacy).")
    @click.option("--top", type=click.IntRange(min=0), default=0, help="Then print the N best feasible designs and per-group bests.")
    @parallel_options
    def sweep(model, profile, sets, grids, out, resume, overwrite, skip_infeasible, top, workers, scheduler, no_cache):
        """Evaluate a grid of designs in parallel: one CSV row per design, written as it goes."""
        from . import engine
        from .grid import build_axes
        from .sweep import run_sweep

        m = _model(model, profile, sets)
        axes = build_axes(m, grids)
        job = engine.Job.create(model, m.profile, _sets(sets), _cache_dir(no_cache), skip_infeasible)
        out = Path(out or f"{m.name}-{m.profile}-sweep.csv")
        _terminate_as_interrupt()
        result = run_sweep(m, job, axes, out, workers=workers or engine.default_workers(), scheduler=scheduler,
                           resume=resume, overwrite=overwrite)
        frame = _read(out)
        feasible = int((frame["feasible"] == True).sum())  # noqa: E712
        click.echo(f"sweep: {result.total} designs in {out} ({result.computed} evaluated now in "
                   f"{result.seconds:.1f} s); {feasible} feasible")
        if top:
            _print_summary(out, top, None)

    @group.command()
    @click.argument("results", type=click.Path(dir_okay=False))
    @click.option("--top", type=click.IntRange(min=1), default=5, show_default=True, help="How many best designs to list.")
    @click.option("--by", "by", multiple=True, help="Group by this column (repeatable; default: configuration, motor).")
    def summary(results, top, by):
        """The best feasible designs of a sweep, overall and per configuration and motor."""
        _print_summary(Path(results), top, list(by) or None)


def _read(path: Path):
    from .recorder import read_results

    return read_results(path)


def _print_summary(path: Path, top: int, by):
    from .recorder import read_meta
    from .summary import summarize

    click.echo(summarize(_read(path), read_meta(path), top=top, by=by))


