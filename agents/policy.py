"""Stable-Baselines3 policies as controllers (``sb3:PATH.zip``).

A trained model is a ``model.zip`` saved by SB3, optionally with its
``VecNormalize`` statistics beside it (``vecnormalize.pkl`` in the same
folder, or ``PATH.vecnormalize.pkl``); the observation is normalized with
those statistics before the policy sees it, exactly as in training. The
algorithm is read from the saved policy class (PPO / A2C share
``ActorCriticPolicy``; either class predicts with it).

Every way a model file can be unusable (missing, not an SB3 archive, spaces
that do not match the environment) raises ``ValueError`` with one line.
"""
from __future__ import annotations

import pickle
import zipfile
from pathlib import Path

import numpy as np

from .base import Controller, plant_of

NORMALIZATION_FILES = ("vecnormalize.pkl",)


def _algorithm(policy_class):
    module = getattr(policy_class, "__module__", "")
    from stable_baselines3 import A2C, PPO, SAC, TD3
    if ".sac." in module:
        return SAC
    if ".td3." in module:
        return TD3
    if ".a2c." in module:
        return A2C
    return PPO


def _normalization_path(path: Path) -> Path | None:
    for cand in (path.with_name(path.stem + ".vecnormalize.pkl"),
                 *(path.parent / n for n in NORMALIZATION_FILES)):
        if cand.is_file():
            return cand
    return None


class SB3Agent(Controller):
    """A trained SB3 policy behind the project's controller interface."""

    requires = "sensors"   # decided by the model's observation length at bind()

    def __init__(self, model, obs_rms=None, clip_obs: float = 10.0, epsilon: float = 1e-8,
                 label: str = "sb3"):
        super().__init__()
        self.model = model
        self.obs_rms = obs_rms
        self.clip_obs = float(clip_obs)
        self.epsilon = float(epsilon)
        self.name = label

    def bind(self, env):
        plant = plant_of(env)
        want = self.model.observation_space.shape
        if want != (plant.obs_dim,):
            raise ValueError(f"{self.name}: the model observes shape {want}, the environment gives "
                             f"({plant.obs_dim},) (observation={plant.mode!r})")
        if self.model.action_space.shape != (1,):
            raise ValueError(f"{self.name}: the model acts with shape {self.model.action_space.shape}, "
                             "the environment takes (1,)")
        return super().bind(env)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_rms is None:
            return obs
        z = (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        self._check_bound()
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        a, state = self.model.predict(self.normalize(obs.reshape(-1, obs.shape[-1])), state=state,
                                      episode_start=episode_start, deterministic=deterministic)
        a = np.clip(np.asarray(a, dtype=np.float32).reshape(-1, 1), -1.0, 1.0)
        return (a.reshape(1) if single else a), state

    def params(self) -> dict:
        return {"algorithm": type(self.model).__name__,
                "normalized": self.obs_rms is not None}


def load_sb3_agent(path, env) -> SB3Agent:
    """Load ``path`` (an SB3 ``.zip``) and bind it to ``env``; one-line errors."""
    path = Path(path)
    label = f"sb3:{path}"
    if not path.is_file():
        raise ValueError(f"{label}: no such model file")
    if not zipfile.is_zipfile(path):
        raise ValueError(f"{label}: not a Stable-Baselines3 model (not a zip archive)")
    from stable_baselines3.common.save_util import load_from_zip_file
    try:
        data, _, _ = load_from_zip_file(path, device="cpu", load_data=True)
        algo = _algorithm(data.get("policy_class"))
        model = algo.load(path, device="cpu")
    except Exception as e:  # noqa: BLE001 - any failure to read the archive is the same answer
        raise ValueError(f"{label}: cannot load the model ({type(e).__name__}: "
                         f"{str(e).splitlines()[0] if str(e) else 'corrupt file'})") from None
    obs_rms, clip, eps = None, 10.0, 1e-8
    norm = _normalization_path(path)
    if norm is not None:
        try:
            with open(norm, "rb") as f:
                vn = pickle.load(f)
            obs_rms, clip, eps = (vn.obs_rms if vn.norm_obs else None), vn.clip_obs, vn.epsilon
        except Exception as e:  # noqa: BLE001
            raise ValueError(f"{label}: cannot read its normalization statistics {norm.name} "
                             f"({type(e).__name__})") from None
    return SB3Agent(model, obs_rms, clip, eps, label).bind(env)
