"""Terminal entry of detachable ropeway vehicles: the simulator (``envs.physics``)
and the Gymnasium environment ``TerminalEntry-v0``, registered on import::

    import terminal_entry, gymnasium as gym
    env = gym.make("TerminalEntry-v0")
    venv = gym.make_vec("TerminalEntry-v0", num_envs=64, vectorization_mode="vector_entry_point")
"""
from gymnasium.envs.registration import register, registry

ENV_ID = "TerminalEntry-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="terminal_entry.envs.terminal_entry:TerminalEntryEnv",
        vector_entry_point="terminal_entry.envs.vector:TerminalEntryVectorEnv",
        # episodes end by termination (the sheave leaves the rail): no time limit
        max_episode_steps=None,
    )

__all__ = ["ENV_ID"]
