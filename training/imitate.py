"""Imitation of the ``mpc`` expert by DAgger (``terminal-entry imitate``).

Why: ``mpc`` takes about half of the oracle's headroom but replans by rolling
its plans out on the simulator (tens of ms per control step); PPO from
scratch only refines ``best-passive``. A network fitted to the expert's
actions acts in microseconds. Plain behaviour cloning trains on the
expert's states only and drifts off them; DAgger (Ross, Gordon & Bagnell,
2011) rolls out the current policy and labels the states *it* visits with
the expert's action there, aggregating the data over iterations.

The loop (``imitate``):

* iteration 0 rolls out the expert; iteration ``i >= 1`` rolls out the
  policy fitted after iteration ``i - 1``, each control step played by the
  expert with probability ``beta ** i`` (a per-entry generator: the mixture
  does not depend on workers), else by the policy;
* every visited state is labelled with the expert's action there, a fresh
  replan from the observed state (``agents.mpc.MPC.label``: no plan carried
  over, so the label is a function of the observation and the step index).
  Only inside the expert's planning window (``lead`` steps before the mouth
  to the hinge) does the command matter; outside it the label is
  ``best-passive``'s action (what the expert plays there; no replan) and
  the sample's loss weight is ``passive_weight``;
* the policy is refitted from its seeded initialization on all the data
  so far (supervised: the mean of an SB3 ``ActorCriticPolicy`` by weighted
  MSE, or, with ``action: discrete:K``, its logits by weighted cross
  entropy against the level nearest the label); the observation statistics
  (``vecnormalize.json``) are the data's;
* the policy is scored on the first ``validation_episodes`` entries of
  ``DIST/validation`` (the project's evaluator, deterministic), beside
  ``best-passive`` and the expert on the same entries (run once).

Training entries come from ``DIST/train`` (``train_suite``), ``episodes``
new ones per iteration, cycling through the suite. Entries are collected in
fixed blocks of ``block`` rows (sorted by duration, as the evaluator's), so
the data set is the same for any ``--workers``; with the seed, a run is
deterministic on CPU.

Run folder (default ``runs/imitate/TerminalEntry-v0_SEED/``): ``config.yml``
(resolved, keyed by the env id), ``args.json``, ``iter_K/model.zip`` +
``vecnormalize.json`` per iteration, ``model.zip`` (the last) and ``best/``
(the best on validation), ``iterations.csv`` and ``iterations.json`` (per
iteration: samples, loss, validation return, paired differences with 95 %
intervals), ``validation/`` (per-episode rows of every validation run),
``dataset.npz`` (the aggregated samples, after every iteration:
``--resume`` goes on from it), ``status.json``. Every model loads
as ``sb3:RUN/model.zip`` (``agents.model_files``: nothing unpickled).
"""
from __future__ import annotations

import io
import json
import math
import sys
import time
from pathlib import Path
from typing import Mapping

import numpy as np
import yaml

from terminal_entry.envs.physics.params import ScenarioError
from terminal_entry.envs.physics.run import atomic_write_bytes, atomic_write_npz, atomic_write_text

from .evaluate import _json_text

ENV_ID = "TerminalEntry-v0"
ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = ROOT / "configs" / "imitate.yml"
DEFAULTS = {
    "distribution": "envelope",   # the scenario distribution (its train / validation suites, the expert's load range)
    "expert": "mpc",              # an mpc spec; its carrier range defaults to the distribution's
    "iterations": 3,              # DAgger iterations (0: the expert's own rollouts)
    "episodes": 40,               # new training entries per iteration
    "train_suite": None,          # default DIST/train; or a suite file
    "beta": 0.0,                  # iteration i >= 1 plays the expert with probability beta ** i per step
    "passive_weight": 0.25,       # loss weight of states outside the planning window
    "episode_balance": False,     # every episode weighs the same (else every window step)
    "action": "discrete:16",      # policy head: discrete:K (cross entropy) or continuous (MSE); see docs
    "net_arch": [64, 64],
    "log_std_init": -2.0,         # the Gaussian's std for a later RL fine-tuning (deterministic acting ignores it)
    "init_action": None,          # continuous head: start its mean at this damper (best-passive); None: SB3's init
    "epochs": 60,
    "batch_size": 256,
    "learning_rate": 1e-3,
    "weight_decay": 0.0,
    "validation_suite": None,     # default DIST/validation; never a held-out suite
    "validation_episodes": 30,    # its first N entries (0: no validation)
    "block": 4,                   # entries per collection batch (the unit of parallel work)
}
_POSITIVE_INTS = ("iterations", "episodes", "epochs", "batch_size", "block")


# --------------------------------------------------------------------------
# configuration

def load_config(path=None, env_id: str = ENV_ID) -> dict:
    """The settings of ``env_id`` in the YAML file ``path`` (default
    ``configs/imitate.yml``), as written."""
    from .train import config_section
    return config_section(path if path is not None else DEFAULT_CONFIG, env_id)


def _number(key, v, lo=None, hi=None, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not float(v).is_integer()):
        raise ScenarioError(f"config.{key}", f"expected {'an integer' if integer else 'a number'}, got {v!r}")
    v = int(v) if integer else float(v)
    if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
        rng = f"from {lo} to {hi}" if hi is not None else f">= {lo}"
        raise ScenarioError(f"config.{key}", f"expected a value {rng}, got {v!r}")
    return v


def merged_settings(defaults: Mapping, config: Mapping, overrides: Mapping | None) -> dict:
    """``defaults`` updated by the file's ``config`` and then by the
    ``overrides`` that are not None; an unknown key is refused by name."""
    cfg = dict(defaults)
    for k, v in {**dict(config), **{k: v for k, v in (overrides or {}).items() if v is not None}}.items():
        if k not in defaults:
            raise ScenarioError(f"config.{k}", f"unknown setting (known: {', '.join(defaults)})")
        cfg[k] = v
    return cfg


def check_net_arch_and_distribution(cfg: Mapping, widest: int = 4096) -> None:
    """``net_arch`` a list of layer widths, ``distribution`` a known one (ScenarioError naming the key)."""
    from terminal_entry.envs.scenarios import DISTRIBUTIONS
    arch = cfg["net_arch"]
    if not isinstance(arch, list) or not arch or not all(type(n) is int and 1 <= n <= widest for n in arch):
        raise ScenarioError("config.net_arch", f"expected a list of layer widths (integers 1 to {widest}), "
                                               f"got {arch!r}")
    if cfg["distribution"] not in DISTRIBUTIONS:
        raise ScenarioError("config.distribution", f"unknown distribution {cfg['distribution']!r}; expected "
                                                   f"one of {', '.join(DISTRIBUTIONS)}")


def resolve_suites(cfg: dict) -> None:
    """``train_suite`` / ``validation_suite``: default the distribution's; a
    held-out suite is refused (never trained or selected on)."""
    from terminal_entry.envs.scenarios import held_out, is_suite
    d = cfg["distribution"]
    cfg["train_suite"] = cfg["train_suite"] or f"{d}/train"
    cfg["validation_suite"] = cfg["validation_suite"] or f"{d}/validation"
    for k in ("train_suite", "validation_suite"):
        if not isinstance(cfg[k], str):
            raise ScenarioError(f"config.{k}", f"expected a suite name or file, got {cfg[k]!r}")
        if is_suite(cfg[k]) and held_out(cfg[k]):
            raise ScenarioError(f"config.{k}", f"{cfg[k]} is held out: never trained or selected on")


def resolve_config(config: Mapping, overrides: Mapping | None = None) -> dict:
    """The validated settings (defaults filled in, overrides applied); a bad
    or unknown key raises ``ScenarioError`` naming it (exit 2)."""
    from terminal_entry.envs.core import action_levels
    cfg = merged_settings(DEFAULTS, config, overrides)
    for k in _POSITIVE_INTS:
        cfg[k] = _number(k, cfg[k], 1, integer=True)
    cfg["validation_episodes"] = _number("validation_episodes", cfg["validation_episodes"], 0, integer=True)
    cfg["beta"] = _number("beta", cfg["beta"], 0.0, 1.0)
    cfg["passive_weight"] = _number("passive_weight", cfg["passive_weight"], 0.0)
    if not isinstance(cfg["episode_balance"], bool):
        raise ScenarioError("config.episode_balance", f"expected true or false, got {cfg['episode_balance']!r}")
    cfg["learning_rate"] = _number("learning_rate", cfg["learning_rate"], 1e-8, 1.0)
    cfg["weight_decay"] = _number("weight_decay", cfg["weight_decay"], 0.0)
    cfg["log_std_init"] = _number("log_std_init", cfg["log_std_init"], -20.0, 2.0)
    check_net_arch_and_distribution(cfg)
    try:
        action_levels(cfg["action"])
    except ValueError as e:
        raise ScenarioError("config.action", str(e).removeprefix("action: ")) from None
    d = cfg["distribution"]
    resolve_suites(cfg)
    if cfg["init_action"] is not None:
        from .train import damper_action
        try:
            damper_action(cfg["init_action"], option="config.init_action")
        except ScenarioError as e:
            raise ScenarioError("config.init_action", e.reason) from None
        if cfg["action"] != "continuous":
            raise ScenarioError("config.init_action", f"starts a continuous head at a coefficient; not for "
                                                      f"action {cfg['action']} (set it to null)")
    cfg["expert"] = expert_spec(cfg["expert"], d)
    return cfg


def expert_spec(spec, distribution_name: str) -> str:
    """The expert's spec with its load range made explicit: ``mpc``'s
    carrier range is the training distribution's (the environment that
    replays entries draws none, and mpc would take the default
    distribution's)."""
    from terminal_entry.agents.mpc import parse_mpc
    from terminal_entry.envs.core import EnvCore
    from terminal_entry.envs.scenarios import carrier_key, distribution, value_at
    if not isinstance(spec, str) or spec.strip().partition(":")[0].strip().lower() != "mpc":
        raise ScenarioError("config.expert", f"expected an mpc spec (mpc or mpc:key=value,...), got {spec!r}")
    name, _, arg = spec.strip().partition(":")
    try:
        st = parse_mpc(arg)
    except ValueError as e:
        raise ScenarioError("config.expert", str(e)) from None
    if st["mass"] == "auto" or st["loads"] == "auto":
        which = "mass=auto" if st["mass"] == "auto" else "loads=auto"
        raise ScenarioError("config.expert", f"{which} estimates the load from the history; a label must be a "
                                             "function of the state (give mass=KG or leave it out, loads=range)")
    if st["carrier"] is None:
        base = EnvCore(distribution=None).base
        r = distribution(distribution_name).carrier_range(float(value_at(base.data, carrier_key(base))))
        if r is not None:
            arg = ",".join([p for p in arg.split(",") if p.strip()] + [f"carrier={r[0]:g}/{r[1]:g}"])
    return "mpc" + (f":{arg}" if arg else "")


def entries_of(suite: str, key: str) -> list[dict]:
    from .evaluate import suite_entries
    try:
        return suite_entries(suite)
    except ScenarioError as e:
        raise ScenarioError(f"config.{key}", e.reason) from None


# --------------------------------------------------------------------------
# collection (one block of entries; runs in a worker process)

def _entry_rng(seed: int, iteration: int, index: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64([int(seed), int(iteration), int(index)]))


def collect_block(expert: str, policy_path: str | None, beta: float, seed: int, iteration: int,
                  indices, entries) -> dict:
    """Roll ``entries`` (train-suite ``indices``) out as one vector batch: each
    step played by the expert with probability ``beta`` (1 without a
    policy), else by the policy; every live row labelled by the expert.
    Returns the samples (obs, label, window, step, entry) and per-entry returns."""
    from terminal_entry.agents import make_agent
    from terminal_entry.agents.policy import load_sb3_agent
    from .evaluate import _OneTorchThread, make_vector_env
    n = len(entries)
    venv = make_vector_env(n)
    mpc = make_agent(expert, venv)
    policy = load_sb3_agent(policy_path, venv) if policy_path is not None else None
    rngs = [_entry_rng(seed, iteration, i) for i in indices]
    obs, _ = venv.reset(seed=[int(i) for i in indices], options={"scenarios": [dict(e) for e in entries]})
    done = np.zeros(n, dtype=bool)
    ret = np.zeros(n)
    expert_steps = np.zeros(n, dtype=np.int64)
    out = {k: [] for k in ("obs", "label", "window", "step", "entry")}
    k = 0
    label_s = 0.0
    with _OneTorchThread():
        while not done.all():
            live = np.flatnonzero(~done)
            q = mpc.view(obs[live])
            t0 = time.perf_counter()
            lab = mpc.label(obs[live], k)
            label_s += time.perf_counter() - t0
            act = lab.copy()
            if policy is not None:
                pa = policy.predict(obs[live])[0].reshape(-1)
                use_expert = np.array([rngs[j].random() < beta for j in live])
                act = np.where(use_expert, lab, pa)
                expert_steps[live] += use_expert
            else:
                expert_steps[live] += 1
            out["obs"].append(obs[live].astype(np.float32))
            out["label"].append(lab)
            out["window"].append(np.array([mpc.replans_at(q, j) for j in range(len(live))]))
            out["step"].append(np.full(len(live), k, dtype=np.int64))
            out["entry"].append(np.asarray(indices, dtype=np.int64)[live])
            a = np.zeros((n, 1), dtype=np.float32)
            a[live, 0] = act
            obs, rew, term, _trunc, _info = venv.step(a)
            ret[live] += rew[live]
            done |= term
            k += 1
    venv.close()
    res = {key: np.concatenate(v) for key, v in out.items()}
    res.update(returns=ret, expert_steps=expert_steps, label_seconds=label_s,
               replans=int(mpc.stats["replans"]), indices=np.asarray(indices, dtype=np.int64))
    return res


def blocks_of(entries, size: int) -> list[list[int]]:
    """Positions of ``entries`` in batches of ``size``, longest episodes first
    (they start first on the workers; the batches never depend on workers)."""
    from .evaluate import blocks
    return blocks(entries, None, size)


def collect(pool, expert, policy_path, beta, seed, iteration, indices, entries, block) -> dict:
    jobs = [([indices[j] for j in b], [entries[j] for j in b]) for b in blocks_of(entries, block)]
    if pool is None:
        parts = [collect_block(expert, policy_path, beta, seed, iteration, *j) for j in jobs]
    else:
        futures = [pool.submit(collect_block, expert, policy_path, beta, seed, iteration, *j) for j in jobs]
        parts = [f.result() for f in futures]
    order = np.argsort(np.concatenate([p["indices"] for p in parts]), kind="stable")
    res = {k: np.concatenate([p[k] for p in parts]) for k in ("obs", "label", "window", "step", "entry")}
    # samples sorted by (entry, step): the data set does not depend on the blocks' completion order
    srt = np.lexsort((res["step"], res["entry"]))
    res = {k: v[srt] for k, v in res.items()}
    res["returns"] = np.concatenate([p["returns"] for p in parts])[order]
    res["expert_share"] = float(sum(p["expert_steps"].sum() for p in parts) / max(1, len(res["obs"])))
    res["label_seconds"] = float(sum(p["label_seconds"] for p in parts))
    res["replans"] = int(sum(p["replans"] for p in parts))
    return res


# --------------------------------------------------------------------------
# the supervised fit

def statistics_of(obs: np.ndarray):
    """Observation statistics of the data (VecNormalize's arithmetic, clip 10)."""
    from terminal_entry.agents.model_files import Statistics
    x = np.asarray(obs, dtype=np.float64)
    return Statistics(x.mean(axis=0), x.var(axis=0), clip_obs=10.0, epsilon=1e-8, norm_obs=True,
                      extra={"obs_count": float(len(x))})


def new_model(cfg: Mapping, seed: int):
    """A fresh, seeded SB3 PPO model on the distribution's environment with
    the configured head; its policy is what the fit trains (saved as a
    normal PPO archive: sb3:PATH, PPO.load and train's fine-tuning read it)."""
    import torch as th
    from stable_baselines3 import PPO
    from terminal_entry.envs.vector import SB3VecEnv
    env = SB3VecEnv(1, distribution=cfg["distribution"], action=cfg["action"])
    arch = list(cfg["net_arch"])
    kw = {"net_arch": {"pi": arch, "vf": arch}}
    if cfg["action"] == "continuous":
        kw["log_std_init"] = float(cfg["log_std_init"])
    th.manual_seed(int(seed))
    model = PPO("MlpPolicy", env, policy_kwargs=kw, seed=int(seed), device="cpu", n_steps=64, batch_size=64)
    if cfg.get("init_action") is not None:
        # a fresh network's mean is near 0 (8.9 kN s/m) everywhere; started at
        # best-passive, states the data says little about stay closer to it.
        # Only the bias: SB3's init already makes the head's weights small
        # (gain 0.01), and shrinking them further (train.set_initial_action)
        # stalls the supervised fit's gradients into the hidden layers
        from .train import damper_action
        with th.no_grad():
            model.policy.action_net.bias.fill_(float(damper_action(cfg["init_action"])["action"]))
    return model


def _head(policy, x):
    features = policy.extract_features(x, policy.pi_features_extractor)
    return policy.action_net(policy.mlp_extractor.forward_actor(features))


def targets(labels: np.ndarray, action: str) -> np.ndarray:
    """Regression targets (continuous) or the index of the nearest level (discrete:K)."""
    from terminal_entry.envs.core import action_levels
    levels = action_levels(action)
    if levels is None:
        return np.asarray(labels, dtype=np.float32)
    return np.rint((np.clip(labels, -1.0, 1.0) + 1.0) * 0.5 * (len(levels) - 1)).astype(np.int64)


def fit(model, obs, labels, weights, stats, cfg: Mapping, seed: int) -> list[float]:
    """Fit the actor of ``model.policy`` to the labels (weighted MSE of the
    mean, or weighted cross entropy of the logits for discrete:K); returns the
    weighted loss on all the data before training and after each epoch."""
    import torch as th
    th.set_num_threads(1)          # one core; reductions in one order (deterministic)
    policy = model.policy
    policy.set_training_mode(True)
    x = th.as_tensor(stats.normalize(np.asarray(obs, dtype=np.float32)), dtype=th.float32)
    discrete = cfg["action"] != "continuous"
    y = th.as_tensor(targets(labels, cfg["action"]))
    w = th.as_tensor(np.asarray(weights, dtype=np.float32))
    params = list(policy.mlp_extractor.policy_net.parameters()) + list(policy.action_net.parameters())
    opt = th.optim.Adam(params, lr=float(cfg["learning_rate"]), weight_decay=float(cfg["weight_decay"]))

    def loss_of(xb, yb, wb):
        out = _head(policy, xb)
        if discrete:
            per = th.nn.functional.cross_entropy(out, yb, reduction="none")
        else:
            per = (out[:, 0] - yb) ** 2
        return (per * wb).sum() / wb.sum().clamp_min(1e-12)

    with th.no_grad():
        losses = [float(loss_of(x, y, w))]
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    n, bs = len(x), int(cfg["batch_size"])
    for _ in range(int(cfg["epochs"])):
        perm = th.as_tensor(rng.permutation(n))
        for s in range(0, n, bs):
            idx = perm[s:s + bs]
            opt.zero_grad()
            loss = loss_of(x[idx], y[idx], w[idx])
            loss.backward()
            opt.step()
        with th.no_grad():
            losses.append(float(loss_of(x, y, w)))
    policy.set_training_mode(False)
    return losses


def save_policy(folder: Path, model, stats) -> Path:
    """``folder/model.zip`` (an SB3 PPO archive) and ``folder/vecnormalize.json``."""
    folder = Path(folder)
    atomic_write_text(folder / "vecnormalize.json", stats.to_json())
    buf = io.BytesIO()
    model.save(buf)
    atomic_write_bytes(folder / "model.zip", buf.getvalue())
    return folder / "model.zip"


def sample_weights(window: np.ndarray, passive_weight: float, episodes: np.ndarray | None = None) -> np.ndarray:
    """Loss weights: 1 in the planning window, ``passive_weight`` outside.
    ``episodes`` (an episode id per sample): each episode's samples scaled so
    that every episode weighs the same in all (the mean window weight stays
    1): a slow entry has five times the window steps of a fast one, where a
    wrong command costs the most."""
    window = np.asarray(window, dtype=bool)
    w = np.where(window, 1.0, float(passive_weight))
    if episodes is not None:
        _, inv = np.unique(np.asarray(episodes), return_inverse=True)
        per = np.bincount(inv, weights=window.astype(np.float64))
        w = w / np.maximum(per[inv], 1.0) * (window.sum() / max(1, int((per > 0).sum())))
    return w.astype(np.float32)


def episode_ids(entry: np.ndarray, iteration: np.ndarray) -> np.ndarray:
    return np.asarray(iteration, dtype=np.int64) * 1_000_000 + np.asarray(entry, dtype=np.int64)


# --------------------------------------------------------------------------
# validation

def _paired(a, b) -> dict:
    from .stats import paired_difference_ci
    m, lo, hi = paired_difference_ci(a, b)
    return {"mean": m, "ci_low": lo, "ci_high": hi}


def validation_report(policy_rows, passive_rows, expert_rows) -> dict:
    from .evaluate import column
    p, b, e = (column(r, "return") for r in (policy_rows, passive_rows, expert_rows))
    gain = float(e.mean() - b.mean())
    return {"mean_return": float(p.mean()), "vs_best_passive": _paired(p, b), "vs_expert": _paired(p, e),
            "expert_vs_best_passive": _paired(e, b),
            "expert_gain_captured": float((p.mean() - b.mean()) / gain) if gain > 0 else None,
            "p95_peak_contact_force": float(np.percentile(column(policy_rows, "peak_contact_force"), 95))}


def per_step_seconds(path, repeats: int = 2000) -> float:
    """Wall time of one control step of the policy (one observation, the
    project's SB3Agent: normalization, forward pass, clip)."""
    from terminal_entry.agents.policy import load_sb3_agent
    from .evaluate import make_env
    env = make_env()
    agent = load_sb3_agent(path, env)
    obs, _ = env.reset(seed=0)
    for _ in range(50):
        agent.predict(obs)
    t0 = time.perf_counter()
    for _ in range(repeats):
        agent.predict(obs)
    return (time.perf_counter() - t0) / repeats


# --------------------------------------------------------------------------
# the run

def default_run_dir(seed: int, root="runs") -> Path:
    return Path(root) / "imitate" / f"{ENV_ID}_{seed}"


ITER_COLUMNS = ("iteration", "beta", "episodes", "samples", "window_samples", "expert_share", "rollout_mean_return",
                "loss_start", "loss_end", "val_mean_return", "val_vs_best_passive", "val_vs_best_passive_low",
                "val_vs_best_passive_high", "val_vs_expert", "val_vs_expert_low", "val_vs_expert_high",
                "val_expert_gain_captured", "label_s", "fit_s", "wall_s")


def read_run(run_dir) -> tuple[dict, dict]:
    """(resolved config, args) of an imitate run folder; ScenarioError if it is not one."""
    p = Path(run_dir)
    try:
        cfg = yaml.safe_load((p / "config.yml").read_text())[ENV_ID]
        args = json.loads((p / "args.json").read_text())
        json.loads((p / "iterations.json").read_text())
        if args.get("method") != "dagger" or not (p / "dataset.npz").is_file():
            raise ValueError
    except (OSError, ValueError, KeyError, TypeError, yaml.YAMLError):
        raise ScenarioError("--resume", f"{str(p)!r} is not an imitate run folder with a finished iteration") from None
    return resolve_config(cfg), args


def imitate(cfg: Mapping, run_dir, seed: int = 0, workers: int = 1, progress: bool = True,
            config_file: str | None = None, resume: bool = False) -> dict:
    """Run DAgger with the resolved settings ``cfg`` into ``run_dir``; returns
    the status. ``resume``: go on from the run's last finished iteration to
    ``cfg["iterations"]`` (its data set, references and policy read back: the
    same numbers as a run planned that long)."""
    import torch as th
    from .evaluate import Evaluator, episodes_csv, read_episodes_csv
    run_dir = Path(run_dir)
    train = entries_of(cfg["train_suite"], "train_suite")
    val = entries_of(cfg["validation_suite"], "validation_suite")[:cfg["validation_episodes"]] \
        if cfg["validation_episodes"] else []
    if cfg["validation_episodes"] > len(val) and cfg["validation_episodes"]:
        raise ScenarioError("config.validation_episodes", f"{cfg['validation_suite']} has {len(val)} entries")
    run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(run_dir / "config.yml", yaml.safe_dump({ENV_ID: dict(cfg)}, sort_keys=False))
    if not resume:
        atomic_write_text(run_dir / "args.json", _json_text({"method": "dagger", "env_id": ENV_ID, "seed": int(seed),
                                                        "workers": int(workers), "config_file": config_file}))
    th.set_num_threads(1)
    say = (lambda s: print(s, file=sys.stderr, flush=True)) if progress else (lambda s: None)
    t_run = time.perf_counter()
    data = {k: [] for k in ("obs", "label", "window", "step", "entry", "iteration")}
    rows, best, best_it = [], -np.inf, None
    ev = Evaluator(workers, progress=False)
    pool = ev._executor() if workers > 1 else None
    refs = None
    policy_path = None
    if resume:
        rows = json.loads((run_dir / "iterations.json").read_text())
        with np.load(run_dir / "dataset.npz") as d:
            data = {k: [d[k]] for k in data}
        scores = [r["val_mean_return"] if val else -r["loss_end"] for r in rows]
        best_it = int(np.argmax(scores))
        best = scores[best_it]
        policy_path = str(run_dir / f"iter_{len(rows) - 1}" / "model.zip")
        if val:
            refs = {name: read_episodes_csv(run_dir / "validation" / f"{name}.csv") for name in ("best-passive", "expert")}
    try:
        if val and refs is None:
            t0 = time.perf_counter()
            refs = {name: ev.run(spec, val, env_kwargs={}) for name, spec in
                    (("best-passive", "best-passive"), ("expert", cfg["expert"]))}
            for name, r in refs.items():
                atomic_write_text(run_dir / "validation" / f"{name}.csv", episodes_csv(r))
            say(f"imitate: references on {len(val)} validation entries in {time.perf_counter() - t0:.0f} s")
        n_train = len(train)
        for it in range(len(rows), cfg["iterations"]):
            t_it = time.perf_counter()
            idx = [(it * cfg["episodes"] + j) % n_train for j in range(cfg["episodes"])]
            beta = 1.0 if it == 0 else float(cfg["beta"]) ** it
            got = collect(pool, cfg["expert"], policy_path, beta, seed, it, idx, [train[i] for i in idx],
                          cfg["block"])
            for k in ("obs", "label", "window", "step", "entry"):
                data[k].append(got[k])
            data["iteration"].append(np.full(len(got["obs"]), it, dtype=np.int64))
            obs = np.concatenate(data["obs"])
            labels = np.concatenate(data["label"])
            window = np.concatenate(data["window"])
            t_fit = time.perf_counter()
            stats = statistics_of(obs)
            model = new_model(cfg, seed)
            eps = episode_ids(np.concatenate(data["entry"]), np.concatenate(data["iteration"])) \
                if cfg["episode_balance"] else None
            losses = fit(model, obs, labels, sample_weights(window, cfg["passive_weight"], eps), stats, cfg, seed)
            fit_s = time.perf_counter() - t_fit
            policy_path = str(save_policy(run_dir / f"iter_{it}", model, stats))
            row = {"iteration": it, "beta": beta, "episodes": len(idx), "samples": len(obs),
                   "window_samples": int(window.sum()), "expert_share": got["expert_share"],
                   "rollout_mean_return": float(got["returns"].mean()), "loss_start": losses[0],
                   "loss_end": losses[-1], "label_s": got["label_seconds"], "fit_s": fit_s}
            if val:
                pr = ev.run(f"sb3:{policy_path}", val, env_kwargs={})
                atomic_write_text(run_dir / "validation" / f"iter_{it}.csv", episodes_csv(pr))
                rep = validation_report(pr, refs["best-passive"], refs["expert"])
                row.update(val_mean_return=rep["mean_return"], val_vs_best_passive=rep["vs_best_passive"]["mean"],
                           val_vs_best_passive_low=rep["vs_best_passive"]["ci_low"],
                           val_vs_best_passive_high=rep["vs_best_passive"]["ci_high"],
                           val_vs_expert=rep["vs_expert"]["mean"], val_vs_expert_low=rep["vs_expert"]["ci_low"],
                           val_vs_expert_high=rep["vs_expert"]["ci_high"],
                           val_expert_gain_captured=rep["expert_gain_captured"], validation=rep)
                score = rep["mean_return"]
            else:
                score = -losses[-1]          # no validation: the last fit is the best
            if score > best or best_it is None:
                best, best_it = score, it
                save_policy(run_dir / "best", model, stats)
            row["wall_s"] = time.perf_counter() - t_it
            rows.append(row)
            _write_iterations(run_dir, rows)
            say(f"imitate: iteration {it} (beta {beta:g}): {len(obs)} samples, loss {losses[0]:.4f} -> "
                f"{losses[-1]:.4f}" + (f", validation {row['val_mean_return']:.4f} ({row['val_vs_best_passive']:+.4f}"
                                       f" vs best-passive, {row['val_vs_expert']:+.4f} vs the expert)" if val else "")
                + f", {row['wall_s']:.0f} s")
            # the data set after every iteration: what --resume goes on from
            atomic_write_npz(run_dir / "dataset.npz", {k: np.concatenate(v) for k, v in data.items()})
            _status(run_dir, rows, best_it, finished=False, wall=time.perf_counter() - t_run)
    finally:
        ev.close(interrupted=sys.exc_info()[0] is not None)
    save_policy(run_dir, model, stats)
    step_s = per_step_seconds(run_dir / "model.zip")
    refs_summary = None
    if refs is not None:
        from .evaluate import column
        refs_summary = {k: float(column(v, "return").mean()) for k, v in refs.items()}
    return _status(run_dir, rows, best_it, finished=True, wall=time.perf_counter() - t_run,
                   policy_step_s=step_s, references=refs_summary)


def _write_iterations(run_dir: Path, rows) -> None:
    from .evaluate import csv_text
    atomic_write_text(run_dir / "iterations.csv", csv_text(rows, ITER_COLUMNS))
    atomic_write_text(run_dir / "iterations.json", _json_text(rows))


def _status(run_dir: Path, rows, best_it, finished: bool, wall: float, **extra) -> dict:
    st = {"method": "dagger", "iterations_done": len(rows), "finished": finished, "best_iteration": best_it,
          "best_validation_mean_return": rows[best_it].get("val_mean_return") if best_it is not None else None,
          "wall_time_s": wall, **extra}
    atomic_write_text(run_dir / "status.json", _json_text(st))
    return st


if __name__ == "__main__":          # python -m terminal_entry.training.imitate ARGS
    from .cli import main
    sys.exit(main(["imitate", *sys.argv[1:]]))
