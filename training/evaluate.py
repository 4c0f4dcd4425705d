"""Evaluate a controller on a named scenario suite (issue 4, "Evaluator").

Every controller, passive or learned, is measured the same way:

* the suite's first ``episodes`` entries (``envs.scenarios.suite(name)``) are
  run as ``reset(seed=seed + i, options=entry_i)`` on an environment built
  with ``distribution=None``, so the scenario is exactly the entry (the
  environment draws nothing); ``i`` is the entry's index in the suite.
  Seeding matters only for what is random inside an episode (sensor noise);
* the controller acts deterministically (``predict(..., deterministic=True)``);
* episodes are run in fixed blocks of :data:`BLOCK` suite entries of
  similar duration (:func:`blocks`: sorted by the entry's duration, which
  the entries alone determine), each block one batch of the native vector environment
  (``envs.vector.TerminalEntryVectorEnv``) and one batched ``predict`` per
  control step. The blocks are the same whatever the number of worker
  processes (a block is never split), so a policy sees the same batches and
  the numbers are identical with 1 or K workers; results are sorted by suite
  index;
* with ``workers > 1`` the blocks are spread over spawned processes, each
  building its own environment and controller.

Per episode (:data:`EPISODE_FIELDS`): the return, the objective and its two
terms (``objective_energy = w_E * energy_transferred / E_ref``,
``objective_peak = -w_F * peak_contact_force / F_ref``), the peak contact
force (total, trumpet, rail), the energy taken out of the vehicle
(``energy_transferred``), the residual swing amplitude, contact time, damper
work and episode length. :func:`summarize` reduces them: mean return with its
bootstrap 95 % interval, the paired difference to ``best-passive`` on the
same entries with its interval (``training.stats``, seeded), mean and 95th
percentile of the peak contact force, means of the other metrics.

Controllers come from ``agents.make_agent(spec, env)``; an unknown spec, a
missing or corrupt model file or a model whose spaces do not fit the
environment raise :class:`AgentError` (a ``ScenarioError`` on the key
``AGENT``: the CLI's one line and exit status 2). The per-scenario oracle
(a controller with ``plan``, ``agents.oracle.OracleController``) is given
the block's entries (``plan([entries])``, one per vector row) before the
reset; a controller with ``prepare(entry)`` instead is run one entry at a
time.
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import multiprocessing
import os
import pickle
import re
import sys
import time
import zipfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from terminal_entry.envs.physics.params import ScenarioError

from .stats import bootstrap_ci, paired_difference_ci

BLOCK = 16                       # suite entries per batch (fixed: results do not depend on workers)
REFERENCE = "best-passive"       # the reference of the paired difference
ENV_ID = "TerminalEntry-v0"

# metric columns of the per-episode CSV (after the suite index, seed and the entry's keys)
METRICS = ("return", "objective", "objective_energy", "objective_peak",
           "peak_contact_force", "peak_contact_force_trumpet", "peak_contact_force_rail",
           "energy_transferred", "residual_swing", "contact_time", "damper_work",
           "episode_length", "duration")
EPISODE_FIELDS = ("suite_index", "seed", "hanger", "carrier_mass") + METRICS + ("status",)
# summary metrics: name -> statistics reported
SUMMARY_METRICS = ("objective_energy", "objective_peak", "peak_contact_force",
                   "peak_contact_force_trumpet", "peak_contact_force_rail", "energy_transferred",
                   "residual_swing", "contact_time", "damper_work", "episode_length")


class AgentError(ScenarioError):
    """A controller that cannot be built: bad spec, model file, spaces (exit 2)."""

    def __init__(self, reason: str, key: str = "AGENT"):
        super().__init__(key, reason)

    def __reduce__(self):            # picklable across worker processes
        return (type(self), (self.reason, self.key))


# --------------------------------------------------------------------------
# environment, suite, controller

def make_env(env_kwargs: Mapping | None = None):
    """The single environment the controller is built against (unwrapped,
    ``distribution=None``: the scenario is exactly the reset options)."""
    from terminal_entry.envs.terminal_entry import TerminalEntryEnv
    kw = dict(env_kwargs or {})
    kw["distribution"] = None
    return TerminalEntryEnv(**kw)


def make_vector_env(n: int, env_kwargs: Mapping | None = None):
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    kw = dict(env_kwargs or {})
    kw["distribution"] = None
    return TerminalEntryVectorEnv(n, autoreset_mode="NextStep", **kw)


SUITE_FILE_SUFFIXES = (".json", ".yaml", ".yml")


def is_suite_file(name) -> bool:
    """Whether ``--suite`` names a file of entries rather than a named suite
    (a named suite wins: write ``./test`` for a file called ``test``)."""
    from terminal_entry.envs import scenarios as sc
    if not isinstance(name, (str, os.PathLike)) or (isinstance(name, str) and sc.is_suite(name)):
        return False
    return Path(name).suffix.lower() in SUITE_FILE_SUFFIXES or Path(name).exists()


def file_entries(path, env_kwargs: Mapping | None = None) -> list[dict]:
    """The entries of a suite file (``envs.scenarios.read_entries``: a JSON or
    YAML list of reset-option mappings with dotted scenario keys), each
    validated as the evaluation's ``reset(options=entry)`` takes it (the
    environment's own parameter model, contact model included) and within the
    mouth's swing limit, as the named suites are. A bad file or entry raises
    ScenarioError: ``--suite`` for the file, else the entry's key, with the
    entry's index in the reason."""
    from terminal_entry.envs import scenarios as sc
    try:
        entries = sc.read_entries(path)
    except ScenarioError as e:
        raise ScenarioError(e.key or "--suite", e.reason) from None
    core = make_env(env_kwargs).core
    name = Path(path).name
    for i, e in enumerate(entries):
        if "distribution" in e:      # a reset option, but it draws: an entry sets its scenario exactly
            raise ScenarioError("distribution", f"{name} entry {i}: not a scenario key (an entry sets the "
                                                "scenario exactly; give dotted scenario keys)")
        try:
            s = core.scenario({}, e)
        except ScenarioError as err:
            raise ScenarioError(err.key, f"{name} entry {i}: {err.reason}") from None
        except ValueError as err:           # an option the environment refuses outright
            raise ScenarioError("--suite", f"{name} entry {i}: {err}") from None
        a = s.data["swing"].get("amplitude")
        if a is not None and a > sc.max_amplitude(s):
            raise ScenarioError("swing.amplitude", f"{name} entry {i}: amplitude {a:g} rad exceeds "
                                                   f"{sc.max_amplitude(s):.4g} rad, the largest swing whose "
                                                   "sheave clears the mouth")
    return entries


def suite_label(suite) -> str:
    """The suite's name in summaries and folder names: a named suite as it is,
    a suite file by its stem."""
    return Path(suite).stem if is_suite_file(suite) else str(suite)


def suite_entries(name: str, episodes: int | None = None, env_kwargs: Mapping | None = None) -> list[dict]:
    """The first ``episodes`` entries of suite ``name`` (all by default), for
    the environment's parameter set. ``name``: a named suite
    (``envs.scenarios.suite``: ``test``, ``envelope``, ``envelope/test``, ...)
    or a suite file (:func:`file_entries`)."""
    from terminal_entry.envs import scenarios as sc
    if is_suite_file(name):
        entries = file_entries(name, env_kwargs)
    elif not sc.is_suite(name):
        raise ScenarioError("--suite", f"unknown suite {name!r}; expected one of "
                                       f"{', '.join(sc.suite_names(qualified=True))}, or a suite file "
                                       f"({', '.join(SUITE_FILE_SUFFIXES)}: a list of reset options)")
    else:
        params = (env_kwargs or {}).get("params")
        entries = sc.suite(name, params if (params is None or isinstance(params, str)) else None)
    if episodes is not None:
        if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
            raise ScenarioError("--episodes", f"expected an integer >= 1, got {episodes!r}")
        if episodes > len(entries):
            raise ScenarioError("--episodes", f"suite {str(name)!r} has {len(entries)} entries, asked for {episodes}")
        entries = entries[:episodes]
    return [dict(e) for e in entries]


def episode_seed(seed: int, index: int) -> int:
    """The reset seed of suite entry ``index`` (independent of blocks and workers)."""
    return int(seed) + int(index)


def _agent_error_text(e: BaseException) -> str:
    text = str(e) or type(e).__name__
    if isinstance(e, FileNotFoundError) and e.filename:
        text = f"{e.strerror or 'no such file'}: {e.filename}"
    elif isinstance(e, zipfile.BadZipFile):
        text = f"not a valid model file ({text})"
    return " ".join(text.split())


def shipped_model_spec(spec: str) -> str:
    """``sb3:models/...`` and ``plans:models/...[,settings]`` name a shipped
    model from any folder: a relative path that does not exist here but does
    under the installed package's ``models/`` (agents.MODELS_DIR) is
    resolved there."""
    kind, sep, rest = spec.partition(":")
    if not sep or kind not in ("sb3", "plans"):
        return spec
    where, comma, settings = rest.partition(",") if kind == "plans" else (rest, "", "")
    path = Path(where)
    if path.is_absolute() or path.exists() or not path.parts or path.parts[0] != "models":
        return spec
    from terminal_entry.agents import MODELS_DIR
    shipped = MODELS_DIR.joinpath(*path.parts[1:])
    return f"{kind}:{shipped}{comma}{settings}" if shipped.exists() else spec


def load_agent(spec, env):
    """``agents.make_agent(spec, env)`` with its errors as :class:`AgentError`.

    ``spec`` may also be a callable ``factory(env) -> controller`` (tests,
    custom controllers); it must be picklable to run with several workers.
    """
    if callable(spec) and not isinstance(spec, str):
        return spec(env)
    if not isinstance(spec, str) or not spec.strip():
        raise AgentError(f"expected a controller spec such as passive:5000, best-passive or sb3:PATH.zip, "
                         f"got {spec!r}")
    try:
        from terminal_entry import agents
    except ImportError as e:
        raise AgentError(f"cannot build {spec!r}: the agents package is not available ({e})") from None
    try:
        return agents.make_agent(shipped_model_spec(spec), env)
    except ScenarioError as e:
        raise AgentError(f"{spec}: {e}") from None
    except (ValueError, TypeError, KeyError, OSError, EOFError, zipfile.BadZipFile, RuntimeError,
            AssertionError, ImportError) as e:
        # unknown spec, missing/corrupt model, spaces that do not fit (agents/policy.py raises)
        raise AgentError(f"{spec}: {_agent_error_text(e)}") from None
    except Exception as e:  # the loader's own error classes; unpickling errors of a corrupt zip
        if type(e).__module__.split(".")[0] in ("agents", "pickle", "_pickle", "json", "torch", "zipfile",
                                                 "stable_baselines3", "gymnasium"):
            raise AgentError(f"{spec}: {_agent_error_text(e)}") from None
        raise


def agent_label(spec) -> str:
    if isinstance(spec, str):
        return spec
    return getattr(spec, "label", None) or getattr(spec, "__name__", None) or type(spec).__name__


def slug(text: str) -> str:
    """A file-name-safe form of an agent spec: ``passive:5000`` -> ``passive-5000``."""
    t = str(text)
    if t.startswith("sb3:"):
        t = "sb3:" + re.sub(r"\.zip$", "", t[4:])
    t = re.sub(r"[^A-Za-z0-9._-]+", "-", t).strip("-.")
    return t or "agent"


def default_out_dir(spec, suite: str) -> Path:
    return Path("runs") / "eval" / f"{slug(agent_label(spec))}_{slug(suite_label(suite))}"


def plans(controller) -> bool:
    """Per-scenario controllers (the oracle, ``agents.oracle.OracleController``):
    ``plan(entry)`` / ``plan([entries])`` (one per vector row) before the reset."""
    return callable(getattr(controller, "plan", None)) and getattr(controller, "needs_plan", True)


def needs_prepare(controller) -> bool:
    """Per-scenario controllers that take one entry at a time, ``prepare(entry)``."""
    return callable(getattr(controller, "prepare", None)) and not plans(controller)


# --------------------------------------------------------------------------
# rollouts

def _carrier(scenario):
    from terminal_entry.envs.scenarios import carrier_key
    node = scenario.data
    for part in carrier_key(scenario).split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return float(node)


def _hanger(scenario) -> str:
    from terminal_entry.envs.core import hanger_code
    return hanger_code(scenario.nbodies)


def _episode_row(index, seed, entry, scenario, ret, length, summary, weights) -> dict:
    e_ref, f_ref = summary["E_ref"], summary["F_ref"]
    row = {"suite_index": int(index), "seed": int(seed)}
    row.update({k: v for k, v in entry.items()})
    row.update({
        "hanger": _hanger(scenario),
        "carrier_mass": _carrier(scenario),
        "return": float(ret),
        "objective": float(summary["objective"]),
        "objective_energy": float(weights["energy"] * summary["energy_transferred"] / e_ref),
        "objective_peak": float(-weights["peak"] * summary["peak_contact_force"] / f_ref),
        "peak_contact_force": float(summary["peak_contact_force"]),
        "peak_contact_force_trumpet": float(summary["peak_contact_force_trumpet"]),
        "peak_contact_force_rail": float(summary["peak_contact_force_rail"]),
        "energy_transferred": float(summary["energy_transferred"]),
        "residual_swing": float(summary["residual_swing"]),
        "contact_time": float(summary["contact_time"]),
        "damper_work": float(summary["damper_work"]),
        "episode_length": int(length),
        "duration": float(summary["t"]),
        "status": str(summary["status"]),
    })
    return row


def _as_actions(action, n) -> np.ndarray:
    a = np.asarray(action, dtype=np.float32)
    if a.size != n:
        raise ValueError(f"the controller returned {a.size} action value(s) for {n} observation(s)")
    return a.reshape(n, 1)


def rollout_batch(controller, venv, indices, entries, seeds) -> list[dict]:
    """Run ``entries`` (suite indices ``indices``) as one batch of ``venv``
    (``len(entries)`` rows, NEXT_STEP autoreset: a finished row's later steps
    are ignored); one row of metrics per entry."""
    n = len(entries)
    if venv.num_envs != n:
        raise ValueError(f"vector env has {venv.num_envs} rows for {n} entries")
    if plans(controller):
        controller.plan([dict(e) for e in entries])
    obs, _ = venv.reset(seed=list(seeds), options={"scenarios": [dict(e) for e in entries]})
    scenarios = list(venv.scenarios)
    done = np.zeros(n, dtype=bool)
    ret = np.zeros(n)
    length = np.zeros(n, dtype=np.int64)
    summaries: list[dict | None] = [None] * n
    state = None
    start = np.ones(n, dtype=bool)
    while not done.all():
        action, state = controller.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(n, dtype=bool)
        obs, rew, term, _trunc, info = venv.step(_as_actions(action, n))
        live = ~done
        ret[live] += rew[live]
        length[live] += 1
        for r in np.flatnonzero(term & live):
            summ = info["summary"]
            summaries[r] = {k: (v[r].item() if hasattr(v[r], "item") else v[r])
                            for k, v in summ.items() if not k.startswith("_")}
        done |= term
    w = venv.core.weights
    return [_episode_row(i, s, e, sc, ret[r], length[r], summaries[r], w)
            for r, (i, e, s, sc) in enumerate(zip(indices, entries, seeds, scenarios))]


def rollout_single(controller, env, index, entry, seed, record: bool = False):
    """One entry on the single environment (per-scenario controllers, time
    histories). Returns (row, history or None); the history has per control
    step ``t``, ``contact_force``, ``trumpet_angle``, ``damper``, ``damper_command``
    and ``action`` (plus the initial state at t = 0)."""
    from terminal_entry.envs.physics import layout as Lo
    if plans(controller):
        controller.plan(dict(entry))
    elif needs_prepare(controller):
        controller.prepare(dict(entry))
    obs, info = env.reset(seed=int(seed), options=dict(entry))
    hist = None
    if record:
        hist = {"t": [0.0], "contact_force": [0.0], "trumpet_angle": [float(env.state[1 + Lo.S_PHIT])],
                "damper": [info["damper"]], "damper_command": [info["damper"]], "action": [math.nan]}
    ret, n, state, start = 0.0, 0, None, np.ones(1, dtype=bool)
    while True:
        action, state = controller.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(1, dtype=bool)
        a = _as_actions(action, 1)[0]
        obs, r, term, _trunc, info = env.step(a)
        ret += r
        n += 1
        if record:
            hist["t"].append(info["t"])
            hist["contact_force"].append(info["contact_force"])
            hist["trumpet_angle"].append(float(env.state[1 + Lo.S_PHIT]))
            hist["damper"].append(info["damper"])
            hist["damper_command"].append(info["damper_command"])
            hist["action"].append(float(a[0]))
        if term:
            break
    row = _episode_row(index, seed, entry, env.scenario, ret, n, info["summary"], env.core.weights)
    if record:
        hist = {k: np.asarray(v, float) for k, v in hist.items()}
    return row, hist


# --------------------------------------------------------------------------
# workers: one environment per env config and one controller per spec, per process

_CACHE: dict = {}


def stop_workers(pool) -> None:
    """End a process pool now: cancel its queued jobs and terminate its
    workers (an interrupted run; ``shutdown`` alone lets every worker finish
    the job it holds, minutes of labels or rollouts nobody will read, and a
    parent killed meanwhile leaves them running)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())    # CPython's executor keeps them there
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(5)


def _worker_init(single_thread: bool):
    """A worker process is one CPU's worth of work: one thread for torch (read
    at its import, which comes later, with an sb3 model) and OpenMP/MKL."""
    if single_thread:
        for k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(k, "1")


def trim_cache(limit: int = 32) -> None:
    """Forget this process's cached environments and controllers once there
    are more than ``limit`` (a design search visits thousands of parameter sets)."""
    if len(_CACHE) > limit:
        _CACHE.clear()


def _controller_for(spec, env_kwargs):
    ident = spec if isinstance(spec, str) else hashlib.sha256(pickle.dumps(spec)).hexdigest()
    key = (json.dumps(env_kwargs, sort_keys=True, default=str), ident)
    got = _CACHE.get(("agent",) + key)
    if got is None:
        env = make_env(env_kwargs)
        got = (env, load_agent(spec, env))
        _CACHE[("agent",) + key] = got
    return got


def _venv_for(n, env_kwargs):
    key = ("venv", n, json.dumps(env_kwargs, sort_keys=True, default=str))
    v = _CACHE.get(key)
    if v is None:
        v = _CACHE[key] = make_vector_env(n, env_kwargs)
    return v


class _OneTorchThread:
    """torch on one thread while a block runs (restored after): a policy's
    numbers must not depend on how many intra-op threads split its matrix
    products (a reduction's order changes the last bits), and for batches of
    16 one thread is also the fastest. A worker process is one thread anyway."""

    def __enter__(self):
        import sys
        self.torch = sys.modules.get("torch")
        if self.torch is not None:
            self.n = self.torch.get_num_threads()
            if self.n != 1:
                self.torch.set_num_threads(1)
        return self

    def __exit__(self, *exc):
        if self.torch is not None and self.n != 1:
            self.torch.set_num_threads(self.n)


def run_block(spec, env_kwargs, indices, entries, seeds) -> list[dict]:
    """Evaluate one block (in whichever process): the unit of parallel work."""
    try:
        env, controller = _controller_for(spec, env_kwargs)
    except ScenarioError as e:          # as a picklable error (a worker sends it back)
        raise AgentError(e.reason, e.key) from None
    with _OneTorchThread():
        if needs_prepare(controller):
            return [rollout_single(controller, env, i, e, s)[0] for i, e, s in zip(indices, entries, seeds)]
        return rollout_batch(controller, _venv_for(len(entries), env_kwargs), indices, entries, seeds)


def entry_duration(entry: Mapping, env_kwargs: Mapping | None = None) -> float:
    """Seconds from t = 0 until the sheave leaves the rail (the episode's length)."""
    from terminal_entry.envs.scenarios import build_scenario
    params = (env_kwargs or {}).get("params")
    return float(build_scenario(entry, params).t_end)


def blocks(entries: Sequence[Mapping], env_kwargs: Mapping | None = None, size: int = BLOCK) -> list[list[int]]:
    """Positions of ``entries`` grouped into batches of ``size``: sorted by
    episode duration (stable), so that a batch's rows end close together (a
    finished row keeps stepping until the batch's longest one ends). Depends
    only on the entries, never on the number of workers."""
    dur = np.array([entry_duration(e, env_kwargs) for e in entries])
    order = np.argsort(-dur, kind="stable")
    return [sorted(int(j) for j in order[a:a + size]) for a in range(0, len(order), size)]


PROGRESS_EVERY_S = 30.0   # progress lines when stderr is not a terminal


class LineProgress:
    """tqdm's interface for a stderr that is not a terminal (a log file, a
    pipe): a line every PROGRESS_EVERY_S seconds and one at the end, so that a
    redirected benchmark still shows it is alive."""

    def __init__(self, total: int, desc: str, every: float = PROGRESS_EVERY_S):
        self.total, self.desc, self.every = total, desc, every
        self.n = 0
        self.t0 = self.last = time.monotonic()

    def update(self, k: int) -> None:
        self.n += k
        now = time.monotonic()
        if now - self.last >= self.every and self.n < self.total:
            self.last = now
            self._line(now)

    def _line(self, now) -> None:
        print(f"{self.desc}: {self.n}/{self.total} episodes, {now - self.t0:.0f} s", file=sys.stderr, flush=True)

    def close(self) -> None:
        self._line(time.monotonic())


def progress_bar(total: int, desc: str, progress: bool | None):
    """tqdm on a terminal (or when ``progress`` is True), lines otherwise
    (``progress`` None), nothing when ``progress`` is False."""
    from tqdm import tqdm
    if progress is None and not sys.stderr.isatty():
        return LineProgress(total, desc)
    return tqdm(total=total, desc=desc, unit="ep", leave=False,
                disable=(not progress) if progress is not None else None)


class Evaluator:
    """Runs evaluations, in this process (``workers=1``) or over a pool of
    ``workers`` spawned processes kept for every evaluation it runs (the
    benchmark evaluates all its controllers on one pool)."""

    def __init__(self, workers: int = 1, progress: bool | None = None):
        if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
            raise ScenarioError("--workers", f"expected an integer >= 1, got {workers!r}")
        self.workers = int(workers)
        self.progress = progress
        self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, kind, *_):
        self.close(interrupted=kind is not None)

    def close(self, interrupted: bool = False):
        """Shut the workers down (after their jobs; ``interrupted``: now, :func:`stop_workers`)."""
        if self._pool is not None:
            if interrupted:
                stop_workers(self._pool)
            else:
                self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def _executor(self):
        if self._pool is None:
            ctx = multiprocessing.get_context("spawn")
            self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_worker_init,
                                             initargs=(True,))
        return self._pool

    def run(self, spec, entries: Sequence[Mapping], *, seed: int = 0, env_kwargs: Mapping | None = None,
            indices: Sequence[int] | None = None, desc: str | None = None) -> list[dict]:
        """Per-episode rows of ``spec`` on ``entries`` (suite indices
        ``indices``, default 0..n-1), sorted by suite index."""
        env_kwargs = dict(env_kwargs or {})
        idx = list(range(len(entries))) if indices is None else [int(i) for i in indices]
        seeds = [episode_seed(seed, i) for i in idx]
        jobs = [([idx[j] for j in b], [dict(entries[j]) for j in b], [seeds[j] for j in b])
                for b in blocks(entries, env_kwargs)]
        rows: list[dict] = []
        bar = progress_bar(len(idx), desc or agent_label(spec), self.progress)
        try:
            if self.workers == 1 or len(jobs) == 1:
                for job in jobs:
                    rows += run_block(spec, env_kwargs, *job)
                    bar.update(len(job[0]))
            else:
                futures = [self._executor().submit(run_block, spec, env_kwargs, *job) for job in jobs]
                for f, job in zip(futures, jobs):
                    rows += f.result()
                    bar.update(len(job[0]))
        finally:
            bar.close()
        rows.sort(key=lambda r: r["suite_index"])
        return rows


# --------------------------------------------------------------------------
# summaries

def _stat_block(values) -> dict:
    v = np.asarray(values, float)
    m, lo, hi = bootstrap_ci(v)
    return {"mean": m, "ci_low": lo, "ci_high": hi, "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
            "p5": float(np.percentile(v, 5)), "median": float(np.median(v)),
            "p95": float(np.percentile(v, 95)), "min": float(v.min()), "max": float(v.max())}


def column(rows, key) -> np.ndarray:
    return np.array([float(r[key]) for r in rows])


def summarize(rows: Sequence[Mapping], reference_rows: Sequence[Mapping] | None = None,
              reference: str = REFERENCE) -> dict:
    """The summary of per-episode rows (sorted by suite index). With
    ``reference_rows`` (the reference controller on the same entries) the
    paired difference of the returns, bootstrap over entries."""
    if not rows:
        raise ValueError("no episodes to summarize")
    out = {"episodes": len(rows), "return": _stat_block(column(rows, "return"))}
    if reference_rows is not None:
        a_idx = [r["suite_index"] for r in rows]
        b_idx = [r["suite_index"] for r in reference_rows]
        if a_idx != b_idx:
            raise ValueError("the reference rows are not the same suite entries")
        d, lo, hi = paired_difference_ci(column(rows, "return"), column(reference_rows, "return"))
        ref_mean = float(column(reference_rows, "return").mean())
        wins = float(np.mean(column(rows, "return") > column(reference_rows, "return")))
        out["paired_difference"] = {"reference": reference, "mean": d, "ci_low": lo, "ci_high": hi,
                                    "reference_mean_return": ref_mean, "share_better": wins}
    else:
        out["paired_difference"] = None
    for k in SUMMARY_METRICS:
        out[k] = _stat_block(column(rows, k))
    status: dict[str, int] = {}
    for r in rows:
        status[r["status"]] = status.get(r["status"], 0) + 1
    out["status"] = status
    return out


# --------------------------------------------------------------------------
# files

def _cell(v) -> str:
    if isinstance(v, float):
        return repr(v)       # shortest round-trip form: files compare exactly
    if isinstance(v, (dict, list)):
        return json.dumps(v, sort_keys=True)
    return str(v)


def csv_text(rows: Sequence[Mapping], columns: Sequence[str]) -> str:
    """CSV of row dicts in ``columns`` order (a missing key: an empty cell)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c, "")) for c in columns])
    return buf.getvalue()


def episode_columns(rows: Sequence[Mapping]) -> list[str]:
    """suite_index, seed, the entries' override keys (first-seen order), then the metrics."""
    keys: list[str] = []
    for r in rows:
        for k in r:
            if k not in EPISODE_FIELDS and k not in keys:
                keys.append(k)
    return ["suite_index", "seed"] + keys + [k for k in EPISODE_FIELDS if k not in ("suite_index", "seed")]


def episodes_csv(rows: Sequence[Mapping]) -> str:
    return csv_text(rows, episode_columns(rows))


def read_episodes_csv(path) -> list[dict]:
    """Rows of :func:`episodes_csv` back (numbers as float/int)."""
    with open(path, newline="") as f:
        rd = csv.DictReader(f)
        out = []
        for r in rd:
            row = {}
            for k, v in r.items():
                if k in ("suite_index", "seed", "episode_length"):
                    row[k] = int(v)
                elif k in ("status", "hanger", "params") or v == "":
                    row[k] = v
                else:
                    try:
                        row[k] = float(v)
                    except ValueError:
                        row[k] = v
            out.append(row)
    return out


def _json_text(obj) -> str:
    def clean(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, np.generic):
            return clean(o.item())
        return o
    return json.dumps(clean(obj), indent=2) + "\n"


def agents_fingerprint() -> str:
    """Hash of the agents package's files (code and tuned data): a cached
    reference is reused only while the controllers are unchanged."""
    try:
        from terminal_entry import agents
    except ImportError:
        return "no-agents"
    root = Path(agents.__file__).resolve().parent
    h = hashlib.sha256()
    files = [p for p in sorted(root.rglob("*")) if p.is_file() and "__pycache__" not in p.parts
             and p.suffix != ".pyc"]
    tuned = getattr(agents, "TUNED_PATH", None)         # models/baselines/tuned.json: best-passive's coefficient
    if tuned is not None and Path(tuned).is_file():
        files.append(Path(tuned))
    for p in files:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def reference_key(suite: str, n: int, seed: int, env_kwargs: Mapping, reference: str = REFERENCE,
                  entries: Sequence[Mapping] | None = None) -> dict:
    from terminal_entry.envs.scenarios import entries_fingerprint, suite_fingerprint
    params = env_kwargs.get("params")
    if is_suite_file(suite):         # a file: what it holds now, not its name
        fingerprint = entries_fingerprint(entries)
    else:
        fingerprint = suite_fingerprint(suite, params if isinstance(params, str) or params is None else None)
    return {"reference": reference, "suite": str(suite), "episodes": int(n), "seed": int(seed),
            "suite_fingerprint": fingerprint,
            "env_kwargs": json.loads(json.dumps(env_kwargs, sort_keys=True, default=str)),
            "agents": agents_fingerprint()}


def reference_rows(evaluator: Evaluator, suite: str, entries, seed: int, env_kwargs: Mapping,
                   cache_dir: Path | None, reference: str = REFERENCE) -> tuple[list[dict], bool]:
    """The reference (best-passive) on the same entries, from
    ``cache_dir/reference/`` when its key (suite, entries, seed, environment,
    a hash of the agents package and its tuned files) matches, else run (and
    cached there). Returns (rows, from_cache)."""
    key = reference_key(suite, len(entries), seed, env_kwargs, reference, entries)
    csv_path = json_path = None
    if cache_dir is not None:
        stem = f"{slug(reference)}_{slug(suite_label(suite))}"
        csv_path = Path(cache_dir) / "reference" / f"{stem}.csv"
        json_path = Path(cache_dir) / "reference" / f"{stem}.json"
        try:
            if json.loads(json_path.read_text()).get("key") == key:
                rows = read_episodes_csv(csv_path)
                if [r["suite_index"] for r in rows] == list(range(len(entries))):
                    return rows, True
        except (OSError, ValueError, KeyError, AttributeError):
            pass
    rows = evaluator.run(reference, entries, seed=seed, env_kwargs=env_kwargs, desc=f"{reference} (reference)")
    if cache_dir is not None:
        from terminal_entry.envs.physics.run import atomic_write_text
        atomic_write_text(csv_path, episodes_csv(rows))
        atomic_write_text(json_path, _json_text({"key": key}))
    return rows, False


def evaluate(spec, suite: str = "test", episodes: int | None = None, workers: int = 1, seed: int = 0,
             out: str | Path | None = None, env_kwargs: Mapping | None = None, progress: bool | None = None,
             compare: bool = True, evaluator: Evaluator | None = None, reference: str = REFERENCE) -> dict:
    """Evaluate ``spec`` on suite ``suite``; write ``episodes.csv`` and
    ``summary.json`` into ``out`` (when given). Returns
    ``{"rows", "reference_rows", "summary", "out"}``.

    The controller is built once here first, so that a bad spec is refused
    before anything runs. ``compare``: also evaluate ``best-passive`` (unless
    ``spec`` is it) for the paired difference, cached in ``out/reference``;
    ``reference``: another spec to compare with (e.g. ``best-passive:3000``).
    """
    env_kwargs = dict(env_kwargs or {})
    entries = suite_entries(suite, episodes, env_kwargs)
    env = make_env(env_kwargs)
    ctrl = load_agent(spec, env)                # bad input: refused before anything runs
    statistics = _statistics_of(spec, ctrl)
    if compare and spec != reference:
        try:
            load_agent(reference, env)
        except AgentError as e:
            raise AgentError(f"the reference {reference} cannot be built ({e.reason}); "
                             "pass --no-reference to evaluate without it") from None
    own = evaluator is None
    ev = evaluator or Evaluator(workers, progress)
    t0 = time.perf_counter()
    try:
        rows = ev.run(spec, entries, seed=seed, env_kwargs=env_kwargs)
        wall = time.perf_counter() - t0
        ref, cached = None, False
        if compare:
            if spec == reference:
                ref = rows
            else:
                ref, cached = reference_rows(ev, suite, entries, seed, env_kwargs, out, reference)
    finally:
        if own:
            ev.close(interrupted=sys.exc_info()[0] is not None)
    summary = {"agent": agent_label(spec), "suite": str(suite), "seed": int(seed), "workers": ev.workers,
               "env_kwargs": json.loads(json.dumps(env_kwargs, default=str)),
               "wall_time_s": wall, **summarize(rows, ref, reference)}
    if statistics is not False:
        summary["statistics"] = statistics
    if isinstance(spec, str) and spec.strip().lower() == "learned":
        from terminal_entry.agents import learned_spec
        summary["model"] = learned_spec()                     # what `learned` resolved to
    if compare:
        summary["reference_from_cache"] = cached
    if out is not None:
        from terminal_entry.envs.physics.run import atomic_write_many
        out = Path(out)
        atomic_write_many({out / "episodes.csv": episodes_csv(rows).encode(),     # both or neither
                           out / "summary.json": _json_text(summary).encode()})
    return {"rows": rows, "reference_rows": ref, "summary": summary, "out": out}


def _statistics_of(spec, ctrl):
    """An sb3 model's normalization statistics file (None: none found, said
    on stderr: the policy then sees raw observations); False: not a model."""
    if not (isinstance(spec, str) and (spec.strip().lower().startswith("sb3:") or spec.strip().lower() == "learned")):
        return False
    from terminal_entry.agents.policy import SB3Agent, normalization_candidates
    if not isinstance(ctrl, SB3Agent):
        return False                      # learned resolved to a plan-value policy: it normalizes its own inputs
    path = ctrl.params().get("statistics")
    if path is None:
        model = Path(str(getattr(ctrl, "name", spec)).strip()[4:])     # "sb3:PATH" (learned: resolved)
        print(f"warning: {spec.strip()}: no normalization statistics (looked for "
              f"{', '.join(p.name if p.parent == model.parent else str(p) for p in normalization_candidates(model))}); "
              "the policy sees raw observations", file=sys.stderr)
    return path


def summary_text(summary: Mapping) -> str:
    """A few lines for the terminal."""
    r = summary["return"]
    lines = [f"{summary['agent']} on {summary['suite']} ({summary['episodes']} episodes): "
             f"mean return {r['mean']:.4f} [{r['ci_low']:.4f}, {r['ci_high']:.4f}] (95 % CI)"]
    d = summary.get("paired_difference")
    if d:
        lines.append(f"  vs {d['reference']}: {d['mean']:+.4f} [{d['ci_low']:+.4f}, {d['ci_high']:+.4f}] "
                     f"(paired; better on {100 * d['share_better']:.0f} % of entries)")
    p = summary["peak_contact_force"]
    lines.append(f"  peak contact force mean {p['mean']:.0f} N, p95 {p['p95']:.0f} N; energy taken out "
                 f"{summary['energy_transferred']['mean']:.1f} J; residual swing "
                 f"{summary['residual_swing']['mean']:.4f} rad; contact time {summary['contact_time']['mean']:.3f} s")
    return "\n".join(lines)
