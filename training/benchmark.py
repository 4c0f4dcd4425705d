"""The benchmark: every controller on the same suite (issue 4, "Benchmark").

Controllers (:func:`controller_list`):

* ``passive`` at a sweep of fixed coefficients: log-spaced over the damper
  range, its ends ``d_min`` and ``d_max`` included, and the scenario's nominal
  coefficient;
* ``best-passive`` (the reference), ``asymmetric-passive`` and the classical
  semi-active laws: every named spec of ``agents.known_agents()``;
* ``scheduled-passive`` and ``mpc`` (group ``adaptive``; ``--quick`` runs a
  cheap ``mpc``: replanned every 10 steps, 2 switching times);
* ``learned`` and ``shield:learned`` (the shipped policy, and the same under
  ``mpc``'s load check: ``agents.shield``; ``--quick`` checks every 10 steps);
* ``oracle`` (per-scenario schedules; ``--quick`` uses a cheap oracle: a
  small optimization budget, constant warm starts only, no cache);
* every trained model ``models/**/model.zip`` as ``sb3:PATH``.

All run on the same entries (``training.evaluate``: fixed blocks, results
independent of the number of workers) on one pool of worker processes. A
controller that cannot be built or fails while running is listed with its
reason in the table and the CSV, never silently left out.

Outputs (in ``--out``): ``benchmark.md`` (the table), ``benchmark.csv`` (one
row per controller), ``benchmark.json`` (everything, with the per-controller
summaries), ``episodes/<controller>.csv`` (per-episode rows) and the plots
``return_ci.png``, ``peak_vs_energy.png``, ``breakdown.png``,
``passive_sweep.png``, ``time_histories.png``, and the breakdown by
scenario group (``training.groups``: ``groups.md``, ``groups.csv``,
``groups.png``).

Headroom captured: ``(R - R_best-passive) / (R_oracle - R_best-passive)``
with the suite means: 0 for best-passive, 1 for the oracle.
"""
from __future__ import annotations

import csv
import io
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from terminal_entry.envs.physics.params import ScenarioError

from . import evaluate as E

PASSIVE_POINTS = 7          # log-spaced passive coefficients over [d_min, d_max] (ends included)
QUICK_PASSIVE_POINTS = 3
QUICK_EPISODES = 8
QUICK_ORACLE_BUDGET = 1500  # env steps per scenario of the cheap oracle
ADAPTIVE = ("scheduled-passive", "mpc")
QUICK_MPC = "mpc:replan=10,levels=2,switches=10/30"
SHIELDED = "shield:learned"
QUICK_SHIELDED = "shield[replan=10]:learned"
SPEED_BINS = (2.0, 3.0, 4.0, 5.0, 6.0)
MASS_BINS = 4               # quantile bins of the carrier mass


@dataclass
class Entry:
    """One controller of the benchmark and its outcome."""

    label: str
    spec: Any                      # a spec string or a picklable factory
    group: str                     # passive, reference, semi-active, oracle, learned
    env_kwargs: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    rows: list | None = None
    summary: dict | None = None
    error: str | None = None
    wall_s: float = 0.0
    note: str = ""


class CheapOracle:
    """``--quick``'s oracle: the per-scenario optimization with a small budget,
    constant warm starts only and no cache (picklable factory)."""

    label = "oracle (quick)"

    def __init__(self, budget_steps: int = QUICK_ORACLE_BUDGET):
        self.budget_steps = int(budget_steps)

    def __call__(self, env):
        from terminal_entry.agents.oracle import OracleController, OracleSettings
        return OracleController(env, OracleSettings(budget_steps=self.budget_steps, warm_specs=(),
                                                    global_steps=self.budget_steps),
                                cache_dir=None)


# --------------------------------------------------------------------------
# the controllers

def _sig(x: float, digits: int = 3) -> float:
    if x == 0:
        return 0.0
    return float(f"{x:.{digits}g}")


def damper_range(env_kwargs: Mapping | None = None) -> tuple[float, float, float]:
    """(d_min, d_max, nominal) of the environment's base scenario [N s/m]."""
    from terminal_entry.envs.physics import layout as Lo
    env = E.make_env(env_kwargs)
    p = env.core.entry(env.core.base)[0]
    return float(p[Lo.P_DMIN]), float(p[Lo.P_DMAX]), float(p[Lo.P_D])


def passive_sweep(env_kwargs: Mapping | None = None, points: int = PASSIVE_POINTS) -> list[float]:
    """Coefficients of the passive sweep: log-spaced over the range (ends
    exact), rounded to 3 significant digits, plus the nominal coefficient."""
    dmin, dmax, nominal = damper_range(env_kwargs)
    ds = [dmin] + [_sig(d) for d in np.geomspace(dmin, dmax, points)[1:-1]] + [dmax]
    if all(abs(nominal - d) > 1e-9 * d for d in ds):
        ds.append(nominal)
    return sorted(set(ds))


def law_specs() -> list[str]:
    """The named (parameterless) specs of agents.known_agents(), oracle excluded."""
    try:
        from terminal_entry import agents
        known = list(agents.known_agents())
    except Exception:
        known = ["best-passive", "asymmetric-passive", "balance", "force-limit", "skyhook"]
    out = [k for k in known if ":" not in k and k != "oracle"]
    if E.REFERENCE in out:
        out.remove(E.REFERENCE)
    return [E.REFERENCE] + out


def model_files(models_dir: str | Path | None = None) -> list[tuple[str, str]]:
    """(label, spec) of every trained model under ``models_dir`` (None: the
    shipped models, agents.MODELS_DIR, labelled ``models/...`` from whatever
    folder the benchmark runs in): ``sb3:.../model.zip`` for an SB3 (or ES)
    folder, ``plans:FOLDER`` for a plan-value folder (``plan_values.npz``)."""
    from terminal_entry.agents import MODELS_DIR
    from terminal_entry.agents.plan_values import WEIGHTS
    root = Path(models_dir) if models_dir is not None else MODELS_DIR
    if not root.is_dir():
        return []
    found = sorted([(p.parent, f"sb3:{p}") for p in root.glob("**/model.zip") if p.is_file()]
                   + [(p.parent, f"plans:{p.parent}") for p in root.glob(f"**/{WEIGHTS}") if p.is_file()])
    if models_dir is None:
        return [(Path("models", d.relative_to(root)).as_posix(), spec) for d, spec in found]
    return [(str(d), spec) for d, spec in found]


def shown_path(v):
    """``v`` with the shipped models' folder written ``models/`` (as a spec
    names it from any folder): the outputs say the same wherever the
    project is installed or checked out."""
    if not isinstance(v, str):
        return v
    from terminal_entry.agents import MODELS_DIR
    root = str(Path(MODELS_DIR).resolve())
    return v.replace(root + "/", "models/").replace(root, "models")


def model_folder(spec: str) -> Path:
    """The model folder of a :func:`model_files` spec."""
    kind, _, path = spec.partition(":")
    return Path(path).parent if kind == "sb3" else Path(path)


def controller_list(env_kwargs: Mapping | None = None, quick: bool = False, oracle: bool = True,
                    models_dir: str | Path | None = None, reference: str = E.REFERENCE) -> list[Entry]:
    """The benchmark's controllers (module doc). ``reference``: the spec of the
    paired differences and of the headroom's base (default ``best-passive``)."""
    kw = dict(env_kwargs or {})
    out = []
    for d in passive_sweep(kw, QUICK_PASSIVE_POINTS if quick else PASSIVE_POINTS):
        out.append(Entry(f"passive:{d:g}", f"passive:{d:g}", "passive", dict(kw)))
    specs = law_specs()
    if reference != E.REFERENCE:
        specs = [reference] + specs
    for s in specs:
        group = "reference" if s == reference else ("adaptive" if s in ADAPTIVE else
                                                    ("passive" if "passive" in s else "semi-active"))
        spec = QUICK_MPC if (quick and s == "mpc") else s
        out.append(Entry(f"{s} (quick)" if spec != s else s, spec, group, dict(kw)))
        if s == "learned":
            # the shipped policy under mpc's load check (agents/shield.py), beside it
            out.append(Entry(f"{SHIELDED} (quick)", QUICK_SHIELDED, "adaptive", dict(kw)) if quick
                       else Entry(SHIELDED, SHIELDED, "adaptive", dict(kw)))
    if oracle:
        if quick:
            out.append(Entry("oracle (quick)", CheapOracle(), "oracle", dict(kw)))
        else:
            out.append(Entry("oracle", "oracle", "oracle", dict(kw)))
    for label, spec in model_files(models_dir):
        out.append(Entry(label, spec, "learned", dict(kw)))
    return out


def _other_mode(kw: Mapping) -> dict:
    k = dict(kw)
    k["observation"] = "sensors" if kw.get("observation", "full") == "full" else "full"
    if k["observation"] == "full":
        k.pop("observation")
    return k


def build(entry: Entry) -> None:
    """Build the controller once here (errors recorded, not raised). A trained
    model whose spaces do not fit is retried in the other observation mode."""
    try:
        ctrl = E.load_agent(entry.spec, E.make_env(entry.env_kwargs))
    except E.AgentError as e:
        if entry.group == "learned":
            alt = _other_mode(entry.env_kwargs)
            try:
                ctrl = E.load_agent(entry.spec, E.make_env(alt))
                entry.env_kwargs = alt
                entry.note = f"observation={alt.get('observation', 'full')}"
            except E.AgentError:
                entry.error = f"failed to load: {e.reason}"
                return
        else:
            entry.error = f"failed to load: {e.reason}"
            return
    except Exception as e:  # anything else: report, do not hide
        entry.error = f"failed to load: {type(e).__name__}: {' '.join(str(e).split())}"
        return
    params = getattr(ctrl, "params", None)
    if callable(params):
        try:
            entry.params = {k: float(v) if isinstance(v, (int, float)) else shown_path(v) for k, v in params().items()}
        except Exception:
            entry.params = {}


# --------------------------------------------------------------------------
# the run

def run_benchmark(suite: str = "test", episodes: int | None = None, workers: int = 1, seed: int = 0,
                  out: str | Path | None = None, env_kwargs: Mapping | None = None, quick: bool = False,
                  oracle: bool = True, models_dir: str | Path | None = None, progress: bool | None = None,
                  controllers: list[Entry] | None = None, command: str | None = None,
                  reference: str = E.REFERENCE, skip: Sequence[str] = ()) -> dict:
    """Run the benchmark and write its outputs into ``out``. Returns
    ``{"entries", "table", "summary"}``. ``skip``: controller labels left
    out, each listed with that reason (a controller whose cost the run
    cannot afford)."""
    env_kwargs = dict(env_kwargs or {})
    if quick and episodes is None:
        episodes = QUICK_EPISODES
    entries = E.suite_entries(suite, episodes, env_kwargs)
    ctrls = controllers if controllers is not None else controller_list(env_kwargs, quick, oracle, models_dir,
                                                                        reference)
    labels = [c.label for c in ctrls]
    for label in skip:
        if label not in labels:
            raise ScenarioError("--skip", f"no controller labelled {label!r} in this benchmark "
                                          f"(labels: {', '.join(labels)})")
    for c in ctrls:
        if c.label in skip:
            c.error = "left out (--skip)"
        else:
            build(c)
    t0 = time.perf_counter()
    with E.Evaluator(workers, progress) as ev:
        for c in ctrls:
            if c.error:
                continue
            t = time.perf_counter()
            try:
                c.rows = ev.run(c.spec, entries, seed=seed, env_kwargs=c.env_kwargs, desc=c.label)
            except Exception as e:
                c.error = f"failed while running: {type(e).__name__}: {' '.join(str(e).split())}"
                c.rows = None
            c.wall_s = time.perf_counter() - t
        ref = next((c for c in ctrls if c.group == "reference" and c.rows), None)
        for c in ctrls:
            if c.rows:
                c.summary = E.summarize(c.rows, ref.rows if ref is not None else None,
                                        ref.label if ref is not None else E.REFERENCE)
        histories = _histories(ctrls, entries, seed)
    wall = time.perf_counter() - t0
    table = table_rows(ctrls)
    meta = {"suite": suite, "episodes": len(entries), "seed": int(seed), "workers": int(workers),
            "quick": bool(quick), "env_kwargs": json.loads(json.dumps(env_kwargs, default=str)),
            "wall_time_s": wall, "command": command, "skipped": sorted(set(skip)),
            "reference": ref.label if ref is not None else None,
            "history_entry": histories.get("index") if histories else None}
    if out is not None:
        write_outputs(Path(out), ctrls, table, meta, entries, histories)
    return {"entries": ctrls, "table": table, "summary": meta, "histories": histories}


def _histories(ctrls: Sequence[Entry], entries, seed):
    """Time histories of one entry for best-passive, the best semi-active
    controller (or learned policy) and the oracle. The entry: the one whose
    oracle headroom over best-passive is the median (else the median
    best-passive return)."""
    by = {c.group: [] for c in ctrls}
    for c in ctrls:
        if c.rows:
            by[c.group].append(c)
    ref = next((c for c in by.get("reference", []) if c.rows), None)
    if ref is None:
        return {}
    orc = next(iter(by.get("oracle", [])), None)
    active = [c for c in by.get("semi-active", []) + by.get("adaptive", []) + by.get("learned", [])]
    best = max(active, key=lambda c: c.summary["return"]["mean"]) if active else None
    r_ref = E.column(ref.rows, "return")
    key = E.column(orc.rows, "return") - r_ref if orc is not None else r_ref
    i = int(np.argsort(key, kind="stable")[len(key) // 2])
    out = {"index": i, "entry": dict(entries[i]), "runs": []}
    for c in [ref, best, orc]:
        if c is None:
            continue
        try:
            env = E.make_env(c.env_kwargs)
            ctrl = E.load_agent(c.spec, env)
            row, hist = E.rollout_single(ctrl, env, i, entries[i], E.episode_seed(seed, i), record=True)
            out["runs"].append({"label": c.label, "return": row["return"], "history": hist})
        except Exception as e:
            out["runs"].append({"label": c.label, "error": f"{type(e).__name__}: {e}"})
    return out


# --------------------------------------------------------------------------
# the table

TABLE_FIELDS = ("controller", "group", "parameters", "episodes", "mean_return", "return_ci_low",
                "return_ci_high", "diff_best_passive", "diff_ci_low", "diff_ci_high", "share_better",
                "peak_force_mean", "peak_force_p95", "energy_out_mean", "residual_swing_mean",
                "contact_time_mean", "damper_work_mean", "headroom_share", "wall_s", "status")


def _num(v) -> str:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    return f"{v:.0f}" if 1e3 <= abs(v) < 1e9 else f"{v:.4g}"


def _params_text(p: Mapping) -> str:
    return " ".join(f"{k}={_num(v)}" for k, v in p.items())


def table_rows(ctrls: Sequence[Entry]) -> list[dict]:
    ref = next((c for c in ctrls if c.group == "reference" and c.summary), None)
    orc = next((c for c in ctrls if c.group == "oracle" and c.summary), None)
    r_ref = ref.summary["return"]["mean"] if ref else math.nan
    r_or = orc.summary["return"]["mean"] if orc else math.nan
    span = r_or - r_ref
    rows = []
    for c in ctrls:
        row = {k: math.nan for k in TABLE_FIELDS}
        row.update(controller=c.label, group=c.group, parameters=_params_text(c.params),
                   status=c.error or ("ok" + (f" ({c.note})" if c.note else "")), wall_s=c.wall_s,
                   episodes=0)
        s = c.summary
        if s:
            d = s.get("paired_difference") or {}
            r = s["return"]["mean"]
            row.update(episodes=s["episodes"], mean_return=r, return_ci_low=s["return"]["ci_low"],
                       return_ci_high=s["return"]["ci_high"],
                       diff_best_passive=d.get("mean", math.nan), diff_ci_low=d.get("ci_low", math.nan),
                       diff_ci_high=d.get("ci_high", math.nan), share_better=d.get("share_better", math.nan),
                       peak_force_mean=s["peak_contact_force"]["mean"],
                       peak_force_p95=s["peak_contact_force"]["p95"],
                       energy_out_mean=s["energy_transferred"]["mean"],
                       residual_swing_mean=s["residual_swing"]["mean"],
                       contact_time_mean=s["contact_time"]["mean"],
                       damper_work_mean=s["damper_work"]["mean"],
                       headroom_share=(r - r_ref) / span if (math.isfinite(span) and span > 0) else math.nan)
        rows.append(row)
    return rows


def _f(v, fmt):
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)


def _pct(share) -> str:
    if share is None or not math.isfinite(share):
        return "n/a"
    v = round(100 * share)
    return f"{0 if v == 0 else v:.0f} %"


def table_markdown(rows: Sequence[Mapping], meta: Mapping, ctrls: Sequence[Entry]) -> str:
    ok = [r for r in rows if r["episodes"]]
    bad = [r for r in rows if not r["episodes"]]
    ok = sorted(ok, key=lambda r: -r["mean_return"])
    ref = next((c for c in ctrls if c.group == "reference" and c.summary), None)
    orc = next((c for c in ctrls if c.group == "oracle" and c.summary), None)
    lines = [f"# Benchmark: {meta['suite']} suite, {meta['episodes']} episodes", ""]
    env = meta.get("env_kwargs") or {}
    lines.append(f"Environment: TerminalEntry-v0 ({', '.join(f'{k}={v}' for k, v in env.items()) or 'defaults'}); "
                 f"suite `{meta['suite']}`, its first {meta['episodes']} entries, reset seed {meta['seed']} + i; "
                 "every controller on the same entries, deterministic actions.")
    if meta.get("command"):
        lines += ["", f"Reproduce: `{meta['command']}`"]
    if ref is not None:
        lines += ["", f"Reference: `{ref.label}` ({_params_text(ref.params) or 'tuned coefficient'} N s/m), "
                      f"mean return {ref.summary['return']['mean']:.4f}."]
    if ref is not None and orc is not None:
        span = orc.summary["return"]["mean"] - ref.summary["return"]["mean"]
        lines.append(f"Headroom {ref.label} -> {orc.label}: {span:+.4f} in mean return "
                     f"({100 * span / max(abs(ref.summary['return']['mean']), 1e-12):.1f} % of |R_{ref.label}|), "
                     "the room a learned policy can win.")
    rname = ref.label if ref is not None else E.REFERENCE
    lines += ["", f"| controller | parameters | mean return [95 % CI] | diff. to {rname} [95 % CI] | "
                  "peak F mean [kN] | peak F p95 [kN] | energy out [J] | residual swing [rad] | headroom captured |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in ok:
        lines.append(
            f"| {r['controller']} | {r['parameters'] or '-'} | "
            f"{r['mean_return']:.4f} [{r['return_ci_low']:.4f}, {r['return_ci_high']:.4f}] | "
            + (f"{r['diff_best_passive']:+.4f} [{r['diff_ci_low']:+.4f}, {r['diff_ci_high']:+.4f}] | "
               if math.isfinite(r["diff_best_passive"]) else "n/a | ")
            + f"{r['peak_force_mean'] / 1e3:.2f} | {r['peak_force_p95'] / 1e3:.2f} | "
            f"{r['energy_out_mean']:.1f} | {r['residual_swing_mean']:.4f} | "
            f"{_pct(r['headroom_share'])} |")
    if bad:
        lines += ["", "Not evaluated (reported, not skipped silently):", ""]
        lines += [f"- {r['controller']}: {r['status']}" for r in bad]
    notes = [r for r in ok if r["status"] != "ok"]
    if notes:
        lines += [""] + [f"- {r['controller']}: {r['status']}" for r in notes]
    lines += ["", "Return = the designer's objective, w_E * energy taken out / E_ref - w_F * peak force / F_ref. "
                  "CIs: percentile bootstrap over entries (10 000 resamples, fixed seed); the difference to "
                  f"{rname} is paired (same entries). Headroom captured = (R - R_{rname}) / "
                  f"(R_oracle - R_{rname}). Energy out: vehicle energy (with the tyre's) at the start "
                  "minus at the end; negative when the rope drive pumps energy into the swing.",
              "", f"Wall time {meta['wall_time_s']:.0f} s with {meta['workers']} worker(s)."]
    return "\n".join(lines) + "\n"


def table_csv(rows: Sequence[Mapping]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TABLE_FIELDS)
    for r in rows:
        w.writerow([E._cell(r[k]) for k in TABLE_FIELDS])
    return buf.getvalue()


# --------------------------------------------------------------------------
# plots

def _figure(w, h):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(w, h), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


GROUP_COLORS = {"passive": "#7f7f7f", "reference": "#1f77b4", "semi-active": "#2ca02c",
                "adaptive": "#ff7f0e", "oracle": "#d62728", "learned": "#9467bd"}


def plot_returns(ctrls):
    """Mean return per controller with its CI and, beside it, the paired
    difference to the reference with its CI (much narrower: same entries)."""
    done = sorted([c for c in ctrls if c.summary], key=lambda c: c.summary["return"]["mean"])
    fig = _figure(11, 0.35 * len(done) + 1.5)
    ax, ax2 = fig.subplots(1, 2, sharey=True)
    y = np.arange(len(done))
    colors = [GROUP_COLORS.get(c.group, "k") for c in done]
    m = np.array([c.summary["return"]["mean"] for c in done])
    lo = np.array([c.summary["return"]["ci_low"] for c in done])
    hi = np.array([c.summary["return"]["ci_high"] for c in done])
    ax.errorbar(m, y, xerr=[m - lo, hi - m], fmt="none", ecolor="k", capsize=3, lw=1)
    ax.scatter(m, y, c=colors, zorder=3)
    ax.set_yticks(y, [c.label for c in done])
    ax.set_xlabel("mean return (95 % bootstrap CI)")
    ax.grid(axis="x", alpha=0.3)
    ax.set_title("Return per controller")
    diffs = [c.summary.get("paired_difference") for c in done]
    if any(diffs):
        ref = next((d["reference"] for d in diffs if d), "reference")
        dm = np.array([d["mean"] if d else np.nan for d in diffs])
        dlo = np.array([d["ci_low"] if d else np.nan for d in diffs])
        dhi = np.array([d["ci_high"] if d else np.nan for d in diffs])
        ax2.errorbar(dm, y, xerr=[dm - dlo, dhi - dm], fmt="none", ecolor="k", capsize=3, lw=1)
        ax2.scatter(dm, y, c=colors, zorder=3)
        ax2.axvline(0.0, color="#1f77b4", lw=1, ls="--")
        ax2.set_xscale("symlog", linthresh=1e-3)
        ax2.set_xlabel(f"paired difference to {ref} (95 % CI; symlog)")
        ax2.grid(axis="x", alpha=0.3)
        ax2.set_title(f"Difference to {ref} on the same entries")
    return fig


# Every controller but the passive points gets its own (colour, marker): a
# colour per controller or per family of trained models (models/ALGO/...),
# a marker per member of the family, so no two lines or points look alike.
_PALETTE = ("#2ca02c", "#ff7f0e", "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#9467bd", "#98df8a",
            "#ffbb78", "#c49c94", "#f7b6d2", "#dbdb8d", "#9edae5", "#c5b0d5", "#aec7e8", "#ff9896")
_MARKERS = "osD^v<>PXh*p"


def _sweep_point(c) -> bool:
    return c.group == "passive" and isinstance(c.spec, str) and c.spec.startswith("passive:")


def _family(c) -> str:
    if c.group != "learned":
        return c.label
    parts = Path(c.label).parts
    return "/".join(parts[:-1]) if len(parts) > 1 else c.label


def controller_styles(ctrls) -> dict:
    """label -> {"color", "marker"}, distinct for every controller but the
    passive sweep's points (grey)."""
    styles, families, members = {}, {}, {}
    for c in ctrls:
        if _sweep_point(c):
            styles[c.label] = {"color": GROUP_COLORS["passive"], "marker": "o"}
            continue
        fam = _family(c)
        if fam not in families:
            families[fam] = sum(1 for f in families.values() if f >= 0) if c.group not in ("reference", "oracle") \
                else -1
        i, k = families[fam], members.setdefault(fam, -1) + 1
        members[fam] = k
        if i < 0:
            styles[c.label] = {"color": GROUP_COLORS[c.group], "marker": "*" if c.group == "oracle" else "o"}
            continue
        # past the palette's end a colour comes back with other markers
        lap = i // len(_PALETTE)
        styles[c.label] = {"color": _PALETTE[i % len(_PALETTE)], "marker": _MARKERS[(k + 4 * lap) % len(_MARKERS)]}
    return styles


def plot_peak_energy(ctrls):
    """All controllers (left; the passive sweep as a labelled grey line) and a
    zoom on the others (right), one legend entry per controller."""
    done = [c for c in ctrls if c.summary]
    styles = controller_styles(done)
    fig = _figure(12, 5.2)
    ax, zoom = fig.subplots(1, 2)

    def xy(c):
        return c.summary["energy_transferred"]["mean"], c.summary["peak_contact_force"]["mean"] / 1e3

    passive = sorted((c for c in done if _sweep_point(c)), key=lambda c: c.params.get("coefficient", 0.0))
    if passive:
        px, py = zip(*(xy(c) for c in passive))
        ax.plot(px, py, "-o", color=GROUP_COLORS["passive"], ms=5, lw=1, label="passive sweep", zorder=2)
        for k, c in enumerate(passive):
            d = c.params.get("coefficient")
            text = f"{d:g}" if d is not None else c.label
            ax.annotate(text, xy(c), textcoords="offset points", xytext=(6, -10 if k % 2 else 4), fontsize=7,
                        color="0.35")
    rest = [c for c in done if not _sweep_point(c)]
    for target in (ax, zoom):
        for c in rest:
            x, y = xy(c)
            # the reference large and underneath: laws that end up at its point stay visible
            size = 110 if c.group == "reference" else 80 if c.group == "oracle" else 36
            target.scatter([x], [y], s=size, edgecolors="k", linewidths=0.4, zorder=2 if size > 100 else 3,
                           label=c.label if target is zoom else None, **styles[c.label])
        target.grid(alpha=0.3)
        target.set_xlabel("energy taken out of the vehicle, mean [J]")
    ax.set_ylabel("peak contact force, mean [kN]")
    ax.set_title("All controllers (passive sweep labelled in N s/m)", fontsize=10)
    zoom.set_title("Zoom on the other controllers", fontsize=10)
    if rest:
        xs, ys = zip(*(xy(c) for c in rest))
        pad_x, pad_y = 0.08 * (max(xs) - min(xs) or 1.0), 0.08 * (max(ys) - min(ys) or 1.0)
        zoom.set_xlim(min(xs) - pad_x, max(xs) + pad_x)
        zoom.set_ylim(min(ys) - pad_y, max(ys) + pad_y)
        fig.legend(*zoom.get_legend_handles_labels(), loc="outside right center", fontsize=7, frameon=False)
    if passive:
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle("Peak contact force against energy taken out (suite means)")
    return fig


def _bins_mean(x, v, edges):
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
    mids, means = [], []
    for b in range(len(edges) - 1):
        sel = idx == b
        if sel.any():
            mids.append(0.5 * (edges[b] + edges[b + 1]))
            means.append(float(np.mean(v[sel])))
    return np.array(mids), np.array(means)


def plot_breakdown(ctrls):
    shown = [c for c in ctrls if c.summary and c.group != "passive"] or [c for c in ctrls if c.summary]
    fig = _figure(13, 4.8)
    axes = fig.subplots(1, 2, sharey=True)
    rows0 = shown[0].rows
    speed = E.column(rows0, "speed") if "speed" in rows0[0] else None
    mass = E.column(rows0, "carrier_mass")
    if speed is not None:
        lo, hi = float(speed.min()), float(speed.max())
        edges = np.array(SPEED_BINS) if lo >= SPEED_BINS[0] and hi <= SPEED_BINS[-1] else np.linspace(lo, hi, 5)
    q = np.unique(np.quantile(mass, np.linspace(0, 1, MASS_BINS + 1)))
    q[-1] += 1e-9
    styles = controller_styles([c for c in ctrls if c.summary])   # the same as in the other plots
    for c in shown:
        r = E.column(c.rows, "return")
        style = dict(label=c.label, ms=5, lw=1.2, **styles[c.label])
        if speed is not None:
            axes[0].plot(*_bins_mean(speed, r, edges), **style)
        if len(q) > 1:
            axes[1].plot(*_bins_mean(mass, r, q), **style)
    axes[0].set_xlabel("line speed [m/s] (bins of 1 m/s)")
    axes[1].set_xlabel(f"carrier mass [kg] ({MASS_BINS} equal-count bins)")
    axes[0].set_ylabel("mean return in the bin")
    for ax in axes:
        ax.grid(alpha=0.3)
    # outside the axes: the legend of 17 lines would cover the data
    fig.legend(*axes[0 if speed is not None else 1].get_legend_handles_labels(), loc="outside right center",
               fontsize=7, frameon=False)
    fig.suptitle("Return by line speed and by carrier mass")
    return fig


def tuned_sweep() -> dict | None:
    """The passive sweep agents saved with best-passive's tuning (``agents.tuning``:
    ``tuned.json``'s ``best-passive.sweep.file``, a CSV next to it with
    ``coefficient_Ns_per_m`` and ``mean_return``), if any:
    {"coefficients", "returns", "optimum", "optimum_return", "sample"}."""
    try:
        from terminal_entry import agents
        data = agents.load_tuned()
        ent = data["controllers"][E.REFERENCE]
        path = Path(agents.TUNED_PATH).parent / ent["sweep"]["file"]
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        xs = np.array([float(r["coefficient_Ns_per_m"]) for r in rows])
        ys = np.array([float(r["mean_return"]) for r in rows])
    except Exception:
        return None
    sample = ent.get("sample") or {}
    return {"coefficients": xs, "returns": ys, "optimum": ent.get("params", {}).get("coefficient"),
            "optimum_return": ent.get("mean_return"),
            "sample": f"{sample.get('n', '?')} train scenarios" if sample else "train"}


def plot_sweep(ctrls, meta):
    fig = _figure(7, 4.5)
    ax = fig.add_subplot()
    pts = sorted([(c.params.get("coefficient", math.nan), c.summary["return"]["mean"], c.summary["return"])
                  for c in ctrls if c.summary and c.group == "passive" and isinstance(c.spec, str)
                  and c.spec.startswith("passive:")])
    if pts:
        x = np.array([p[0] for p in pts])
        y = np.array([p[1] for p in pts])
        lo = np.array([p[2]["ci_low"] for p in pts])
        hi = np.array([p[2]["ci_high"] for p in pts])
        ax.errorbar(x, y, yerr=[y - lo, hi - y], marker="o", capsize=3,
                    label=f"passive on {meta['suite']} ({meta['episodes']} entries)", color="#7f7f7f")
    ref = next((c for c in ctrls if c.group == "reference" and c.summary), None)
    tuned = tuned_sweep()
    if tuned is not None:
        ax.plot(tuned["coefficients"], tuned["returns"], "-", color="#ff7f0e", lw=1.2,
                label=f"tuning sweep on {tuned['sample']} (agents.tuning)")
        if tuned["optimum"] is not None and tuned["optimum_return"] is not None:
            ax.plot([tuned["optimum"]], [tuned["optimum_return"]], "*", ms=12, color="#ff7f0e",
                    label=f"tuned optimum {tuned['optimum']:.0f} N s/m on {tuned['sample']}")
    if ref is not None and "coefficient" in ref.params:
        d = ref.params["coefficient"]
        ax.axvline(d, color="#1f77b4", ls="--", lw=1)
        ax.plot([d], [ref.summary["return"]["mean"]], "*", ms=14, color="#1f77b4",
                label=f"{ref.label} {d:.0f} N s/m on {meta['suite']}")
    ax.set_xscale("log")
    ax.set_xlabel("damper coefficient [N s/m]")
    ax.set_ylabel("mean return")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("Passive sweep and its optimum")
    return fig


# the scenario keys of a suite entry, as a title: name, unit
_ENTRY_UNITS = {"speed": ("line speed", "m/s"), "mass": ("carrier mass", "kg"),
                "amplitude": ("swing amplitude", "rad"), "phase": ("swing phase", "rad")}


def entry_text(entry: Mapping) -> str:
    """``speed=5.045, ...`` as ``line speed 5.05 m/s, carrier mass 500 kg, ...``."""
    out = []
    for k, v in entry.items():
        name, unit = _ENTRY_UNITS.get(k.split(".")[-1], (k, ""))
        if k.endswith("inertia"):
            continue
        out.append(f"{name} {v:.3g} {unit}".rstrip() if isinstance(v, (int, float)) else f"{name} {v}")
    return ", ".join(out)


def plot_histories(histories):
    runs = [r for r in histories.get("runs", []) if "history" in r]
    fig = _figure(4 * max(1, len(runs)), 7)
    if not runs:
        fig.text(0.5, 0.5, "no time histories", ha="center")
        return fig
    axes = fig.subplots(3, len(runs), sharex="col", sharey="row", squeeze=False)
    for j, r in enumerate(runs):
        h = r["history"]
        axes[0, j].plot(h["t"], h["contact_force"] / 1e3, color="#d62728")
        axes[1, j].plot(h["t"], h["trumpet_angle"] * 1e3, color="#1f77b4")
        axes[2, j].plot(h["t"], h["damper"], color="#2ca02c", label="coefficient")
        axes[2, j].plot(h["t"], h["damper_command"], color="#2ca02c", ls=":", lw=0.8, label="command")
        axes[2, j].set_yscale("log")
        axes[0, j].set_title(f"{r['label']}\nreturn {r['return']:.4f}", fontsize=9)
        axes[2, j].set_xlabel("t [s]")
        for i in range(3):
            axes[i, j].grid(alpha=0.3)
    axes[0, 0].set_ylabel("contact force [kN]")
    axes[1, 0].set_ylabel("trumpet angle [mrad]")
    axes[2, 0].set_ylabel("damper [N s/m]")
    axes[2, 0].legend(fontsize=7)
    e = histories.get("entry", {})
    fig.suptitle(f"Suite entry {histories.get('index')}: " + entry_text(e), fontsize=9)
    return fig


def figures(ctrls, meta, histories) -> dict:
    from .plots import figure_bytes
    if not any(c.summary for c in ctrls):
        return {}
    return {"return_ci.png": figure_bytes(plot_returns(ctrls)),
            "peak_vs_energy.png": figure_bytes(plot_peak_energy(ctrls)),
            "breakdown.png": figure_bytes(plot_breakdown(ctrls)),
            "passive_sweep.png": figure_bytes(plot_sweep(ctrls, meta)),
            "time_histories.png": figure_bytes(plot_histories(histories or {}))}


# --------------------------------------------------------------------------
# files

def write_outputs(out: Path, ctrls, table, meta, entries, histories) -> None:
    """Every file of the benchmark, committed together (all renamed only once all are written)."""
    from terminal_entry.envs.physics.run import atomic_write_many
    from . import groups as G
    from .plots import figure_bytes
    figs = figures(ctrls, meta, histories)          # rendered first: a failing plot writes nothing
    md = table_markdown(table, meta, ctrls)
    files = {out / "episodes" / f"{E.slug(c.label)}.csv": E.episodes_csv(c.rows).encode() for c in ctrls if c.rows}
    ref = next((c for c in ctrls if c.group == "reference" and c.rows), None)
    by_group = G.breakdown(ctrls, ref)
    if by_group:
        figs["groups.png"] = figure_bytes(G.figure(by_group, GROUP_COLORS))
        sweep = {c.label for c in ctrls if c.group == "passive" and str(c.spec).startswith("passive:")}
        files[out / "groups.md"] = G.markdown([r for r in by_group if r["controller"] not in sweep],
                                              ref.label).encode()      # the sweep: in groups.csv
        files[out / "groups.csv"] = E.csv_text(by_group, G.FIELDS).encode()
        md += "\nBy scenario group (speed thirds x carrier-mass halves x amplitude halves): `groups.md`.\n"
    js = {**meta, "controllers": [{"label": c.label, "spec": shown_path(c.spec) if isinstance(c.spec, str) else repr(c.spec),
                                   "group": c.group, "params": c.params, "env_kwargs": c.env_kwargs,
                                   "error": c.error, "note": c.note, "wall_s": c.wall_s,
                                   "summary": c.summary} for c in ctrls],
          "time_histories": {"index": histories.get("index"), "entry": histories.get("entry"),
                             "runs": [{k: v for k, v in r.items() if k != "history"}
                                      for r in histories.get("runs", [])]} if histories else None}
    files[out / "benchmark.csv"] = table_csv(table).encode()
    files[out / "benchmark.json"] = E._json_text(js).encode()
    files.update({out / name: data for name, data in figs.items()})
    files[out / "benchmark.md"] = md.encode()
    atomic_write_many(files)
    # a controller that failed this time leaves no earlier run's episodes under its label
    for c in ctrls:
        if not c.rows:
            (out / "episodes" / f"{E.slug(c.label)}.csv").unlink(missing_ok=True)
