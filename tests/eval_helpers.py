"""Helpers of the evaluator's tests: a small SB3 policy for TerminalEntry-v0."""
from __future__ import annotations

import importlib.util


def save_random_ppo(path, observation: str = "full") -> str:
    """An untrained PPO MLP policy of TerminalEntry-v0 saved to ``path``."""
    from stable_baselines3 import PPO
    from terminal_entry.training.evaluate import make_env
    env = make_env({"observation": observation} if observation != "full" else {})
    PPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0, device="cpu").save(path)
    return str(path)


class SB3Policy:
    """Picklable ``factory(env) -> controller`` over an SB3 model file (used
    while ``agents.policy`` is not available): ``model.predict`` as is."""

    def __init__(self, path):
        self.path = str(path)
        self.label = "sb3-local"

    def __call__(self, env):
        from stable_baselines3 import PPO
        return PPO.load(self.path, device="cpu")


def sb3_spec(path):
    """``sb3:PATH`` through agents.make_agent when the loader exists, else the local factory."""
    if importlib.util.find_spec("agents.policy") is not None:
        return f"sb3:{path}"
    return SB3Policy(path)
