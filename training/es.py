"""Evolution strategies for the damper policy (``terminal-entry es``).

Why: the return of an entry is the designer's objective, a deterministic
function of the entry and of the damper commands, and the oracle's schedules
are bang-bang. PPO started at ``best-passive`` only refines it locally and
drifts (docs/training.md); SAC's actor follows a critic that has not learnt
the entry yet. Evolution strategies estimate the gradient of the *mean
return itself* from whole rollouts, without a critic and without per-step
credit assignment (OpenAI-ES: Salimans et al., 2017): every generation
perturbs the policy's weights ``theta`` by ``+- sigma * eps_i`` (antithetic
pairs), runs every candidate on the *same* minibatch of train entries
(common random numbers: the entries' own spread cancels in the
comparison), turns the candidates' mean returns into centred ranks and
steps ``theta`` along ``sum_i (u_i+ - u_i-) eps_i / (2 P sigma)`` with Adam.

The policy is an SB3 ``MlpPolicy`` actor: ``net_arch`` tanh layers and a
linear head, its output clipped to [-1, 1] (a head that saturates is a
bang-bang command), on observations normalized by fixed statistics (the
observations of ``best-passive``'s rollouts on the train suite,
VecNormalize's arithmetic, clip 10). It starts at ``init_action`` (the head's
weights 0, its bias that action; hidden weights random, seeded). Exported as
an ordinary PPO archive, ``sb3:RUN/model.zip`` with ``vecnormalize.json``:
the evaluator, ``learned`` and the Zoo export read it as any PPO model.

Rollouts step the rows of a native vector environment directly: the train
and validation entries are reset once (their scenarios built once), their
rows (``envs.core``'s flat layout) copied for every candidate and stepped by
``envs.core.batch_step``, the kernel of every environment here. So a
candidate's return is exactly the evaluator's for the same actions.

The train pool is ``train_suite`` plus ``edge_episodes`` entries pushed to
the envelope's faces (:func:`edge_entries`: a uniform draw covers the
corners so thinly that a policy fitted on it extrapolates there, and the
envelope's fast, full, large-swing corner is where the loads are highest).
``init_from`` (``--init-from MODEL.zip``) goes on from a model's actor and
its observation statistics (a longer run in stages; Adam starts afresh).

Selection: every ``eval_every`` generations the centre ``theta`` is scored
on the validation suite (all its entries, deterministic); ``best/`` is the
best mean return among the evaluations whose 95th-percentile peak contact
force is no higher than ``best-passive``'s there (the shipped policy's
rule, ``benchmarks/select_policy.py``); if none is, the best mean.

Run folder (default ``runs/es/TerminalEntry-v0_SEED/``): ``config.yml``,
``args.json``, ``evaluations.csv`` (as ``train``'s: timesteps = entry steps
simulated so far, all candidates'), ``theta.npz`` (the centre at every
evaluation), ``model.zip`` + ``vecnormalize.json`` (the last centre),
``best/``, ``status.json``, ``checkpoint.npz`` (the search's whole state at
the last evaluation: centre, Adam's moments, the generator's state, the
rows). Deterministic for a seed on CPU (the rows are independent; the
kernel's threads do not change a row's arithmetic).

Resume (``terminal-entry es --resume RUN_DIR [--generations N]``): a run
stopped or killed goes on from its checkpoint under its own settings, and
takes the same generations as a run planned that long (bit for bit); the
work since the last evaluation is done again. A finished run goes on to a
larger ``--generations``; its last row stays where it was evaluated, even
off the ``eval_every`` grid.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from typing import Callable, Mapping

import numpy as np
import yaml

from terminal_entry.agents.policy import actor_linears, linear_arrays
from terminal_entry.envs.physics.params import ScenarioError
from terminal_entry.envs.physics.run import atomic_write_npz, atomic_write_text

ENV_ID = "TerminalEntry-v0"
ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = ROOT / "configs" / "es.yml"
DEFAULTS = {
    "distribution": "envelope",    # its train suite trains, its validation suite selects
    "generations": 250,
    "population": 32,              # antithetic pairs per generation (2 x this many candidates)
    "episodes": 40,                # train entries per generation, the same for every candidate
    "sigma": 0.1,                  # perturbation std in weight units (inputs are normalized)
    "learning_rate": 0.03,         # Adam's step
    "weight_decay": 0.002,         # on every weight but the head's bias (keeps the tanh layers unsaturated)
    "net_arch": [32],
    "init_action": "best-passive",
    "eval_every": 10,
    "train_suite": None,           # default DIST/train
    "edge_episodes": 0,            # extra train entries pushed to the envelope's faces (edge_entries)
    "edge_probability": 0.5,       # per dimension (speed, carrier, swing amplitude): put at one end of its range
    "init_from": None,             # a model.zip of the same net_arch: go on from its actor and statistics
    "validation_suite": None,      # default DIST/validation; never a held-out suite
}
_POSITIVE_INTS = ("generations", "population", "episodes", "eval_every")
EDGE_SEED = 20404                  # the edge entries' draw (a fixed pool, as the train suite's 20101)
ADAM_BETAS = (0.9, 0.999)
CHECKPOINT = "checkpoint.npz"      # the search's state at its last evaluation (--resume)
EVAL_COLUMNS = ("timesteps", "episodes", "mean_return", "std_return", "min_return", "max_return",
                "mean_peak_contact_force", "p95_peak_contact_force", "generation")


# --------------------------------------------------------------------------
# configuration

def load_config(path=None, env_id: str = ENV_ID) -> dict:
    from .train import config_section
    return config_section(path if path is not None else DEFAULT_CONFIG, env_id)


def resolve_config(config: Mapping, overrides: Mapping | None = None) -> dict:
    """The validated settings; a bad or unknown key raises ``ScenarioError``
    naming it (exit 2)."""
    from .imitate import _number, check_net_arch_and_distribution, entries_of, merged_settings, resolve_suites
    cfg = merged_settings(DEFAULTS, config, overrides)
    for k in _POSITIVE_INTS:
        cfg[k] = _number(k, cfg[k], 1, integer=True)
    if cfg["population"] < 2:
        raise ScenarioError("config.population", f"expected at least 2 pairs (centred ranks), got {cfg['population']}")
    cfg["sigma"] = _number("sigma", cfg["sigma"], 1e-6, 10.0)
    cfg["learning_rate"] = _number("learning_rate", cfg["learning_rate"], 1e-8, 10.0)
    cfg["weight_decay"] = _number("weight_decay", cfg["weight_decay"], 0.0, 1.0)
    check_net_arch_and_distribution(cfg, widest=1024)
    from .train import damper_action
    try:
        cfg["init_action"] = str(cfg["init_action"])
        damper_action(cfg["init_action"], option="config.init_action")
    except ScenarioError as e:
        raise ScenarioError("config.init_action", e.reason) from None
    resolve_suites(cfg)
    for k in ("train_suite", "validation_suite"):
        entries_of(cfg[k], k)          # a bad suite file is refused before anything runs
    cfg["edge_episodes"] = _number("edge_episodes", cfg["edge_episodes"], 0, integer=True)
    cfg["edge_probability"] = _number("edge_probability", cfg["edge_probability"], 0.0, 1.0)
    if cfg["init_from"] is not None:
        cfg["init_from"] = _portable(init_path(cfg["init_from"]))
        start_of(cfg["init_from"], Actor(_obs_dim(), cfg["net_arch"]))   # refused now, not after the set-up
    return cfg


def _obs_dim() -> int:
    from terminal_entry.envs.core import EnvCore
    return EnvCore(distribution=None).obs_dim


def init_path(path) -> Path:
    """``init_from`` as given, else under the project (``models/...`` from any
    folder, as ``--retrain`` reads a shipped run's config)."""
    if not isinstance(path, (str, Path)) or not str(path):
        raise ScenarioError("config.init_from", f"expected a model.zip path, got {path!r}")
    p = Path(path)
    if not p.is_file() and not p.is_absolute() and (ROOT / p).is_file():
        p = ROOT / p
    if not p.is_file():
        raise ScenarioError("config.init_from", f"{str(path)!r}: no such model file")
    return p


def _portable(p: Path) -> str:
    p = p.resolve()
    try:
        return str(p.relative_to(ROOT.resolve()))
    except ValueError:
        return str(p)


def start_of(path, actor: "Actor"):
    """(theta, statistics) of the model ``path``: its actor in this layout and
    the observation statistics it acts on (kept: the policy goes on seeing
    what it was fitted on)."""
    from .train import init_model_files
    try:
        pol, stats = init_model_files(init_path(path), True)
    except ScenarioError as e:
        raise ScenarioError("config.init_from", e.reason) from None
    if stats is None or getattr(pol.action_space, "n", None) is not None:
        raise ScenarioError("config.init_from", f"{str(path)!r}: expected a continuous policy with "
                                                "vecnormalize.json beside it")
    linears = actor_linears(pol.policy)
    shapes = [tuple(m.weight.shape) for m in linears]
    if shapes != actor.shapes:
        raise ScenarioError("config.init_from", f"{str(path)!r} has the layers {shapes}, the config's "
                                                f"net_arch {actor.shapes}")
    theta = np.concatenate([np.r_[w.ravel(), b] for w, b in map(linear_arrays, linears)])
    return theta, stats


def edge_entries(distribution_name: str, n: int, probability: float, seed: int = EDGE_SEED,
                 split: str = "train") -> list[dict]:
    """``n`` draws of the distribution whose speed, carrier mass and swing
    amplitude are each put at the nearer end of its range with
    ``probability`` (so ``probability ** 3`` of them at a corner): the faces
    of the envelope, where uniform draws rarely go and a policy extrapolates.
    Phases on the training class of the phase grid, so disjoint from every
    validation and test draw and from the ``envelope`` grid, by construction;
    ``split="validation"``: on the validation class (corners for choosing,
    disjoint from every training entry and test draw)."""
    from terminal_entry.envs.scenarios import U_AMPLITUDE, U_CARRIER, U_SPEED, distribution
    d = distribution(distribution_name)
    dims = (U_SPEED, U_CARRIER, U_AMPLITUDE)
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    out = []
    for _ in range(int(n)):
        u = rng.random(d.ndims)
        push = rng.random(len(dims)) < probability
        for j, k in enumerate(dims):
            if push[j]:
                u[k] = float(u[k] >= 0.5)
        out.append(d.at(u.tolist(), split=split))
    return out


# --------------------------------------------------------------------------
# the policy: an SB3 MlpPolicy actor, batched over candidates

class Actor:
    """The actor's layout in one flat vector ``theta``: per layer the weight
    (out x in, as torch stores it) then the bias; the last layer is the head
    (1 output, no activation)."""

    def __init__(self, obs_dim: int, net_arch):
        sizes = [int(obs_dim), *map(int, net_arch), 1]
        self.shapes = [(o, i) for i, o in zip(sizes[:-1], sizes[1:])]
        self.size = sum(o * i + o for o, i in self.shapes)

    def layers(self, theta: np.ndarray):
        """[(W, b)] with a leading candidate axis: W (P, out, in), b (P, out)."""
        theta = np.atleast_2d(theta)
        out, k = [], 0
        for o, i in self.shapes:
            w = theta[:, k:k + o * i].reshape(-1, o, i)
            k += o * i
            out.append((w, theta[:, k:k + o]))
            k += o
        return out

    def initial(self, rng: np.random.Generator, action: float) -> np.ndarray:
        """Hidden layers N(0, 1/fan_in) (unit-variance pre-activations of
        normalized inputs), the head 0 with bias ``action``."""
        theta = np.zeros(self.size)
        k = 0
        for j, (o, i) in enumerate(self.shapes):
            if j < len(self.shapes) - 1:
                theta[k:k + o * i] = rng.normal(0.0, 1.0 / math.sqrt(i), o * i)
            k += o * i + o
        theta[-1] = action
        return theta

    def decay_mask(self) -> np.ndarray:
        m = np.ones(self.size)
        m[-1] = 0.0
        return m

    def actions(self, theta: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Actions of ``len(theta)`` candidates on ``x`` (P * B, obs_dim)
        normalized observations, candidate-major; clipped to [-1, 1]."""
        layers = self.layers(theta)
        h = x.reshape(len(layers[0][0]), -1, x.shape[-1]).astype(np.float64)
        for j, (w, b) in enumerate(layers):
            h = np.einsum("pbi,poi->pbo", h, w) + b[:, None, :]
            if j < len(layers) - 1:
                h = np.tanh(h)
        return np.clip(h.reshape(-1), -1.0, 1.0)

    def to_sb3(self, theta: np.ndarray, distribution: str, seed: int):
        """A PPO model (continuous head) whose actor's mean is this actor."""
        import torch as th
        from .imitate import new_model
        arch = [o for o, _ in self.shapes[:-1]]
        model = new_model({"distribution": distribution, "action": "continuous", "net_arch": arch,
                           "log_std_init": -2.0, "init_action": None}, seed)
        with th.no_grad():
            for lin, (w, b) in zip(actor_linears(model.policy), self.layers(theta)):
                lin.weight.copy_(th.as_tensor(w[0], dtype=th.float32))
                lin.bias.copy_(th.as_tensor(b[0], dtype=th.float32))
        return model


# --------------------------------------------------------------------------
# rollouts on prepared rows

def suite_rows(entries, env_kwargs: Mapping | None = None) -> np.ndarray:
    """Every entry's row after its reset (``envs.core`` layout; float64 copy)."""
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    venv = TerminalEntryVectorEnv(len(entries), **{**dict(env_kwargs or {}), "distribution": None},
                                  autoreset_mode="NextStep")
    venv.reset(seed=0, options={"scenarios": [dict(e) for e in entries]})
    return venv.state_rows()


def rollout_rows(rows0: np.ndarray, act: Callable[[np.ndarray], np.ndarray], obs_dim: int,
                 seen: list | None = None):
    """Run every row of ``rows0`` (a copy) to its episode's end with
    ``act(observations) -> actions`` on all rows each step (a finished row's
    action is ignored). Returns (returns, peak contact force [N], entry
    steps simulated). ``seen``: a list that gets the running rows'
    observations of every step."""
    from terminal_entry.envs import core as C
    from terminal_entry.envs.vector import PARALLEL_MIN_ROWS
    rows = rows0.copy()
    n = len(rows)
    act_buf = np.zeros(n)
    active = np.ones(n, dtype=np.bool_)
    code = np.zeros(n, dtype=np.int64)
    ret = np.zeros(n)
    steps = 0
    kernel = C.batch_step if n >= PARALLEL_MIN_ROWS else C.batch_step_serial
    while active.any():
        obs = rows[:, C.O_OBS:C.O_OBS + obs_dim].astype(np.float32)
        if seen is not None:
            seen.append(obs[active])
        # float32 at the boundary, as the environment's actions come (so a
        # return here is the evaluator's for the same policy, bit for bit)
        act_buf[:] = np.where(active, np.asarray(act(obs), dtype=np.float32), 0.0)
        steps += int(active.sum())
        kernel(rows, act_buf, active, code)
        ret += np.where(active, rows[:, C.O_TERMS + C.T_REWARD], 0.0)
        active &= code == C.CODE_RUNNING
    if (code == C.CODE_NONFINITE).any():
        from terminal_entry.envs.physics.run import SimulationError
        raise SimulationError(f"{int((code == C.CODE_NONFINITE).sum())} rollout rows blew up (non-finite state)")
    return ret, rows[:, C.O_CTL + C.K_PEAK].copy(), steps


def collect_observations(rows0: np.ndarray, action: float, obs_dim: int) -> np.ndarray:
    """Every observation of constant-``action`` rollouts of ``rows0``."""
    seen: list = []
    rollout_rows(rows0, lambda o: np.full(len(o), action, dtype=np.float32), obs_dim, seen=seen)
    return np.concatenate(seen)


# --------------------------------------------------------------------------
# the run

def default_run_dir(seed: int, root="runs") -> Path:
    return Path(root) / "es" / f"{ENV_ID}_{seed}"


def _ranks(f: np.ndarray) -> np.ndarray:
    """Centred ranks in [-0.5, 0.5] (ties broken by position: deterministic)."""
    r = np.empty(len(f))
    r[np.argsort(f, kind="stable")] = np.arange(len(f))
    return r / (len(f) - 1) - 0.5


def gradient(fitness: np.ndarray, eps: np.ndarray, sigma: float) -> np.ndarray:
    """The ES estimate of the fitness gradient from antithetic pairs:
    ``fitness`` of ``theta + sigma eps_i`` (first P) and ``theta - sigma
    eps_i`` (last P), as centred ranks (invariant to the returns' scale)."""
    P = len(eps)
    u = _ranks(np.asarray(fitness, dtype=np.float64))
    return ((u[:P] - u[P:]) @ eps) / (2 * P * sigma)


def read_run(run_dir) -> tuple[dict, dict, dict]:
    """(resolved config, args, checkpoint) of an ES run folder;
    ScenarioError naming ``--resume`` if it is not one."""
    p = Path(run_dir)
    try:
        cfg = yaml.safe_load((p / "config.yml").read_text())[ENV_ID]
        args = json.loads((p / "args.json").read_text())
        if args.get("algo") != "es" or not isinstance(cfg, dict):
            raise ValueError
        ck = _read_checkpoint(p)
    except (OSError, ValueError, KeyError, TypeError, AttributeError, yaml.YAMLError):
        raise ScenarioError("--resume", f"{str(p)!r} is not an ES run folder with a checkpoint "
                                        f"(config.yml, args.json, {CHECKPOINT})") from None
    return resolve_config(cfg), args, ck


def _read_checkpoint(run_dir: Path) -> dict:
    with np.load(run_dir / CHECKPOINT) as d:
        ck = {k: d[k] for k in d.files}
    ck["generation"] = int(ck["generation"])
    return ck


def _checkpoint(run_dir: Path, g: int, theta, m, v, steps: int, rng, evals, thetas) -> None:
    """Everything the loop carries past generation ``g``'s evaluation (the
    search's state before its draws), so a resumed run takes the same steps."""
    atomic_write_npz(run_dir / CHECKPOINT, {
        "generation": np.int64(g), "theta": theta, "adam_m": m, "adam_v": v, "steps": np.int64(steps),
        "rng": np.array(json.dumps(rng.bit_generator.state)), "evaluations": np.array(json.dumps(evals)),
        "thetas": np.array(thetas)}, compressed=False)


def es(cfg: Mapping, run_dir, seed: int = 0, progress: bool = True, config_file: str | None = None,
       resume: bool = False) -> dict:
    """Run evolution strategies with the resolved settings into ``run_dir``;
    returns the status. ``resume``: go on from the folder's checkpoint (its
    last evaluation) to ``cfg["generations"]``: the same generations as a
    run planned that long (the folder's rows and the checkpoint written at
    every evaluation)."""
    import torch as th
    from terminal_entry.agents.model_files import read_statistics
    from .evaluate import csv_text, _json_text
    from .imitate import entries_of, save_policy, statistics_of
    from .train import damper_action
    th.set_num_threads(1)
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    say = (lambda s: print(s, file=sys.stderr, flush=True)) if progress else (lambda s: None)
    atomic_write_text(run_dir / "config.yml", yaml.safe_dump({ENV_ID: dict(cfg)}, sort_keys=False))
    init = damper_action(cfg["init_action"], option="config.init_action")
    if resume:
        args = json.loads((run_dir / "args.json").read_text())
        args.update(generations=cfg["generations"], resumed=True)
        args.pop("total_timesteps", None)
    else:
        args = {"algo": "es", "archive": "ppo", "env_id": ENV_ID, "seed": int(seed),
                "generations": cfg["generations"], "eval_suite": cfg["validation_suite"], "env_kwargs": {},
                "config_file": config_file, "init_action": init, "distribution": cfg["distribution"],
                "exported": "best", **({"init_from": cfg["init_from"]} if cfg["init_from"] else {})}
    atomic_write_text(run_dir / "args.json", _json_text(args))
    # wall time counts the run's earlier sessions too (up to its last evaluation)
    t_run = time.perf_counter() - (json.loads((run_dir / "status.json").read_text()).get("wall_time_s", 0.0)
                                   if resume and (run_dir / "status.json").is_file() else 0.0)
    obs_dim = _obs_dim()
    train = entries_of(cfg["train_suite"], "train_suite")
    train += edge_entries(cfg["distribution"], cfg["edge_episodes"], cfg["edge_probability"])
    val = entries_of(cfg["validation_suite"], "validation_suite")
    B = min(cfg["episodes"], len(train))
    train_rows = suite_rows(train)
    val_rows = suite_rows(val)
    actor = Actor(obs_dim, cfg["net_arch"])
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    P, sigma, lr = cfg["population"], cfg["sigma"], cfg["learning_rate"]
    decay = actor.decay_mask() * cfg["weight_decay"]
    if resume:
        ck = _read_checkpoint(run_dir)
        g0, theta, m, v, steps = ck["generation"], ck["theta"], ck["adam_m"], ck["adam_v"], int(ck["steps"])
        rng.bit_generator.state = json.loads(str(ck["rng"]))
        evals, thetas = json.loads(str(ck["evaluations"])), list(ck["thetas"])
        # the statistics the policy has acted on from the start (vecnormalize.json: exact floats)
        stats = read_statistics(run_dir / "best" / "vecnormalize.json")
    else:
        if cfg["init_from"]:
            theta, stats = start_of(cfg["init_from"], actor)
        else:
            stats = statistics_of(collect_observations(train_rows, init["action"], obs_dim))
            theta = actor.initial(rng, init["action"])
        m, v = np.zeros(actor.size), np.zeros(actor.size)
        g0, steps, evals, thetas = 0, 0, [], []

    def policy(thetas):
        return lambda obs: actor.actions(thetas, stats.normalize(obs))

    ref_ret, ref_peak, _ = rollout_rows(val_rows, lambda o: np.full(len(o), init["action"]), obs_dim)
    ref_p95 = float(np.percentile(ref_peak, 95))

    def rank(row):          # best/'s rule: no higher p95 peak than best-passive's, then the mean return
        return row["p95_peak_contact_force"] <= ref_p95, row["mean_return"]

    best = max(range(len(evals)), key=lambda i: rank(evals[i]), default=None)   # a resumed run's so far
    for g in range(g0, cfg["generations"] + 1):
        due = g % cfg["eval_every"] == 0 or g == cfg["generations"]
        if due and not (resume and g == g0):      # a resumed run's first generation was evaluated
            r, pk, _ = rollout_rows(val_rows, policy(theta), obs_dim)
            row = {"timesteps": steps, "episodes": len(val), "mean_return": float(r.mean()),
                   "std_return": float(r.std()), "min_return": float(r.min()), "max_return": float(r.max()),
                   "mean_peak_contact_force": float(pk.mean()),
                   "p95_peak_contact_force": float(np.percentile(pk, 95)), "generation": g}
            evals.append(row)
            thetas.append(theta.copy())
            if best is None or rank(row) > rank(evals[best]):
                best = len(evals) - 1
                save_policy(run_dir / "best", actor.to_sb3(theta, cfg["distribution"], seed), stats)
            atomic_write_text(run_dir / "evaluations.csv", csv_text(evals, EVAL_COLUMNS))
            atomic_write_npz(run_dir / "theta.npz", {"theta": np.array(thetas),
                                                     "generation": np.array([e["generation"] for e in evals])},
                             compressed=False)
            _checkpoint(run_dir, g, theta, m, v, steps, rng, evals, thetas)
            _status(run_dir, evals, best, ref_ret, ref_p95, False, time.perf_counter() - t_run,
                    **({"resumed": True} if resume else {}))
            say(f"es: generation {g}, {steps} entry steps: validation {row['mean_return']:.4f} "
                f"({row['mean_return'] - ref_ret.mean():+.4f} vs {cfg['init_action']}), p95 peak "
                f"{row['p95_peak_contact_force'] / 1e3:.1f} kN ({ref_p95 / 1e3:.1f}), "
                f"{time.perf_counter() - t_run:.0f} s")
        if g == cfg["generations"]:
            break
        idx = rng.choice(len(train), B, replace=False)
        eps = rng.normal(size=(P, actor.size))
        cands = np.concatenate([theta + sigma * eps, theta - sigma * eps])
        ret, _, n = rollout_rows(np.tile(train_rows[idx], (2 * P, 1)), policy(cands), obs_dim)
        steps += n
        grad = gradient(ret.reshape(2 * P, B).mean(axis=1), eps, sigma) - decay * theta
        m = ADAM_BETAS[0] * m + (1 - ADAM_BETAS[0]) * grad
        v = ADAM_BETAS[1] * v + (1 - ADAM_BETAS[1]) * grad ** 2
        mh = m / (1 - ADAM_BETAS[0] ** (g + 1))
        vh = v / (1 - ADAM_BETAS[1] ** (g + 1))
        theta = theta + lr * mh / (np.sqrt(vh) + 1e-8)
    save_policy(run_dir, actor.to_sb3(theta, cfg["distribution"], seed), stats)
    args["total_timesteps"] = steps      # entry steps simulated, every candidate's (Zoo's n_timesteps)
    atomic_write_text(run_dir / "args.json", _json_text(args))
    return _status(run_dir, evals, best, ref_ret, ref_p95, True, time.perf_counter() - t_run,
                   entry_steps=steps, **({"resumed": True} if resume else {}))


def _status(run_dir: Path, evals, best_i, ref_ret, ref_p95, finished: bool, wall: float, **extra) -> dict:
    from .evaluate import _json_text
    b = evals[best_i]
    st = {"method": "es", "finished": finished, "generations_done": evals[-1]["generation"],
          "best_generation": b["generation"], "best_validation_mean_return": b["mean_return"],
          "best_validation_p95_peak_contact_force": b["p95_peak_contact_force"],
          "reference": {"mean_return": float(ref_ret.mean()), "p95_peak_contact_force": ref_p95},
          "wall_time_s": wall, **extra}
    atomic_write_text(Path(run_dir) / "status.json", _json_text(st))
    return st


if __name__ == "__main__":          # python -m terminal_entry.training.es ARGS
    from .cli import main
    sys.exit(main(["es", *sys.argv[1:]]))
