"""A training-only reward transform: each step's reward minus the reward the
same step earns on the same scenario with a constant damper (a control
variate, ``--reward-baseline best-passive``).

Why: the return varies across scenarios by about 0.5 (line speed, carrier
mass, swing), while the room a schedule has over the best passive damper is
about 0.06 (the oracle's). The critic cannot see the carrier mass before
contact, so the scenario-to-scenario spread reaches the advantages as noise
ten times the signal. Subtracting, step by step, the rewards of a shadow run
of the same scenario with the constant damper removes most of it: both runs
earn the same in free flight, and the difference is what the damper changes.

It does not change what is optimal: the shadow rewards depend only on the
scenario (drawn at reset) and the step index, not on the agent's actions, so
for every scenario the shifted return is the return minus a constant. The
episode's shifted return is exactly R - R_passive: if the episode ends early
(the sheave behind a lip at the mouth), the shadow's remaining rewards are
subtracted at the last step. In the terms of reward shaping this is potential-based (Ng, Harada & Russell
1999): with Phi(s_t) the discounted return-to-go of the shadow run from step
t (a function of the scenario and the step index, 0 at the end), the shift
of step t is ``gamma Phi(s_t+1) - Phi(s_t) = -b_t`` for every gamma, and the
discounted shaped return is the true one minus Phi(s_0)
(tests/test_training.py checks both identities). An early end at the mouth
happens before the sheave touches the trumpet, so no action causes or avoids
it; the shadow's remaining rewards then come off at once, still a
per-scenario constant. The wrapper keeps no state of its own beyond a
cache: the shadow is a function of each row's scenario, and the step index is
the row's control-step counter, so a checkpointed run resumes exactly.
Evaluations and the monitor (below this wrapper) see the true reward.
"""
from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from terminal_entry.envs import core as C


def constant_action_rewards(core, scenario, action: float) -> np.ndarray:
    """Per-step rewards of one episode of ``scenario`` with a constant action."""
    row = np.zeros(C.ROW_SIZE)
    p, y0, aux = core.entry(scenario)
    row[C.O_P:C.O_AUX] = p
    row[C.O_AUX:C.O_Y] = aux
    row[C.O_Y:C.O_CTL] = y0
    C.row_reset(row)
    out = []
    a = float(action)
    while True:
        code = C.row_step(row, a)
        if code == C.CODE_NONFINITE:
            raise RuntimeError("the constant-damper shadow run blew up")
        out.append(row[C.O_TERMS + C.T_REWARD])
        if code != C.CODE_RUNNING:
            return np.array(out)


class PassiveBaselineReward(VecEnvWrapper):
    """``reward_t - reward_t(constant action)`` on each row's scenario (module doc).
    ``venv``: a VecEnv chain over :class:`envs.vector.SB3VecEnv`."""

    def __init__(self, venv, action: float):
        super().__init__(venv)
        self.action = float(action)
        e = venv
        while not hasattr(e, "venv") or not hasattr(e.venv, "scenarios"):
            e = e.venv
        self._native = e.venv                      # TerminalEntryVectorEnv
        self._shadow: list = [None] * self.num_envs     # (scenario, rewards) per row
        self._steps = np.zeros(self.num_envs, dtype=np.int64)

    def _rewards_of(self, r: int) -> np.ndarray:
        s = self._native.scenarios[r]
        got = self._shadow[r]
        if got is None or got[0] is not s:
            got = self._shadow[r] = (s, constant_action_rewards(self._native.core, s, self.action))
        return got[1]

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions):
        # the step index of each row's episode before this step (the native counter)
        self._steps = self._native._CTL[:, C.K_STEP].astype(np.int64)
        self._pending = [self._rewards_of(r) for r in range(self.num_envs)]
        self.venv.step_async(actions)

    def step_wait(self):
        obs, rew, done, infos = self.venv.step_wait()
        rew = np.array(rew, dtype=np.float64)
        for r in range(self.num_envs):
            base, k = self._pending[r], int(self._steps[r])
            if k < len(base):
                rew[r] -= base[k]
            if done[r] and k + 1 < len(base):
                rew[r] -= base[k + 1:].sum()       # an early end: the episode's shift stays R_passive
        return obs, rew.astype(np.float32), done, infos
