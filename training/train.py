"""Stable-Baselines3 training on TerminalEntry-v0, resumable exactly.

``train(algo, ...)`` (and ``terminal-entry train``) trains one run into its own
folder, by default ``runs/ALGO/TerminalEntry-v0_SEED/``:

==========================  ==================================================
file                        what
==========================  ==================================================
``config.yml``              the resolved hyperparameters, RL Baselines3 Zoo
                            format (keyed by the env id; CLI overrides applied)
``args.json``               the arguments of the run (algorithm, seed, total
                            timesteps, evaluation and checkpoint settings)
``model.zip``               the final model (SB3 format)
``vecnormalize.json``       its normalization statistics (``VecNormalize``'s, as JSON)
``best/model.zip``          the best model on the validation suite, with its
``best/vecnormalize.json``  statistics (``sb3:RUN/best/model.zip`` loads it)
``evaluations.csv/.npz``    the evaluations (timesteps, per-episode returns)
``monitor.csv``             training episodes (SB3 monitor format)
``checkpoints/ckpt_N/``     checkpoints (the last ``keep`` ones), see below
``tb/``                     TensorBoard logs
``status.json``             timesteps done, finished or not, wall time
==========================  ==================================================

Resume. A checkpoint is taken at the start of a rollout (after the previous
update, before the next transition), the one point where the whole state of
the learner is on hand: ``model.zip`` (weights, optimizers, ``num_timesteps``,
the last observation, the episode-info buffer, action noise), the replay
buffer (off-policy), ``vecnormalize.json`` plus the running return of
``VecNormalize``, the native vector environment itself (pickled: every row's
state mid-episode and its scenario generator), the monitor's per-row
accumulators and the byte length of ``monitor.csv`` at that moment, the
Python / NumPy / torch generators and the action space's generator, and the
callbacks' state (evaluation history, best score, next thresholds). It is
written into a temporary folder, each file flushed to disk, then renamed
into place (one atomic rename), then ``checkpoints/latest`` is rewritten
atomically; a SIGKILL at any moment leaves either the previous or the new
checkpoint, never a partial one. ``--resume`` loads the latest, truncates
``monitor.csv`` back to its length at the checkpoint, and continues to the
requested total: on CPU the continuation is bit-for-bit the uninterrupted run
(``tests/test_training.py`` checks the weights).

``--resume`` reads a checkpoint only through ``training.checkpoint_io``
(a restricted unpickler: a crafted checkpoint is refused, never run).

Every file written by the project goes through a temporary file and a rename;
TensorBoard's event files (third-party, streamed) may lose their last lines.
"""
from __future__ import annotations

import copy
import io
import json
import math
import os
import pickle
import random
import shutil
import tempfile
import time
from pathlib import Path
from typing import Mapping

import numpy as np
import yaml

from terminal_entry.envs.physics.params import ScenarioError
from terminal_entry.envs.physics.run import atomic_write_bytes, atomic_write_npz, atomic_write_text

from . import checkpoint_io

ENV_ID = "TerminalEntry-v0"
ALGOS = ("ppo", "sac", "td3", "a2c")
ROOT = Path(__file__).resolve().parents[1]
CONFIG_DIR = ROOT / "configs"
# keys of the zoo format handled here (not passed to the algorithm)
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "policy_kwargs", "noise_type", "noise_std")
# keys of the zoo format this trainer does not implement
ZOO_UNSUPPORTED = ("frame_stack", "env_wrapper", "callback", "vec_env_wrapper", "normalize_kwargs",
                   "replay_buffer_class", "replay_buffer_kwargs")
RUN_FILES = ("args.json", "config.yml")
DEFAULT_EVAL_FREQ = 50_000
DEFAULT_CHECKPOINT_FREQ = 20_000


def _model_bytes(model) -> bytes:
    buf = io.BytesIO()
    model.save(buf)
    return buf.getvalue()


def _vecnormalize_bytes(vecnorm) -> bytes:
    """``vecnormalize.json``: the statistics as data (loading them runs nothing)."""
    from terminal_entry.agents.model_files import Statistics
    return Statistics.of(vecnorm).to_json().encode()


def _fsync_dir(path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


# --------------------------------------------------------------------------
# configuration (RL Baselines3 Zoo format)

def algo_class(algo: str):
    import stable_baselines3 as sb3
    name = str(algo).lower()
    if name not in ALGOS:
        raise ScenarioError("--algo", f"unknown algorithm {algo!r}; expected one of {', '.join(ALGOS)}")
    return getattr(sb3, name.upper())


def default_config_path(algo: str) -> Path:
    return CONFIG_DIR / f"{algo}.yml"


def config_section(path, env_id: str = ENV_ID) -> dict:
    """The mapping of ``env_id`` in the YAML file ``path`` (zoo format: keyed
    by env id), as written; every failure a ScenarioError on ``--config``."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError("--config", f"{str(path)!r}: no such file")
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise ScenarioError("--config", f"{str(path)!r} is not valid YAML ({type(e).__name__})") from None
    if not isinstance(data, dict) or not isinstance(data.get(env_id), dict):
        raise ScenarioError("--config", f"{str(path)!r} has no mapping for {env_id!r} (zoo format: keyed by env id)")
    return dict(data[env_id])


def load_config(algo: str, path=None, env_id: str = ENV_ID) -> dict:
    """The hyperparameters of ``env_id`` in the zoo file ``path`` (default
    ``configs/ALGO.yml``), as written (strings unevaluated)."""
    return config_section(path if path is not None else default_config_path(algo), env_id)


def _eval_policy_kwargs(text):
    if isinstance(text, dict):
        return dict(text)
    import torch as th
    from torch import nn
    try:
        out = eval(str(text), {"__builtins__": {}}, {"dict": dict, "nn": nn, "th": th, "list": list})
    except Exception as e:  # noqa: BLE001
        raise ScenarioError("config.policy_kwargs", f"cannot evaluate {text!r} ({type(e).__name__}: {e})") from None
    if not isinstance(out, dict):
        raise ScenarioError("config.policy_kwargs", f"expected a dict, got {type(out).__name__}")
    return out


def _schedule(key, value):
    """Zoo's ``lin_X`` (linear from X to 0) or a number."""
    if isinstance(value, str):
        if value.startswith("lin_"):
            try:
                x = float(value[4:])
            except ValueError:
                raise ScenarioError(f"config.{key}", f"expected lin_NUMBER or a number, got {value!r}") from None
            return lambda progress: progress * x
        try:
            return float(value)
        except ValueError:
            raise ScenarioError(f"config.{key}", f"expected lin_NUMBER or a number, got {value!r}") from None
    return value


def normalize_kwargs(value) -> dict | None:
    """Zoo's ``normalize``: true/false or a dict (or its string) of VecNormalize arguments."""
    if value in (None, False):
        return None
    if value is True:
        return {}
    if isinstance(value, str):
        try:
            import ast
            value = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            raise ScenarioError("config.normalize", f"expected true, false or a dict, got {value!r}") from None
    if not isinstance(value, dict):
        raise ScenarioError("config.normalize", f"expected true, false or a dict, got {value!r}")
    allowed = {"norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon"}
    bad = sorted(set(value) - allowed)
    if bad:
        raise ScenarioError("config.normalize", f"VecNormalize does not take {bad[0]!r}")
    return dict(value)


def resolve_config(algo: str, config: Mapping, n_envs: int | None = None,
                   timesteps: int | None = None) -> dict:
    """Check ``config`` (zoo hyperparameters) against the algorithm and apply
    the overrides; returns the resolved zoo dict (still YAML-able). A key the
    algorithm does not take raises ``ScenarioError`` (exit 2)."""
    import inspect
    cls = algo_class(algo)
    cfg = dict(config)
    for k in ZOO_UNSUPPORTED:
        if k in cfg:
            raise ScenarioError(f"config.{k}", "not supported by terminal-entry train (use rl_zoo3.train)")
    accepted = set(inspect.signature(cls.__init__).parameters) - {"self", "policy", "env", "seed", "device",
                                                                  "_init_setup_model", "tensorboard_log",
                                                                  "verbose"}
    for k in cfg:
        if k not in ZOO_KEYS and k not in accepted:
            raise ScenarioError(f"config.{k}", f"{cls.__name__} does not take this hyperparameter")
    if "noise_type" in cfg and algo in ("ppo", "a2c"):
        raise ScenarioError("config.noise_type", f"{cls.__name__} does not take action noise")
    if n_envs is not None:
        cfg["n_envs"] = int(n_envs)
    if timesteps is not None:
        cfg["n_timesteps"] = int(timesteps)
    cfg.setdefault("n_envs", 1)
    cfg.setdefault("policy", "MlpPolicy")
    if "n_timesteps" not in cfg:
        raise ScenarioError("config.n_timesteps", "missing (or give --timesteps)")
    for k in ("n_envs", "n_timesteps"):
        try:
            v = int(float(cfg[k]))
        except (TypeError, ValueError):
            raise ScenarioError(f"config.{k}", f"expected an integer, got {cfg[k]!r}") from None
        if v < 1:
            raise ScenarioError(f"config.{k}", f"expected an integer >= 1, got {v}")
        cfg[k] = v
    normalize_kwargs(cfg.get("normalize"))
    if "policy_kwargs" in cfg:
        _eval_policy_kwargs(cfg["policy_kwargs"])
    if cfg.get("noise_type") not in (None, "normal", "ornstein-uhlenbeck"):
        raise ScenarioError("config.noise_type", f"expected normal or ornstein-uhlenbeck, got {cfg['noise_type']!r}")
    return cfg


def algorithm_kwargs(algo: str, cfg: Mapping) -> dict:
    """The constructor arguments of the algorithm from a resolved config."""
    kw = {k: v for k, v in cfg.items() if k not in ZOO_KEYS}
    for k in ("learning_rate", "clip_range", "clip_range_vf"):
        if k in kw:
            kw[k] = _schedule(k, kw[k])
    if "policy_kwargs" in cfg:
        kw["policy_kwargs"] = _eval_policy_kwargs(cfg["policy_kwargs"])
    if isinstance(kw.get("train_freq"), list):
        kw["train_freq"] = tuple(kw["train_freq"])
    if cfg.get("noise_type"):
        from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
        std = float(cfg.get("noise_std", 0.1))
        cls = NormalActionNoise if cfg["noise_type"] == "normal" else OrnsteinUhlenbeckActionNoise
        kw["action_noise"] = cls(mean=np.zeros(1), sigma=std * np.ones(1))
    return kw


# --------------------------------------------------------------------------
# environment

class ResumableMonitor:
    """A ``VecMonitor`` whose ``monitor.csv`` is appended to (so a resumed run
    continues it) and whose per-row accumulators can be saved and restored."""

    @staticmethod
    def make(venv, path: Path, resume_state: Mapping | None = None):
        from stable_baselines3.common.monitor import ResultsWriter
        from stable_baselines3.common.vec_env import VecMonitor
        mon = VecMonitor(venv)            # no file: the writer is ours
        path = Path(path)
        if resume_state is not None and path.exists():
            with open(path, "r+b") as f:  # back to the checkpoint's length
                f.truncate(int(resume_state["file_size"]))
            mon.results_writer = ResultsWriter(str(path), extra_keys=(), override_existing=False)
        else:
            mon.results_writer = ResultsWriter(str(path), header={"t_start": mon.t_start, "env_id": ENV_ID},
                                               override_existing=True)
        if resume_state is not None:
            mon.episode_returns = np.array(resume_state["episode_returns"])
            mon.episode_lengths = np.array(resume_state["episode_lengths"])
            mon.episode_count = int(resume_state["episode_count"])
            mon.t_start = time.time() - float(resume_state["elapsed"])
        return mon

    @staticmethod
    def state(mon, path: Path) -> dict:
        mon.results_writer.file_handler.flush()
        return {"episode_returns": mon.episode_returns.copy(), "episode_lengths": mon.episode_lengths.copy(),
                "episode_count": int(mon.episode_count), "elapsed": time.time() - mon.t_start,
                "file_size": os.path.getsize(path)}


def make_training_env(cfg: Mapping, seed: int, monitor_path: Path, env_kwargs: Mapping | None = None,
                      resume: Mapping | None = None, reward_baseline: float | None = None):
    """SB3VecEnv (native) -> VecMonitor -> [PassiveBaselineReward] -> VecNormalize
    (if the config asks); ``resume``: the checkpoint's state (the pickled vector
    env, monitor and normalization); ``reward_baseline``: the constant action
    whose shadow rewards are subtracted (training.baseline_reward)."""
    from stable_baselines3.common.vec_env import VecNormalize
    from terminal_entry.envs.vector import SB3VecEnv
    if resume is not None:
        base = checkpoint_io.loads(resume["sb3_vecenv"])
    else:
        base = SB3VecEnv(int(cfg["n_envs"]), **dict(env_kwargs or {}))
        base.seed(seed)
    env = ResumableMonitor.make(base, monitor_path, resume["monitor"] if resume is not None else None)
    if reward_baseline is not None:
        from .baseline_reward import PassiveBaselineReward
        env = PassiveBaselineReward(env, reward_baseline)
    nk = normalize_kwargs(cfg.get("normalize"))
    if nk is not None:
        if resume is not None and resume.get("vecnormalize") is not None:
            vn = checkpoint_io.loads(resume["vecnormalize"])
            vn.set_venv(env)
            vn.returns = np.array(resume["vecnormalize_returns"])
            env = vn
        else:
            nk.setdefault("gamma", float(cfg.get("gamma", 0.99)))
            env = VecNormalize(env, **nk)
    return env


def _vecnormalize_of(env):
    from stable_baselines3.common.vec_env import VecNormalize
    return env if isinstance(env, VecNormalize) else None


def _sb3_vecenv_of(env):
    from terminal_entry.envs.vector import SB3VecEnv
    e = env
    while not isinstance(e, SB3VecEnv):
        e = e.venv
    return e


def _monitor_of(env):
    from stable_baselines3.common.vec_env import VecMonitor
    e = env
    while not isinstance(e, VecMonitor):
        e = e.venv
    return e


# --------------------------------------------------------------------------
# evaluation on the validation suite

class _PolicyController:
    """The model being trained as a controller of ``rollout_batch``:
    observations normalized with the current statistics (not updated)."""

    def __init__(self, model, vecnorm):
        self.model, self.vecnorm = model, vecnorm

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        x = self.vecnorm.normalize_obs(obs) if self.vecnorm is not None and self.vecnorm.norm_obs else obs
        a, state = self.model.predict(x, state=state, episode_start=episode_start, deterministic=True)
        if hasattr(self.model.action_space, "n"):      # Discrete: level indices for action="discrete:K"
            return a, state
        return np.clip(a, -1.0, 1.0), state


def evaluate_policy_on_suite(model, vecnorm, suite: str = "validation", episodes: int | None = None,
                             env_kwargs: Mapping | None = None, seed: int = 0) -> list[dict]:
    """Deterministic episodes of the suite's first ``episodes`` entries (reset
    seed ``seed + i``, options = entry i), as ``training.evaluate`` runs them."""
    from .evaluate import BLOCK, episode_seed, make_vector_env, rollout_batch, suite_entries
    from terminal_entry.envs.scenarios import held_out, is_suite
    if is_suite(suite) and held_out(suite):      # every test suite and the envelope grid
        raise ValueError(f"training never evaluates on a held-out suite ({suite})")
    entries = suite_entries(suite, episodes, env_kwargs)
    ctrl = _PolicyController(model, vecnorm)
    rows = []
    size = max(BLOCK, 64)
    for start in range(0, len(entries), size):
        idx = list(range(start, min(start + size, len(entries))))
        venv = make_vector_env(len(idx), env_kwargs)
        rows += rollout_batch(ctrl, venv, idx, [entries[i] for i in idx], [episode_seed(seed, i) for i in idx])
        venv.close()
    return rows


def _callbacks_base():
    from stable_baselines3.common.callbacks import BaseCallback
    return BaseCallback


class RunCallback(_callbacks_base()):
    """Evaluations on the validation suite (best model kept) and checkpoints,
    both on thresholds of ``num_timesteps``; its state goes into checkpoints."""

    def __init__(self, run_dir: Path, eval_freq: int, eval_episodes: int | None, checkpoint_freq: int,
                 keep: int = 2, env_kwargs: Mapping | None = None, state: Mapping | None = None,
                 on_eval=None, status: Mapping | None = None, verbose: int = 0, eval_suite: str = "validation"):
        super().__init__(verbose)
        self.eval_suite = eval_suite
        self.status = dict(status) if status is not None else None   # status.json while running
        self._status_at = time.monotonic()
        self.run_dir = Path(run_dir)
        self.eval_freq, self.eval_episodes = int(eval_freq), eval_episodes
        self.checkpoint_freq, self.keep = int(checkpoint_freq), int(keep)
        self.env_kwargs = dict(env_kwargs or {})
        self.on_eval = on_eval
        st = dict(state or {})
        self.next_eval = st.get("next_eval", self.eval_freq)
        self.next_checkpoint = st.get("next_checkpoint", self.checkpoint_freq)
        self.evaluations = list(st.get("evaluations", []))   # (timesteps, [returns], [lengths], [objectives])
        self.best = st.get("best", -np.inf)
        self.stopped = False

    def state(self) -> dict:
        return {"next_eval": self.next_eval, "next_checkpoint": self.next_checkpoint,
                "evaluations": copy.deepcopy(self.evaluations), "best": self.best}

    STATUS_EVERY_S = 5.0

    def write_status(self) -> None:
        if self.status is not None:
            self._status_at = time.monotonic()
            last = latest_checkpoint(self.run_dir)
            _status(self.run_dir, **self.status, num_timesteps=int(self.num_timesteps),
                    last_checkpoint=last.name if last is not None else None)

    # -- evaluation
    def _on_step(self) -> bool:
        if time.monotonic() - self._status_at > self.STATUS_EVERY_S:
            self.write_status()
        if self.eval_freq > 0 and self.num_timesteps >= self.next_eval:
            while self.next_eval <= self.num_timesteps:
                self.next_eval += self.eval_freq
            self.evaluate()
            if self.stopped:
                return False
        return True

    def evaluate(self):
        vecnorm = _vecnormalize_of(self.training_env)
        rows = evaluate_policy_on_suite(self.model, vecnorm, self.eval_suite, self.eval_episodes, self.env_kwargs)
        rets = [r["return"] for r in rows]
        self.evaluations.append((int(self.num_timesteps), rets, [r["episode_length"] for r in rows],
                                 [r["peak_contact_force"] for r in rows]))
        mean = float(np.mean(rets))
        self.logger.record("eval/mean_return", mean)
        self.logger.record("eval/mean_peak_contact_force", float(np.mean(self.evaluations[-1][3])))
        write_evaluations(self.run_dir, self.evaluations)
        if mean > self.best:
            self.best = mean
            save_model_files(self.run_dir / "best", self.model, vecnorm)
        if self.on_eval is not None and self.on_eval(len(self.evaluations), int(self.num_timesteps), mean):
            self.stopped = True

    # -- checkpoints (at a rollout start: the learner's state is complete)
    def _on_rollout_start(self) -> None:
        if self.checkpoint_freq > 0 and self.num_timesteps >= self.next_checkpoint:
            while self.next_checkpoint <= self.num_timesteps:
                self.next_checkpoint += self.checkpoint_freq
            save_checkpoint(self.run_dir, self.model, self.training_env, self.state(), self.keep)
            self.write_status()


def write_evaluations(run_dir: Path, evaluations) -> None:
    lines = ["timesteps,episodes,mean_return,std_return,min_return,max_return,mean_peak_contact_force"]
    for t, rets, _, peaks in evaluations:
        r = np.asarray(rets)
        lines.append(f"{t},{len(r)},{r.mean():.6g},{r.std():.6g},{r.min():.6g},{r.max():.6g},"
                     f"{np.mean(peaks):.6g}")
    atomic_write_text(run_dir / "evaluations.csv", "\n".join(lines) + "\n")
    atomic_write_npz(run_dir / "evaluations.npz", {"timesteps": np.array([e[0] for e in evaluations]),
                                                  "results": np.array([e[1] for e in evaluations]),
                                                  "ep_lengths": np.array([e[2] for e in evaluations])},
                     compressed=False)


def save_model_files(folder: Path, model, vecnorm) -> None:
    """``folder/model.zip`` and ``folder/vecnormalize.json``, each atomically
    (the statistics first, so a model never sits beside older statistics...
    except between the two renames)."""
    folder = Path(folder)
    if vecnorm is not None:
        atomic_write_bytes(folder / "vecnormalize.json", _vecnormalize_bytes(vecnorm))
    atomic_write_bytes(folder / "model.zip", _model_bytes(model))


# --------------------------------------------------------------------------
# checkpoints

def _rng_state(model) -> dict:
    import torch as th
    return {"python": random.getstate(), "numpy": np.random.get_state(),
            "torch": th.get_rng_state().numpy(),       # an array, not a tensor: checkpoint_io reads no torch pickles
            "action_space": model.action_space.np_random.bit_generator.state,
            "observation_space": model.observation_space.np_random.bit_generator.state}


def _set_rng_state(model, st: Mapping) -> None:
    import torch as th
    random.setstate(st["python"])
    np.random.set_state(st["numpy"])
    th.set_rng_state(th.from_numpy(np.asarray(st["torch"], dtype=np.uint8).copy()))
    model.action_space.np_random.bit_generator.state = st["action_space"]
    model.observation_space.np_random.bit_generator.state = st["observation_space"]


def _write_fsync(path: Path, data: bytes) -> None:
    with open(path, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def save_checkpoint(run_dir: Path, model, env, callback_state: Mapping, keep: int = 2) -> Path:
    """Write ``checkpoints/ckpt_N`` (N = num_timesteps) atomically (a temporary
    folder renamed into place), point ``checkpoints/latest`` at it, and keep
    the last ``keep`` checkpoints."""
    ck = Path(run_dir) / "checkpoints"
    ck.mkdir(parents=True, exist_ok=True)
    n = int(model.num_timesteps)
    final = ck / f"ckpt_{n}"
    tmp = Path(tempfile.mkdtemp(dir=ck, prefix=f".ckpt_{n}.", suffix=".tmp"))
    try:
        vecnorm = _vecnormalize_of(env)
        mon = _monitor_of(env)
        state = {
            "num_timesteps": n,
            "sb3_vecenv": pickle.dumps(_sb3_vecenv_of(env)),
            "monitor": ResumableMonitor.state(mon, Path(run_dir) / "monitor.csv"),
            "vecnormalize": pickle.dumps(vecnorm) if vecnorm is not None else None,
            "vecnormalize_returns": vecnorm.returns.copy() if vecnorm is not None else None,
            "rng": _rng_state(model),
            "callback": dict(callback_state),
        }
        _write_fsync(tmp / "model.zip", _model_bytes(model))
        if vecnorm is not None:
            _write_fsync(tmp / "vecnormalize.json", _vecnormalize_bytes(vecnorm))
        if getattr(model, "replay_buffer", None) is not None:
            _write_fsync(tmp / "replay_buffer.pkl", pickle.dumps(model.replay_buffer, protocol=pickle.HIGHEST_PROTOCOL))
        _write_fsync(tmp / "state.pkl", pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL))
        _write_fsync(tmp / "COMPLETE", b"ok\n")
        _fsync_dir(tmp)
        if final.exists():
            shutil.rmtree(final)
        os.rename(tmp, final)
        _fsync_dir(ck)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    atomic_write_text(ck / "latest", final.name + "\n")
    for old in sorted(list_checkpoints(run_dir), key=lambda p: _ckpt_steps(p))[:-keep] if keep > 0 else []:
        shutil.rmtree(old, ignore_errors=True)
    return final


def _ckpt_steps(p: Path) -> int:
    try:
        return int(p.name.split("_", 1)[1])
    except (IndexError, ValueError):
        return -1


def list_checkpoints(run_dir) -> list[Path]:
    ck = Path(run_dir) / "checkpoints"
    if not ck.is_dir():
        return []
    return [p for p in ck.iterdir() if p.is_dir() and p.name.startswith("ckpt_") and _ckpt_steps(p) >= 0
            and (p / "COMPLETE").is_file()]


def latest_checkpoint(run_dir) -> Path | None:
    """The checkpoint ``checkpoints/latest`` names, else the newest complete one."""
    ck = Path(run_dir) / "checkpoints"
    try:
        name = (ck / "latest").read_text().strip()
        if name and (ck / name / "COMPLETE").is_file():
            return ck / name
    except OSError:
        pass
    cands = list_checkpoints(run_dir)
    return max(cands, key=_ckpt_steps) if cands else None


# --------------------------------------------------------------------------
# runs

def default_run_dir(algo: str, seed: int, root="runs") -> Path:
    return Path(root) / algo / f"{ENV_ID}_{seed}"


def is_run(path) -> bool:
    p = Path(path)
    return p.is_dir() and all((p / f).is_file() for f in RUN_FILES)


def read_run(run_dir) -> tuple[dict, dict]:
    """(args, resolved config) of a run folder; ScenarioError if it is not one."""
    p = Path(run_dir)
    if not is_run(p):
        raise ScenarioError("--resume", f"{str(p)!r} is not a run folder (no args.json and config.yml)")
    try:
        args = json.loads((p / "args.json").read_text())
        cfg = yaml.safe_load((p / "config.yml").read_text())[ENV_ID]
        algo_class(args.get("archive", args["algo"]))   # es runs: a PPO archive
    except (OSError, ValueError, KeyError, TypeError, yaml.YAMLError, ScenarioError) as e:
        raise ScenarioError("--resume", f"{str(p)!r} is not a readable run ({type(e).__name__})") from None
    return args, dict(cfg)


def config_yaml(cfg: Mapping) -> str:
    return yaml.safe_dump({ENV_ID: dict(cfg)}, sort_keys=False)


def _status(run_dir, **kw):
    atomic_write_text(Path(run_dir) / "status.json", json.dumps(kw, indent=2) + "\n")


def damper_action(spec: str | None, env_kwargs: Mapping | None = None, option: str = "--init-action") -> dict | None:
    """``--init-action`` / ``--reward-baseline``: ``best-passive`` (the tuned
    coefficient of models/baselines/tuned.json) or ``passive:D`` -> the damper
    coefficient and its action (the environment's logarithmic map), or None."""
    if spec is None:
        return None
    name, _, arg = str(spec).strip().partition(":")
    if name == "best-passive" and not arg:
        from terminal_entry.agents import tuned_params
        d = float(tuned_params("best-passive")["coefficient"])
    elif name == "passive" and arg:
        try:
            d = float(arg)
        except ValueError:
            raise ScenarioError(option, f"expected passive:COEFFICIENT, got {spec!r}") from None
    else:
        raise ScenarioError(option, f"expected best-passive or passive:COEFFICIENT, got {spec!r}")
    from terminal_entry.agents import Plant
    from terminal_entry.envs.core import EnvCore, damper_to_action
    plant = Plant.from_core(EnvCore(**{**dict(env_kwargs or {}), "distribution": None}))
    dmin, dmax = plant.d_min, plant.d_max
    if not dmin <= d <= dmax:
        raise ScenarioError(option, f"coefficient {d:g} is outside the damper range [{dmin:g}, {dmax:g}]")
    return {"spec": str(spec), "coefficient": d, "action": float(damper_to_action(d, dmin, dmax))}


def set_initial_action(model, action: float) -> None:
    """Make a fresh policy's mean action ``action`` (in [-1, 1]) whatever the
    observation: the last layer's bias takes it (through the tanh squash for
    SAC / TD3) and its weights are scaled down 100x, so that learning starts
    from that constant damper instead of the middle of the range."""
    import torch as th
    a = float(np.clip(action, -0.999, 0.999))
    pol = model.policy
    if hasattr(pol, "action_net"):                     # PPO, A2C: Gaussian, unsquashed
        layers, target = [pol.action_net], a
    elif hasattr(pol, "actor") and isinstance(pol.actor.mu, th.nn.Linear):   # SAC: tanh-squashed Gaussian
        layers, target = [pol.actor.mu], math.atanh(a)
    else:                                              # TD3: Linear + Tanh
        layers = [[m for m in pol.actor.mu if isinstance(m, th.nn.Linear)][-1]]
        target = math.atanh(a)
    with th.no_grad():
        for layer in layers:
            layer.weight.mul_(0.01)
            layer.bias.fill_(target)
    if hasattr(pol, "actor_target"):
        pol.actor_target.load_state_dict(pol.actor.state_dict())


def _arch(net_arch):
    """SB3's net_arch in one form, {"pi": [...], "vf": [...]} (the default 64x64)."""
    if net_arch is None:
        net_arch = [64, 64]
    if isinstance(net_arch, dict):
        return {"pi": list(net_arch.get("pi", [])), "vf": list(net_arch.get("vf", []))}
    return {"pi": list(net_arch), "vf": list(net_arch)}


def init_model_files(path, normalize: bool, policy_kwargs: Mapping | None = None, action: str | None = None):
    """``--init-from``: the policy (read without unpickling) and statistics of
    the model ``path`` (e.g. ``terminal-entry imitate``'s), checked for a run
    whose config does or does not normalize; ScenarioError otherwise."""
    from terminal_entry.agents.model_files import read_policy, read_statistics
    from terminal_entry.agents.policy import _normalization_path
    path = Path(path)
    if not path.is_file():
        raise ScenarioError("--init-from", f"{str(path)!r}: no such model file")
    try:
        pol = read_policy(path)
        norm = _normalization_path(path)
        stats = read_statistics(norm) if norm is not None else None
    except (ValueError, OSError) as e:
        raise ScenarioError("--init-from", f"{str(path)!r}: {e}") from None
    if pol.algorithm != "PPO" and pol.algorithm != "A2C":
        raise ScenarioError("--init-from", f"{str(path)!r} is a {pol.algorithm} policy; ppo and a2c start from it")
    n = getattr(pol.action_space, "n", None)
    have_action = "continuous" if n is None else f"discrete:{int(n)}"
    if action is not None and (action or "continuous") != have_action:
        raise ScenarioError("--init-from", f"{str(path)!r} acts on {have_action}; train it with --action "
                                           f"{have_action}")
    if policy_kwargs is not None:
        want = _arch(policy_kwargs.get("net_arch"))
        have = _arch(getattr(pol.policy, "net_arch", None))
        if want != have:
            raise ScenarioError("--init-from", f"{str(path)!r} has the network {have}, the config's policy_kwargs "
                                               f"{want}; give a config with the same net_arch")
    if stats is not None and stats.norm_obs and not normalize:
        raise ScenarioError("--init-from", f"{str(path)!r} was fitted on normalized observations "
                                           f"({norm.name}); the config must set normalize: true")
    return pol, stats


def init_from_model(model, env, path) -> None:
    """Start ``model`` from the weights of the model ``path`` (actor, critic,
    log std; the config's network must have the same shape) and its
    observation statistics (so the policy sees what it was fitted on)."""
    vecnorm = _vecnormalize_of(env)
    pol, stats = init_model_files(path, vecnorm is not None)
    try:
        model.policy.load_state_dict(pol.policy.state_dict())
    except RuntimeError as e:
        first = str(e).splitlines()[0] if str(e) else ""
        raise ScenarioError("--init-from", f"its network does not fit the config's policy_kwargs "
                                           f"({first[:160]})") from None
    if vecnorm is not None and stats is not None:
        vecnorm.obs_rms.mean = stats.mean.copy()
        vecnorm.obs_rms.var = stats.var.copy()
        vecnorm.obs_rms.count = float(stats.extra.get("obs_count", 1e4))


def eval_suite_of(env_kwargs: Mapping | None) -> str:
    """The validation suite of a run: that of the distribution it trains on
    (``envelope/validation`` for ``distribution="envelope"``), so that a run
    is selected on held-out draws of its own distribution."""
    from terminal_entry.envs.scenarios import DISTRIBUTIONS
    d = (env_kwargs or {}).get("distribution", "default")
    if isinstance(d, str) and d in DISTRIBUTIONS:     # named even when it is the default: a run
        return f"{d}/validation"                      # keeps its suite if the default changes
    return "validation"


def prepare_run(algo: str, cfg: Mapping, run_dir, seed: int, eval_freq: int, eval_episodes: int | None,
                checkpoint_freq: int, env_kwargs: Mapping | None = None, extra: Mapping | None = None) -> dict:
    """Create the run folder with ``config.yml`` and ``args.json``."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    args = {"algo": algo, "env_id": ENV_ID, "seed": int(seed), "total_timesteps": int(cfg["n_timesteps"]),
            "n_envs": int(cfg["n_envs"]), "eval_freq": int(eval_freq), "eval_episodes": eval_episodes,
            "eval_suite": eval_suite_of(env_kwargs), "checkpoint_freq": int(checkpoint_freq),
            "env_kwargs": dict(env_kwargs or {}), **dict(extra or {})}
    atomic_write_text(run_dir / "config.yml", config_yaml(cfg))
    atomic_write_text(run_dir / "args.json", json.dumps(args, indent=2) + "\n")
    return args


def train_run(run_dir, resume: bool = False, total_timesteps: int | None = None, progress_bar: bool = True,
              torch_threads: int | None = 1, on_eval=None, tensorboard: bool = True, verbose: int = 0) -> dict:
    """Train (or resume) the run in ``run_dir`` (made by :func:`prepare_run`)
    to its total timesteps; returns its status dict."""
    import torch as th
    run_dir = Path(run_dir)
    args, cfg = read_run(run_dir)
    algo = args["algo"]
    cls = algo_class(algo)
    if total_timesteps is not None and int(total_timesteps) != args["total_timesteps"]:
        args["total_timesteps"] = int(total_timesteps)
        atomic_write_text(run_dir / "args.json", json.dumps(args, indent=2) + "\n")
    total = int(args["total_timesteps"])
    if torch_threads:
        # one process, one CPU by default: torch's intra-op threads and the
        # environment's Numba kernels alike (a parallel Numba region waits for
        # every thread it starts; with a second job on the other core each
        # small SAC / TD3 step waited for it, 5-10x slower)
        import numba
        th.set_num_threads(int(torch_threads))
        numba.set_num_threads(min(int(torch_threads), numba.config.NUMBA_NUM_THREADS))
    env_kwargs = dict(args.get("env_kwargs") or {})
    if resume:   # temporaries of writes a kill interrupted (never read): remove them
        for t in [p for p in run_dir.rglob(".*.tmp")]:
            shutil.rmtree(t, ignore_errors=True) if t.is_dir() else t.unlink(missing_ok=True)
    ckpt = latest_checkpoint(run_dir) if resume else None
    state = None
    if ckpt is not None:
        state = checkpoint_io.read_checkpoint(ckpt)    # every part read safely, or exit 2
    elif resume:  # killed before its first checkpoint: start again, cleanly (before the monitor opens its file)
        for p in ("monitor.csv", "evaluations.csv", "evaluations.npz", "model.zip", "vecnormalize.json"):
            (run_dir / p).unlink(missing_ok=True)
        shutil.rmtree(run_dir / "tb", ignore_errors=True)
        shutil.rmtree(run_dir / "best", ignore_errors=True)
    baseline = args.get("reward_baseline")
    env = make_training_env(cfg, int(args["seed"]), run_dir / "monitor.csv", env_kwargs, resume=state,
                            reward_baseline=baseline["action"] if baseline else None)
    tb = str(run_dir / "tb") if tensorboard else None
    if state is not None:
        model = checkpoint_io.load_model(cls, ckpt / "model.zip", algorithm_kwargs(algo, cfg), env=env,
                                         device="cpu", force_reset=False, tensorboard_log=tb)
        if (ckpt / "replay_buffer.pkl").is_file():
            checkpoint_io.load_replay_buffer(model, ckpt / "replay_buffer.pkl")
        # load() reseeds (``_setup_model``) and may have re-armed the env's seeds: restore
        _sb3_vecenv_of(env)._seeds = checkpoint_io.loads(state["sb3_vecenv"])._seeds
        _set_rng_state(model, state["rng"])
    else:
        model = cls(cfg.get("policy", "MlpPolicy"), env, seed=int(args["seed"]), device="cpu",
                    tensorboard_log=tb, verbose=verbose, **algorithm_kwargs(algo, cfg))
        if args.get("init_action"):
            set_initial_action(model, args["init_action"]["action"])
        if args.get("init_from"):
            init_from_model(model, env, args["init_from"])
    cb = RunCallback(run_dir, args["eval_freq"], args.get("eval_episodes"), args["checkpoint_freq"],
                     env_kwargs=env_kwargs, state=state["callback"] if state else None, on_eval=on_eval,
                     eval_suite=args.get("eval_suite", "validation"),
                     status={"algo": algo, "total_timesteps": total, "finished": False,
                             "resumed_from": ckpt.name if ckpt is not None else None})
    if state is not None and cb.evaluations:      # drop evaluations made after the checkpoint
        write_evaluations(run_dir, cb.evaluations)
    done = int(model.num_timesteps)
    t0 = time.time()
    _status(run_dir, algo=algo, num_timesteps=done, total_timesteps=total, finished=False)
    if done < total:
        model.learn(total_timesteps=total - done, callback=cb, reset_num_timesteps=state is None,
                    tb_log_name="run", progress_bar=progress_bar)
    wall = time.time() - t0
    vecnorm = _vecnormalize_of(env)
    last = latest_checkpoint(run_dir)
    if args["checkpoint_freq"] > 0 and (last is None or _ckpt_steps(last) != int(model.num_timesteps)):
        # the end of learn() is an update boundary too: --resume --timesteps MORE extends exactly
        save_checkpoint(run_dir, model, env, cb.state())
    save_model_files(run_dir, model, vecnorm)
    finished = int(model.num_timesteps) >= total
    status = {"algo": algo, "num_timesteps": int(model.num_timesteps), "total_timesteps": total,
              "finished": finished, "stopped_early": cb.stopped, "wall_time_s_this_session": wall,
              "steps_per_s_this_session": (model.num_timesteps - done) / wall if wall > 0 else None,
              "resumed_from": ckpt.name if ckpt is not None else None,
              "best_validation_mean_return": None if not np.isfinite(cb.best) else float(cb.best)}
    _status(run_dir, **status)
    _monitor_of(env).results_writer.close()
    env.close()
    status["model"] = model
    return status


# --------------------------------------------------------------------------
# the trained models in models/ (small files) and retraining them

def export_model(run_dir, dest, checkpoint: str = "final") -> Path:
    """Copy a finished run's small files into ``dest``
    (``models/ALGO/TerminalEntry-v0_SEED``): the model and its normalization
    statistics (``checkpoint="final"``: the end of training; ``"best"``: the
    run's best validation evaluation, ``best/``), the resolved config, the
    arguments (with ``"exported"`` set to which one) and the validation
    evaluations."""
    run_dir, dest = Path(run_dir), Path(dest)
    if checkpoint not in ("final", "best"):
        raise ValueError(f"checkpoint: expected 'final' or 'best', got {checkpoint!r}")
    st = json.loads((run_dir / "status.json").read_text()) if (run_dir / "status.json").is_file() else {}
    if not st.get("finished"):
        raise ScenarioError("run", f"{str(run_dir)!r} has not finished training")
    src = run_dir / "best" if checkpoint == "best" else run_dir
    if not (src / "model.zip").is_file():
        raise ScenarioError("run", f"{str(run_dir)!r} has no {checkpoint} model")
    dest.mkdir(parents=True, exist_ok=True)
    for name in ("model.zip", "vecnormalize.json"):
        if (src / name).is_file():
            atomic_write_bytes(dest / name, (src / name).read_bytes())
    for name in ("config.yml", "evaluations.csv"):
        if (run_dir / name).is_file():
            atomic_write_bytes(dest / name, (run_dir / name).read_bytes())
    args = json.loads((run_dir / "args.json").read_text())
    args["exported"] = checkpoint
    atomic_write_text(dest / "args.json", json.dumps(args, indent=2) + "\n")
    return dest


def model_runs(models_dir) -> list[Path]:
    """The exported model folders under ``models_dir`` (model.zip beside a run's args.json and config.yml)."""
    root = Path(models_dir)
    return sorted(p.parent for p in root.glob("**/model.zip") if is_run(p.parent)) if root.is_dir() else []


def retrain_model(model_dir, run_dir, progress_bar: bool = False) -> Path:
    """Train again, from scratch, the run a model folder was exported from:
    same algorithm, resolved config, seed, timesteps, initial action and
    evaluation settings, into the (new) run folder ``run_dir``; returns it.
    On CPU the result is the same model bit for bit (SB3 and the environment
    are deterministic given the seed)."""
    args, cfg = read_run(model_dir)
    run_dir = Path(run_dir)
    if is_run(run_dir):
        shutil.rmtree(run_dir)
    if args["algo"] == "es":              # evolution strategies (training/es.py): its own loop
        from .es import es, resolve_config
        es(resolve_config(cfg), run_dir, seed=int(args["seed"]), progress=progress_bar,
           config_file=args.get("config_file"))
        return run_dir
    extra = {k: args[k] for k in ("init_action", "init_from", "reward_baseline", "config_file", "exported")
             if k in args}
    prepare_run(args["algo"], cfg, run_dir, int(args["seed"]), int(args["eval_freq"]), args.get("eval_episodes"),
                int(args["checkpoint_freq"]), env_kwargs=args.get("env_kwargs"), extra=extra)
    train_run(run_dir, progress_bar=progress_bar)
    return run_dir
