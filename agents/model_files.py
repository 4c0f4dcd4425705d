"""Reading model files without running code from them.

An SB3 ``model.zip`` holds a JSON ``data`` entry whose non-JSON values
(the policy class, the spaces, schedules, buffers) are cloudpickled, and
``policy.pth`` with the weights. :func:`read_policy` never unpickles the
former: the policy class is named by the readable fields SB3 writes beside
each pickled value and looked up in a fixed table, the observation space
is rebuilt from its readable shape, the action space is the environment's
``[-1, 1]``, the schedules are not needed to act, and the weights load
through ``torch.load(weights_only=True)`` (tensors only). A zip that needs
anything else (pickled ``policy_kwargs`` such as a custom activation, a
policy class outside the table) is refused.

Normalization statistics: the project writes ``vecnormalize.json``
(:func:`statistics_json`). SB3 and RL Baselines3 Zoo write
``vecnormalize.pkl``, a pickle of ``VecNormalize``; :func:`read_statistics`
parses it with :class:`_StatisticsUnpickler`, which builds NumPy arrays and
dtypes for real and every other class (``VecNormalize``, ``RunningMeanStd``,
the Gymnasium spaces, NumPy generators) as an inert record of its arguments
and state: no constructor, ``__setstate__`` or ``__reduce__`` of the file's
choosing ever runs. A global outside those modules is refused.

Every failure raises ``ValueError`` with one line (no path: the caller
names the file).
"""
from __future__ import annotations

import io
import json
import math
import pickle
import re
import zipfile
from pathlib import Path

import numpy as np

MAX_ZIP_MEMBER = 256 << 20        # bytes of one member of a model zip read into memory
MAX_STATISTICS_FILE = 16 << 20    # bytes of a statistics file
STATISTICS_FORMAT = "terminal-entry/vecnormalize"

# (module of the pickled policy class, class name) -> policy class, by import path
POLICY_CLASSES = {
    ("stable_baselines3.common.policies", "ActorCriticPolicy"): ("stable_baselines3.common.policies",
                                                                "ActorCriticPolicy"),
    ("stable_baselines3.sac.policies", "SACPolicy"): ("stable_baselines3.sac.policies", "SACPolicy"),
    ("stable_baselines3.td3.policies", "TD3Policy"): ("stable_baselines3.td3.policies", "TD3Policy"),
}


def _readable(entry, field: str) -> str | None:
    return entry.get(field) if isinstance(entry, dict) and isinstance(entry.get(field), str) else None


def _policy_class(data: dict):
    entry = data.get("policy_class")
    module = _readable(entry, "__module__")
    init = _readable(entry, "__init__") or ""
    m = re.match(r"<function (\w+)\.__init__ ", init)
    key = (module, m.group(1) if m else None)
    if key not in POLICY_CLASSES:
        raise ValueError(f"policy class {key[1] or '?'} of {module or '?'} is not one this loader "
                         "rebuilds (ActorCriticPolicy, SACPolicy, TD3Policy)")
    import importlib
    mod, name = POLICY_CLASSES[key]
    return getattr(importlib.import_module(mod), name)


def _algorithm(data: dict, policy_class) -> str:
    name = policy_class.__name__
    if name == "SACPolicy":
        return "SAC"
    if name == "TD3Policy":
        return "TD3"
    return "PPO" if "clip_range" in data else "A2C"


def _shape(data: dict, key: str) -> tuple[int, ...]:
    entry = data.get(key)
    raw = entry.get("_shape") if isinstance(entry, dict) else None
    if _readable(entry, ":type:") != "<class 'gymnasium.spaces.box.Box'>" or not isinstance(raw, list):
        raise ValueError(f"its {key} is not a Box")
    if not raw or not all(type(n) is int and 1 <= n <= 4096 for n in raw):
        raise ValueError(f"its {key} has an unusable shape {raw!r}"[:200])
    return tuple(raw)


MAX_DISCRETE = 1024               # actions of a Discrete model (the environment's discrete:K limit)


def _action_space(data: dict):
    """The model's action space from its readable fields: the environment's
    Box [-1, 1] of shape (1,), or Discrete(n) (``action="discrete:n"``; only
    ActorCriticPolicy acts on it)."""
    from gymnasium import spaces
    entry = data.get("action_space")
    if _readable(entry, ":type:") == "<class 'gymnasium.spaces.discrete.Discrete'>":
        n, start = _readable(entry, "n"), _readable(entry, "start")
        if n is None or not n.isdigit() or not 2 <= int(n) <= MAX_DISCRETE or start != "0":
            raise ValueError(f"its Discrete action space has n={n!r}, start={start!r}; expected n from 2 to "
                             f"{MAX_DISCRETE}, start 0"[:200])
        return spaces.Discrete(int(n))
    if _shape(data, "action_space") != (1,):
        raise ValueError(f"the model acts with shape {_shape(data, 'action_space')}, the environment takes (1,)")
    return spaces.Box(-1.0, 1.0, (1,), np.float32)


def _member(z: zipfile.ZipFile, name: str) -> bytes:
    try:
        info = z.getinfo(name)
    except KeyError:
        raise ValueError(f"no {name!r} in the archive") from None
    if info.file_size > MAX_ZIP_MEMBER:
        raise ValueError(f"its {name!r} is {info.file_size} bytes (limit {MAX_ZIP_MEMBER})")
    return z.read(name)


class SB3Policy:
    """A rebuilt SB3 policy and what is known of it (``algorithm`` for labels)."""

    def __init__(self, policy, algorithm: str):
        self.policy, self.algorithm = policy, algorithm
        self.observation_space, self.action_space = policy.observation_space, policy.action_space

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self.policy.predict(observation, state=state, episode_start=episode_start,
                                   deterministic=deterministic)


def read_policy(path) -> SB3Policy:
    """The policy of the SB3 archive ``path``, rebuilt without unpickling."""
    import torch as th
    from gymnasium import spaces
    try:
        with zipfile.ZipFile(path) as z:
            data = json.loads(_member(z, "data"))
            weights = _member(z, "policy.pth")
    except (zipfile.BadZipFile, OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"not a readable Stable-Baselines3 archive ({type(e).__name__})") from None
    if not isinstance(data, dict):
        raise ValueError("its 'data' is not a JSON object")
    cls = _policy_class(data)
    kwargs = data.get("policy_kwargs", {})
    if not isinstance(kwargs, dict) or ":serialized:" in kwargs:
        raise ValueError("its policy_kwargs are pickled (a custom class such as activation_fn); "
                         "only JSON policy_kwargs are read")
    obs_space = spaces.Box(-np.inf, np.inf, _shape(data, "observation_space"), np.float32)
    act_space = _action_space(data)
    if isinstance(act_space, spaces.Discrete) and cls.__name__ != "ActorCriticPolicy":
        raise ValueError(f"a {cls.__name__} with a Discrete action space is not an SB3 model")
    if cls.__name__ == "ActorCriticPolicy":      # the on-policy algorithms pass use_sde themselves
        kwargs = {"use_sde": bool(data.get("use_sde", False)), **kwargs}
    try:
        policy = cls(obs_space, act_space, lambda _: 0.0, **kwargs)
        state = th.load(io.BytesIO(weights), map_location="cpu", weights_only=True)
        policy.load_state_dict(state)
    except Exception as e:  # noqa: BLE001 - bad kwargs, foreign tensors, shape mismatch: one answer
        first = str(e).splitlines()[0] if str(e) else ""
        raise ValueError(f"cannot rebuild its policy ({type(e).__name__}: {first[:200]})") from None
    policy.set_training_mode(False)
    return SB3Policy(policy, _algorithm(data, cls))


# --------------------------------------------------------------------------
# normalization statistics

class Statistics:
    """What acting needs of ``VecNormalize``: observation mean and variance,
    clip and epsilon (``norm_obs`` False: no observation normalization)."""

    def __init__(self, mean, var, clip_obs: float, epsilon: float, norm_obs: bool = True, extra=None):
        self.mean = np.asarray(mean, dtype=np.float64)
        self.var = np.asarray(var, dtype=np.float64)
        self.clip_obs, self.epsilon, self.norm_obs = float(clip_obs), float(epsilon), bool(norm_obs)
        self.extra = dict(extra or {})
        if self.mean.ndim != 1 or self.var.shape != self.mean.shape:
            raise ValueError(f"mean and var of shapes {self.mean.shape} / {self.var.shape}")
        if not (np.isfinite(self.mean).all() and np.isfinite(self.var).all() and (self.var >= 0).all()):
            raise ValueError("mean / var not finite, or a negative variance")
        if not (math.isfinite(self.clip_obs) and self.clip_obs > 0
                and math.isfinite(self.epsilon) and self.epsilon >= 0):
            raise ValueError(f"clip_obs {self.clip_obs!r} / epsilon {self.epsilon!r} out of range")

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """VecNormalize.normalize_obs, the same arithmetic."""
        if not self.norm_obs:
            return obs
        z = (obs - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)


    @classmethod
    def of(cls, vecnorm) -> "Statistics":
        """The statistics of an SB3 ``VecNormalize``."""
        return cls(vecnorm.obs_rms.mean, vecnorm.obs_rms.var, vecnorm.clip_obs, vecnorm.epsilon, vecnorm.norm_obs,
                   extra={"obs_count": float(vecnorm.obs_rms.count), "norm_reward": bool(vecnorm.norm_reward),
                          "clip_reward": float(vecnorm.clip_reward), "gamma": float(vecnorm.gamma),
                          "ret_rms": {"mean": float(np.asarray(vecnorm.ret_rms.mean)),
                                      "var": float(np.asarray(vecnorm.ret_rms.var)),
                                      "count": float(vecnorm.ret_rms.count)}})

    def to_json(self) -> str:
        """``vecnormalize.json`` (floats round-trip exactly through JSON)."""
        doc = {"format": STATISTICS_FORMAT, "version": 1, "norm_obs": self.norm_obs, "clip_obs": self.clip_obs,
               "epsilon": self.epsilon, "obs_mean": self.mean.tolist(), "obs_var": self.var.tolist(), **self.extra}
        return json.dumps(doc, indent=1) + "\n"


class _Record:
    """An inert stand-in of a pickled object: its arguments and state, nothing run."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs, self.state = args, kwargs, None

    def __setstate__(self, state):
        self.state = state


_RECORDED_MODULES = ("stable_baselines3.common.vec_env.", "stable_baselines3.common.running_mean_std",
                     "gymnasium.spaces.", "numpy.random.", "collections")
try:
    from numpy._core import multiarray as _multiarray
except ImportError:  # NumPy 1
    from numpy.core import multiarray as _multiarray
_NUMPY_ARRAYS = {(m, n) for m in ("numpy.core.multiarray", "numpy._core.multiarray")
                 for n in ("_reconstruct", "scalar")} | {("numpy", "ndarray"), ("numpy", "dtype")}


class _StatisticsUnpickler(pickle.Unpickler):
    _records: dict = {}

    def find_class(self, module, name):
        if (module, name) in _NUMPY_ARRAYS:   # arrays and dtypes: built for real (no code of the file's)
            return getattr(np, name) if module == "numpy" else getattr(_multiarray, name)
        if any(module == m.rstrip(".") or module.startswith(m) for m in _RECORDED_MODULES):
            key = (module, name)
            if key not in self._records:
                self._records[key] = type(str(name), (_Record,), {"pickled_as": f"{module}.{name}"})
            return self._records[key]
        _refuse(module, name)


def _refuse(module, name):
    raise pickle.UnpicklingError(f"{module}.{name} is not part of normalization statistics")


def _from_pickle(blob: bytes) -> Statistics:
    try:
        top = _StatisticsUnpickler(io.BytesIO(blob)).load()
    except (pickle.UnpicklingError, EOFError, TypeError, ValueError, AttributeError, IndexError,
            KeyError, MemoryError, RecursionError, UnicodeDecodeError) as e:
        raise ValueError(f"not a VecNormalize pickle ({type(e).__name__}: {str(e)[:120]})") from None
    if getattr(top, "pickled_as", "") != "stable_baselines3.common.vec_env.vec_normalize.VecNormalize" \
            or not isinstance(top.state, dict):
        raise ValueError("not a VecNormalize pickle")
    st = top.state
    rms = st.get("obs_rms")
    rms_state = getattr(rms, "state", None)
    if not isinstance(rms_state, dict):
        raise ValueError("its obs_rms is not a RunningMeanStd")
    ret = getattr(st.get("ret_rms"), "state", None) or {}
    try:
        extra = {"obs_count": float(rms_state["count"]), "norm_reward": bool(st["norm_reward"]),
                 "clip_reward": float(st["clip_reward"]), "gamma": float(st["gamma"]),
                 "ret_rms": {k: float(np.asarray(ret[k])) for k in ("mean", "var", "count")}}
        return Statistics(rms_state["mean"], rms_state["var"], st["clip_obs"], st["epsilon"], st["norm_obs"], extra)
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"an incomplete VecNormalize pickle ({type(e).__name__}: {str(e)[:80]})") from None


def _from_json(text: str) -> Statistics:
    try:
        doc = json.loads(text)
        if not isinstance(doc, dict) or doc.get("format") != STATISTICS_FORMAT:
            raise ValueError(f"format {doc.get('format')!r}, expected {STATISTICS_FORMAT!r}")
        extra = {k: doc[k] for k in ("obs_count", "norm_reward", "clip_reward", "gamma", "ret_rms") if k in doc}
        return Statistics(doc["obs_mean"], doc["obs_var"], doc["clip_obs"], doc["epsilon"], doc["norm_obs"], extra)
    except (ValueError, KeyError, TypeError, AttributeError) as e:
        raise ValueError(f"not a statistics file ({type(e).__name__}: {str(e)[:120]})") from None


def read_statistics(path) -> Statistics:
    """``vecnormalize.json`` (this project) or ``vecnormalize.pkl`` (SB3 / Zoo), parsed safely."""
    path = Path(path)
    size = path.stat().st_size
    if size > MAX_STATISTICS_FILE:
        raise ValueError(f"{size} bytes (limit {MAX_STATISTICS_FILE})")
    blob = path.read_bytes()
    if path.suffix == ".json":
        try:
            return _from_json(blob.decode("utf-8"))
        except UnicodeDecodeError:
            raise ValueError("not UTF-8 text") from None
    return _from_pickle(blob)


def convert_statistics(pkl_path) -> Path:
    """Write ``vecnormalize.json`` beside the VecNormalize pickle ``pkl_path``
    (parsed safely); returns its path. ``python -m terminal_entry.agents.model_files FILE.pkl ...``"""
    pkl_path = Path(pkl_path)
    from terminal_entry.envs.physics.run import atomic_write_text
    out = pkl_path.with_suffix(".json")
    atomic_write_text(out, read_statistics(pkl_path).to_json())
    return out


if __name__ == "__main__":
    import sys
    for arg in sys.argv[1:]:
        print(convert_statistics(arg))
