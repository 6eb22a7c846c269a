"""The study report: every trial in a table, the best trial's run config, Optuna's figures.

:func:`write_study_report` writes into ``reports/sweeps/NAME/``::

    trials.csv             one row per trial: number, state, parameters, objective, the
                           objective's and the constraints' metrics, duration, folder
    best_config.yaml       the best feasible trial's run config (the base's held-out
                           evaluation, not the validation episodes): train.py takes it as it is
    figures/*.png          optimisation history, parameter importances, slice plot
                           (optuna.visualization.matplotlib; those a study cannot have yet,
                           e.g. importances before two trials completed, are left out)
    report.md, report.html the same, one document (exo_rl.evaluation.document)

The best trial is the best completed trial whose constraints all hold (Optuna's ``best_trial``
of a constrained study); with no such trial there is no best config, and the report says so.
"""

from __future__ import annotations

import csv
import io
import math
import os
import shlex
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import optuna
from optuna.trial import FrozenTrial, TrialState

from exo_rl.config.loader import dump_run_config
from exo_rl.evaluation.document import (
    Block,
    Cell,
    Code,
    Figure,
    Heading,
    Items,
    Paragraph,
    Table,
    html_page,
    markdown_page,
)
from exo_rl.evaluation.intervals import CONFIDENCE, mean_interval
from exo_rl.sweeps.config import Sweep
from exo_rl.sweeps.study import trials_of
from exo_rl.sweeps.trial import METRIC_ATTR

SEED_KEY = "train.seed"
BEST_CONFIG = "best_config.yaml"
FIGURES = "figures"


def best_trial(study: optuna.Study) -> FrozenTrial | None:
    """The best completed, feasible trial, or None."""
    try:
        return study.best_trial
    except ValueError:  # no completed trial, or none feasible
        return None


def _number(value: Any, digits: int = 4) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def _duration(trial: FrozenTrial) -> str:
    if trial.datetime_start is None or trial.datetime_complete is None:
        return "–"
    return f"{(trial.datetime_complete - trial.datetime_start).total_seconds():.0f}"


def _columns(sweep: Sweep) -> tuple[list[str], list[str]]:
    """The parameter keys and the metric keys (objective's, then constraints') of the table."""
    cfg = sweep.config
    metrics = list(dict.fromkeys([*cfg.objective.metrics, *cfg.constraints]))
    return list(cfg.space), metrics


def _row(trial: FrozenTrial, params: list[str], metrics: list[str]) -> list[str]:
    feasible = all(v <= 0.0 for v in trial.constraints.values()) if trial.constraints else None
    state = trial.state.name.lower()
    if trial.state == TrialState.PRUNED and "pruned_at_step" in trial.user_attrs:
        state += f" at step {trial.user_attrs['pruned_at_step']}"
    retried = trial.system_attrs.get("failed_trial")
    if retried is not None:
        state += f" (retry of {retried})"
    # a pruned trial's value is its last intermediate one (a training return), not the objective
    value = trial.value if trial.state == TrialState.COMPLETE else None
    return [
        str(trial.number),
        state,
        *(_number(trial.params.get(k)) for k in params),
        _number(value),
        *(_number(trial.user_attrs.get(METRIC_ATTR + k)) for k in metrics),
        "–" if feasible is None else ("yes" if feasible else "no"),
        _duration(trial),
        str(trial.user_attrs.get("folder", "")),
    ]


def _header(params: list[str], metrics: list[str]) -> list[str]:
    return [
        "trial",
        "state",
        *params,
        "objective",
        *metrics,
        "feasible",
        "duration s",
        "folder",
    ]


def _figures(study: optuna.Study, out: Path) -> list[Figure]:
    """Optuna's matplotlib figures that the study's trials allow."""
    from optuna.visualization import matplotlib as ov

    out.mkdir(parents=True, exist_ok=True)
    plots: list[tuple[str, Callable[[optuna.Study], Any], str]] = [
        (
            "history",
            ov.plot_optimization_history,
            "Each completed trial's objective and the best so far (grey: infeasible)",
        ),
        ("importances", ov.plot_param_importances, "Each parameter's importance (fANOVA)"),
        (
            "slice",
            ov.plot_slice,
            "The objective against each parameter (the key's last part), one point per trial",
        ),
    ]
    figures = []
    for name, plot, caption in plots:
        path = out / f"{name}.png"
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                axes = plot(study)
        except (ValueError, RuntimeError, ZeroDivisionError):
            path.unlink(missing_ok=True)  # too few trials for this figure yet
            continue
        first = axes.flat[0] if hasattr(axes, "flat") else axes
        figure = first.get_figure()
        for ax in figure.axes:  # dotted keys side by side overlap: the key's last part
            if "." in ax.get_xlabel():
                ax.set_xlabel(ax.get_xlabel().rsplit(".", 1)[-1], fontsize=8)
        partial = path.with_name(f".{path.stem}.{os.getpid()}.png")
        figure.savefig(partial, dpi=110, bbox_inches="tight")
        os.replace(partial, path)
        plt.close(figure)
        figures.append(Figure(path, f"{FIGURES}/{path.name}", caption))
    return figures


def seed_summary(
    trials: Sequence[FrozenTrial], params: list[str], metrics: list[str]
) -> Table | None:
    """Mean ± 95 % confidence interval over ``train.seed`` of the completed trials.

    One row per setting of the other parameters (Student's t, n - 1 degrees of freedom), one
    trial per seed (a seed run twice counts once, its latest trial); None when the space has
    no seeds.
    """
    if SEED_KEY not in params:
        return None
    others = [k for k in params if k != SEED_KEY]
    groups: dict[tuple[str, ...], dict[Any, FrozenTrial]] = {}
    for trial in sorted(trials, key=lambda t: t.number):
        if trial.state == TrialState.COMPLETE:
            key = tuple(_number(trial.params.get(k)) for k in others)
            groups.setdefault(key, {})[trial.params[SEED_KEY]] = trial
    rows = []
    for key, by_seed in groups.items():
        members = list(by_seed.values())
        seeds = sorted(by_seed)
        cells = [*key, ", ".join(map(str, seeds))]
        for read in [lambda m: m.value, *(_metric_reader(k) for k in metrics)]:
            values = np.array([read(m) for m in members], dtype=float)
            cells.append(_interval(values[np.isfinite(values)]))
        rows.append(tuple(Cell(c) for c in cells))
    header = (*others, "seeds", "objective", *metrics)
    return Table(header, tuple(rows))


def _metric_reader(key: str) -> Callable[[FrozenTrial], Any]:
    return lambda m: m.user_attrs.get(METRIC_ATTR + key, math.nan)


def _interval(values: np.ndarray) -> str:
    """'mean ± half-width (n = k)' of the 95 % interval; the mean alone below two values."""
    if values.size == 0:
        return "–"
    mean, half = mean_interval(values.tolist(), CONFIDENCE)
    if values.size < 2:
        return f"{mean:.4g} (n = 1)"
    return f"{mean:.4g} ± {half:.2g} (n = {values.size})"


def _replace(path: Path, text: str) -> None:
    """Writes ``path`` whole or not at all.

    Workers of several machines may write the report at once: each reader sees one writer's.
    """
    partial = path.with_name(f".{path.name}.{os.getpid()}")
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, path)


def _figure_blocks(figures: list[Figure]) -> list[Block]:
    return [Heading("Figures", 2), *figures] if figures else []


def write_study_report(
    study: optuna.Study, sweep: Sweep, out_dir: Path, command: Sequence[str]
) -> dict[str, Path]:
    """Writes the study's report (module docstring); returns the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    trials = trials_of(study)
    params, metrics = _columns(sweep)
    header = _header(params, metrics)
    rows = [_row(t, params, metrics) for t in trials]
    paths = {"csv": out_dir / "trials.csv", "markdown": out_dir / "report.md"}
    table = io.StringIO()
    writer = csv.writer(table)
    writer.writerow(header)
    writer.writerows(rows)
    _replace(paths["csv"], table.getvalue())
    best = best_trial(study)
    if best is not None:
        paths["best_config"] = out_dir / BEST_CONFIG
        best_run = sweep.best_run(dict(best.params))
        _replace(paths["best_config"], dump_run_config(best_run))
    figures = _figures(study, out_dir / FIGURES)
    blocks = _document(study, sweep, trials, header, rows, best, figures, command)
    _replace(paths["markdown"], markdown_page(blocks))
    paths["html"] = out_dir / "report.html"
    _replace(paths["html"], html_page(f"exo_rl sweep: {sweep.config.name}", blocks))
    return paths


def _document(
    study: optuna.Study,
    sweep: Sweep,
    trials: Sequence[FrozenTrial],
    header: list[str],
    rows: list[list[str]],
    best: FrozenTrial | None,
    figures: list[Figure],
    command: Sequence[str],
) -> list[Block]:
    cfg = sweep.config
    states = {s: sum(t.state == s for t in trials) for s in TrialState}
    counts = ", ".join(f"{n} {s.name.lower()}" for s, n in states.items() if n)
    objective = " + ".join(f"{w:g} × {k}" for k, w in cfg.objective.metrics.items())
    constraints = "; ".join(f"{k} ≤ {v:g}" for k, v in cfg.constraints.items()) or "none"
    v = cfg.validation
    summary = (
        f"Study '{study.study_name}' ({cfg.trial} trials, {cfg.sampler.type} sampler, pruner "
        f"{cfg.pruner.type}): {len(trials)} trials ({counts or 'none yet'}) of a budget of "
        f"{cfg.trials}. Objective ({cfg.objective.direction}): {objective}, of policy "
        f"'{cfg.objective.policy}', mean over the validation episodes (seeds {v.seed}.."
        f"{v.seed + v.episodes - 1}); constraints (episode means): {constraints}."
    )
    blocks: list[Block] = [
        Heading(f"exo_rl sweep: {cfg.name}", 1),
        Paragraph(summary),
        Heading("Best trial", 2),
    ]
    if best is None:
        blocks.append(Paragraph("No completed trial meets every constraint yet."))
    else:
        chosen = ", ".join(f"{k} = {_number(val, 6)}" for k, val in best.params.items())
        blocks += [
            Paragraph(
                f"Trial {best.number}: objective {_number(best.value, 6)} with {chosen}. "
                f"Its run config, with the base's held-out evaluation: `{BEST_CONFIG}` "
                f"(`python train.py --config {BEST_CONFIG}`)."
            ),
        ]
    over_seeds = seed_summary(trials, list(cfg.space), _columns(sweep)[1])
    if over_seeds is not None:
        blocks += [
            Heading("Over seeds", 2),
            over_seeds,
            Paragraph(
                "Mean ± half-width of the 95 % confidence interval of the mean over the "
                "completed trials' training seeds (Student's t).",
                note=True,
            ),
        ]
    blocks += [
        Heading("Trials", 2),
        Table(tuple(header), tuple(tuple(Cell(c) for c in row) for row in rows)),
        *_figure_blocks(figures),
        Heading("Reproduce", 2),
        Code(shlex.join(command), "sh"),
        Heading("Sweep config", 2),
        Code(sweep.path.read_text(encoding="utf-8"), "yaml", summary=str(sweep.path)),
        Heading("Notes", 2),
        Items(
            (
                "Trials are evaluated on the sweep's validation episodes, never on the base "
                "config's held-out evaluation seeds; evaluate the best config on those "
                "(`python evaluate.py --run RUN`) for numbers to report.",
                "Each trial's folder is a run folder: evaluate or resume it with evaluate.py "
                "and train.py (its command.txt has the command).",
            )
        ),
    ]
    return blocks
