"""Stable-Baselines3 policies as controllers (``sb3:PATH.zip``).

A trained model is a ``model.zip`` saved by SB3, optionally with its
normalization statistics beside it, found in this order: ``PATH`` with
``.vecnormalize.json`` / ``.vecnormalize.pkl`` for ``.zip``; ``vecnormalize.json``
or ``vecnormalize.pkl`` in the same folder (this project's runs and models);
``TerminalEntry-v0/vecnormalize.pkl`` in the same folder (RL Baselines3 Zoo's
``<run>/TerminalEntry-v0.zip`` or ``<run>/best_model.zip``). The observation
is normalized with them before the policy sees it, exactly as in training.
A ``Discrete(K)`` policy (trained with ``action="discrete:K"``) acts through
its levels' continuous values (``envs.core.action_levels``), so like every
controller it drives the default, continuous environment.

Nothing in these files runs code: the archive and the statistics are read by
:mod:`agents.model_files` (JSON, tensors through
``torch.load(weights_only=True)``, and a parser of VecNormalize pickles that
builds only arrays). Every way a model file can be unusable (missing, not an
SB3 archive, a pickled part this loader does not rebuild, spaces that do not
match the environment) raises ``ValueError`` with one line.
"""
from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from .base import Controller, plant_of
from .model_files import read_policy, read_statistics

ENV_ID = "TerminalEntry-v0"


def normalization_candidates(path: Path) -> list[Path]:
    """Where the statistics of model ``path`` may be, first found wins."""
    stem = path.with_suffix("")
    return [stem.with_name(stem.name + ".vecnormalize.json"), stem.with_name(stem.name + ".vecnormalize.pkl"),
            path.parent / "vecnormalize.json", path.parent / "vecnormalize.pkl",
            path.parent / ENV_ID / "vecnormalize.pkl"]


def _normalization_path(path: Path) -> Path | None:
    return next((c for c in normalization_candidates(path) if c.is_file()), None)


class SB3Agent(Controller):
    """A trained SB3 policy behind the project's controller interface."""

    requires = "sensors"   # decided by the model's observation length at bind()

    def __init__(self, model, statistics=None, label: str = "sb3", statistics_path=None):
        super().__init__()
        self.model = model               # agents.model_files.SB3Policy (or anything with predict and spaces)
        self.statistics = statistics
        self.statistics_path = None if statistics_path is None else str(statistics_path)
        self.name = label

    def bind(self, env):
        plant = plant_of(env)
        want = self.model.observation_space.shape
        if want != (plant.obs_dim,):
            raise ValueError(f"the model observes shape {want}, the environment gives "
                             f"({plant.obs_dim},) (observation={plant.mode!r})")
        if self._levels is None and self.model.action_space.shape != (1,):
            raise ValueError(f"the model acts with shape {self.model.action_space.shape}, "
                             "the environment takes (1,)")
        return super().bind(env)

    @property
    def _levels(self):
        """A Discrete(K) model's levels as continuous actions (None: a Box model)."""
        n = getattr(self.model.action_space, "n", None)
        if n is None:
            return None
        from terminal_entry.envs.core import action_levels
        return action_levels(f"discrete:{int(n)}")

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        return obs if self.statistics is None else self.statistics.normalize(obs)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        self._check_bound()
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        a, state = self.model.predict(self.normalize(obs.reshape(-1, obs.shape[-1])), state=state,
                                      episode_start=episode_start, deterministic=deterministic)
        levels = self._levels
        if levels is not None:
            # a Discrete(K) policy acts through its level's continuous value, so it
            # runs on the default (continuous) environment, as on action="discrete:K"
            a = levels[np.asarray(a, dtype=np.int64).reshape(-1)]
        a = np.clip(np.asarray(a, dtype=np.float32).reshape(-1, 1), -1.0, 1.0)
        return (a.reshape(1) if single else a), state

    def numpy_actor(self):
        """``act(observations) -> actions`` (n,) float64, the deterministic
        action of :meth:`predict` computed in numpy (about 0.13 ms a call
        for a few rows against torch's 1.1 ms, measured in the load check's
        loop: for controllers that roll this policy out in a model,
        ``agents.shield``), or ``None`` if the policy
        is not a plain MLP ``ActorCriticPolicy`` with tanh or ReLU layers."""
        import torch as th
        pol = getattr(self.model, "policy", None)
        net = getattr(getattr(pol, "mlp_extractor", None), "policy_net", None)
        head = getattr(pol, "action_net", None)
        if net is None or not isinstance(head, th.nn.Linear) or getattr(pol, "squash_output", False) \
                or getattr(pol, "features_extractor", None).__class__.__name__ != "FlattenExtractor":
            return None
        acts = {th.nn.Tanh: np.tanh, th.nn.ReLU: lambda x: np.maximum(x, 0.0)}
        fs = []                                   # each hidden layer's activation
        for m in net:
            if isinstance(m, th.nn.Linear):
                fs.append(None)
            elif type(m) in acts and fs and fs[-1] is None:
                fs[-1] = acts[type(m)]
            else:
                return None
        if None in fs:
            return None
        *hidden, (w_out, b_out) = [(w.T.copy(), b) for w, b in map(linear_arrays, actor_linears(pol))]
        layers = [(w, b, f) for (w, b), f in zip(hidden, fs)]
        levels = self._levels

        def act(obs):
            h = np.asarray(self.normalize(np.asarray(obs, dtype=np.float32)), dtype=np.float64)
            for w, b, f in layers:
                h = f(h @ w + b)
            out = h @ w_out + b_out
            a = levels[np.argmax(out, axis=1)] if levels is not None else out[:, 0]
            return np.clip(a, -1.0, 1.0)

        return act

    def params(self) -> dict:
        return {"algorithm": getattr(self.model, "algorithm", type(self.model).__name__),
                "normalized": self.statistics is not None and self.statistics.norm_obs,
                "statistics": self.statistics_path}


def actor_linears(policy) -> list:
    """An SB3 ``ActorCriticPolicy``'s actor layers in order: the hidden
    ``Linear`` layers of its policy network, then the action head."""
    import torch as th
    return [m for m in policy.mlp_extractor.policy_net if isinstance(m, th.nn.Linear)] + [policy.action_net]


def linear_arrays(layer) -> tuple[np.ndarray, np.ndarray]:
    """A torch ``Linear`` layer's (weight (out, in), bias (out,)) as float64 arrays."""
    return layer.weight.detach().double().numpy().copy(), layer.bias.detach().double().numpy().copy()


def load_sb3_agent(path, env) -> SB3Agent:
    """Load ``path`` (an SB3 ``.zip``) and bind it to ``env``; one-line errors
    (without the spec: the caller prefixes it)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError("no such model file")
    if not zipfile.is_zipfile(path):
        raise ValueError("not a Stable-Baselines3 model (not a zip archive)")
    model = read_policy(path)
    norm = _normalization_path(path)
    stats = None
    if norm is not None:
        try:
            stats = read_statistics(norm)
        except (ValueError, OSError) as e:
            raise ValueError(f"cannot read its normalization statistics {norm}: {e}") from None
        if stats.mean.shape != model.observation_space.shape:
            raise ValueError(f"its normalization statistics {norm} are of shape {stats.mean.shape}, "
                             f"the model observes {model.observation_space.shape}")
    return SB3Agent(model, stats, f"sb3:{path}", norm).bind(env)
