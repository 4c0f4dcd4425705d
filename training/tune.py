"""Hyperparameter search with Optuna, the study in shared storage.

``tune(algo, trials, storage, study_name, ...)`` runs trials in this process
until the study holds ``trials`` finished (complete or pruned) trials; any
number of such processes, on one machine or several, work on one study when
they name the same storage:

* ``sqlite:///runs/tune/study.db`` (default): one machine, several processes
  (SQLite locks the file; a 60 s busy timeout);
* ``journal:PATH``: Optuna's append-only journal file (one machine or a
  shared file system that supports file locks);
* ``postgresql://USER:PASS@HOST/DB``: several machines (needs ``psycopg2``);
  any SQLAlchemy URL Optuna takes works.

A trial samples hyperparameters on top of ``configs/ALGO.yml``, trains for
``timesteps`` with ``training.train`` (no checkpoints), evaluates on the
``validation`` suite every ``eval_freq`` timesteps (reported to the pruner:
median pruning after the first trials) and returns the last validation mean
return. Each trial's run folder is ``runs/tune/STUDY/trial_N``.

Exact counts (:func:`run_trials`): a worker asks for a trial only while the
study holds fewer than ``trials`` trials that are finished or running, the
count and the ask under one lock file beside a local storage
(``STORAGE.trials.lock``), so K workers end with exactly ``trials``. Each
worker claims a slot number under the same lock and seeds its sampler with
``seed + slot``: two searches started on one storage with the same seed do
not repeat each other's parameters. Database URLs have no shared lock: there
the count is best effort (a worker may add one trial per worker over).
"""
from __future__ import annotations

import contextlib
import gc
import os
import socket
from pathlib import Path
from typing import Mapping

from terminal_entry.envs.physics.params import ScenarioError

from . import train as T

DEFAULT_STORAGE = "sqlite:///runs/tune/study.db"


def _rdb_storage(url: str, attempts: int = 8, **kwargs):
    """RDBStorage, tolerant of workers that start together on a new database:
    each creates the schema if it is missing, and the loser of that race gets
    an integrity or locking error; the schema is there on the next try."""
    import time

    import optuna
    from sqlalchemy.exc import IntegrityError, OperationalError
    for k in range(attempts):
        try:
            return optuna.storages.RDBStorage(url, **kwargs)
        except (IntegrityError, OperationalError):
            if k == attempts - 1:
                raise
            time.sleep(0.2 * (k + 1))


def run_workers(target, jobs, what: str = "worker") -> None:
    """Run ``target(job)`` for each job in its own spawned process (the
    workers of one shared study) and wait for all; a RuntimeError if any failed."""
    import multiprocessing as mp
    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=target, args=(job,)) for job in jobs]
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    if any(p.exitcode != 0 for p in procs):
        raise RuntimeError(f"a {what} failed (exit codes {[p.exitcode for p in procs]})")


def _lock_path(url: str) -> Path | None:
    for prefix in ("sqlite:///", "journal:"):
        if url.startswith(prefix):
            path = Path(url[len(prefix):])
            return path.with_name(path.name + ".trials.lock")
    return None


@contextlib.contextmanager
def storage_lock(url: str):
    """An exclusive lock of the workers of a local storage (no-op for database URLs)."""
    path = _lock_path(url)
    if path is None:
        yield
        return
    import fcntl
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def claim_slot(study, url: str) -> int:
    """This worker's number among all that ever worked on ``study`` (0, 1, ...)."""
    with storage_lock(url):
        k = int(study.user_attrs.get("worker_slots", 0))
        study.set_user_attr("worker_slots", k + 1)
    return k


def worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def fail_stale_trials(study, url: str) -> int:
    """Mark as failed the running trials of this machine whose process is gone
    (a killed search); returns how many. On a local storage (``url``; under
    its lock) also the running trials that name no worker: a process killed
    between asking for a trial and naming itself on it, which
    :func:`run_trials` does under the same lock, so no live worker is caught
    in between. Trials of other machines are left to the storage's heartbeat
    (database URLs)."""
    from optuna.trial import TrialState
    host = socket.gethostname()
    local = _lock_path(url) is not None
    n = 0
    with storage_lock(url):                         # a no-op for database URLs
        for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            h, _, pid = str(t.user_attrs.get("worker", "")).rpartition(":")
            if (h == host and pid.isdigit() and not _alive(int(pid))) or (local and "worker" not in t.user_attrs):
                study._storage.set_trial_state_values(t._trial_id, TrialState.FAIL)
                n += 1
    return n


def run_trials(study, objective, total: int, url: str, after_trial=None, collect: bool = False) -> None:
    """Ask, run and tell trials until ``study`` holds ``total`` trials that are
    finished (complete or pruned) or running: the count and the ask are one
    step under :func:`storage_lock`, so workers never overshoot. A trial whose
    objective raises is told failed (it does not count) and the error goes on."""
    import optuna
    from optuna.trial import TrialState
    claimed = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.RUNNING, TrialState.WAITING)
    while True:
        with storage_lock(url):
            if len(study.get_trials(deepcopy=False, states=claimed)) >= total:
                return
            trial = study.ask()
            trial.set_user_attr("worker", worker_id())
        try:
            value = objective(trial)
        except optuna.TrialPruned:
            study.tell(trial, state=TrialState.PRUNED)
        except BaseException:
            study.tell(trial, state=TrialState.FAIL)
            raise
        else:
            study.tell(trial, value)
        if after_trial is not None:
            after_trial(study)
        if collect:
            gc.collect()


def make_storage(url: str):
    if url.startswith("journal:"):
        from optuna.storages.journal import JournalFileBackend, JournalStorage
        path = Path(url[len("journal:"):])
        path.parent.mkdir(parents=True, exist_ok=True)
        return JournalStorage(JournalFileBackend(str(path)))
    if url.startswith("sqlite:///"):
        Path(url[len("sqlite:///"):]).parent.mkdir(parents=True, exist_ok=True)
        return _rdb_storage(url, engine_kwargs={"connect_args": {"timeout": 60}})
    if "://" in url:
        return _rdb_storage(url, heartbeat_interval=60, grace_period=180)
    raise ScenarioError("--storage", f"expected sqlite:///PATH, journal:PATH or a database URL, got {url!r}")


def sample(trial, algo: str) -> dict:
    """Zoo-format overrides for one trial."""
    if algo in ("ppo", "a2c"):
        n_steps = trial.suggest_categorical("n_steps", [64, 128, 256, 512])
        out = {"n_steps": n_steps,
               "gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995, 0.999]),
               "gae_lambda": trial.suggest_categorical("gae_lambda", [0.9, 0.95, 0.98]),
               "learning_rate": trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True),
               "ent_coef": trial.suggest_float("ent_coef", 1e-8, 1e-2, log=True)}
        width = trial.suggest_categorical("width", [64, 128, 256])
        log_std = trial.suggest_float("log_std_init", -2.0, 0.0)
        out["policy_kwargs"] = f"dict(net_arch=dict(pi=[{width}, {width}], vf=[{width}, {width}]), log_std_init={log_std})"
        if algo == "ppo":
            out["batch_size"] = trial.suggest_categorical("batch_size", [64, 128, 256, 512])
            out["n_epochs"] = trial.suggest_categorical("n_epochs", [5, 10, 20])
            out["clip_range"] = trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3])
        return out
    out = {"gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
           "learning_rate": trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True),
           "batch_size": trial.suggest_categorical("batch_size", [128, 256, 512]),
           "tau": trial.suggest_categorical("tau", [0.005, 0.01, 0.02])}
    width = trial.suggest_categorical("width", [64, 128, 256])
    out["policy_kwargs"] = f"dict(net_arch=[{width}, {width}])"
    if algo == "td3":
        out["noise_std"] = trial.suggest_float("noise_std", 0.05, 0.4)
    return out


def objective_for(algo: str, base: Mapping, timesteps: int, eval_freq: int, eval_episodes: int | None,
                  root: Path, n_envs: int | None, progress: bool, init: Mapping | None = None):
    import optuna

    def objective(trial):
        cfg = T.resolve_config(algo, {**base, **sample(trial, algo)}, n_envs, timesteps)
        run_dir = root / f"trial_{trial.number}"
        T.prepare_run(algo, cfg, run_dir, seed=trial.number, eval_freq=eval_freq, eval_episodes=eval_episodes,
                      checkpoint_freq=0, extra={"study_trial": trial.number,
                                                 **({"init_action": dict(init)} if init else {})})
        last = {"value": None}

        def on_eval(k, step, mean):
            last["value"] = mean
            trial.report(mean, k)
            return trial.should_prune()

        st = T.train_run(run_dir, progress_bar=progress, on_eval=on_eval, tensorboard=False)
        if st["stopped_early"]:
            raise optuna.TrialPruned()
        if last["value"] is None:     # no evaluation happened: evaluate the final policy
            rows = T.evaluate_policy_on_suite(st["model"], T._vecnormalize_of(st["model"].get_env()),
                                              "validation", eval_episodes)
            last["value"] = float(sum(r["return"] for r in rows) / len(rows))
        return last["value"]
    return objective


def tune(algo: str, trials: int, storage: str = DEFAULT_STORAGE, study_name: str | None = None,
         timesteps: int = 100_000, eval_freq: int = 25_000, eval_episodes: int | None = 50,
         n_envs: int | None = None, config=None, root="runs/tune", progress: bool = False, seed: int = 0,
         init_action: str | None = None):
    """Run trials in this process until the study has ``trials`` finished ones."""
    import optuna
    base = T.load_config(algo, config)
    T.resolve_config(algo, base, n_envs, timesteps)
    name = study_name or f"{algo}-{T.ENV_ID}"
    st = make_storage(storage)
    pruner = optuna.pruners.MedianPruner(n_startup_trials=5, n_warmup_steps=1)
    study = optuna.create_study(study_name=name, storage=st, load_if_exists=True, direction="maximize",
                                pruner=pruner)
    fail_stale_trials(study, storage)
    slot = claim_slot(study, storage)     # distinct sampler seeds across workers, reproducible per slot
    study = optuna.load_study(study_name=name, storage=st, pruner=pruner,
                              sampler=optuna.samplers.TPESampler(seed=seed + slot, n_startup_trials=5))
    run_trials(study, objective_for(algo, base, timesteps, eval_freq, eval_episodes, Path(root) / name, n_envs,
                                    progress, T.damper_action(init_action)), trials, storage, collect=True)
    return study
