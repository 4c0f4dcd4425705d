"""``mpc`` searching the plans a plan-value network rates best (``plans:FOLDER,search=K``).

Why: ``mpc:mass=auto,loads=auto`` meets issue 12's bar on both held-out
suites, but it rates its ~80 candidate plans by rolling every one out on
its model each replan (about 4 times slower than real time on the 2-core
machine). A plan-value policy (``agents.plan_values``) rates the same plans
in one forward pass, but its ratings are a fit: it misses gains ``mpc``
finds and, in the entries its training saw least, picks plans that add
load. This keeps ``mpc``'s loop (its planning window, replanning every
``replan`` steps, its online load estimate, its plan memory) and its rule,
and narrows only its search: the network's predicted gains pick the
``search`` plans worth rating (the K highest); those, best-passive's and
the plan in force are rolled out on the model under the rated load, and
``mpc``'s rule chooses among them: the best model return that, under each
of the check's loads too, returns at least holding best-passive with a
peak contact force no higher, else best-passive's. So about ``K + 2`` plans are rated per replan instead
of ~80, and what is adopted has passed ``mpc``'s own test; where the
network's top K hold ``mpc``'s choice, it is ``mpc``'s choice. Every
searched plan that beats best-passive's at the rated load goes to the
check (until this round the check took the K best of the K + 2, so with
a plan in force and best-passive's rated last the (K + 1)-th was never
checked: 1 of the 100 validation entries changed, by +0.0018).

Since a plan whose peak is higher than best-passive's at the rated load
is never adopted, its rollout stops at the first step its peak passes
best-passive's (``prune=1``, the default; best-passive's plan is rolled
out first): the same choices as ``prune=0``, which rolls every plan out
in full (tested), in fewer model steps.

The loads are those of ``mpc:mass=auto,loads=auto``: before the estimate is
trusted the rated load is the range's middle and the check's loads its
ends; then the estimate, and its neighbours one grid step away. A network
trained with ``mass_input`` is asked at the rated load.

What it is not: a policy that runs without the model. Each replan costs up
to ``K + 2`` rollouts of the rest of the episode under the rated load and
``K + 1`` under each checked one, their shared prefixes stepped once
(``stats``: model steps and their wall time); ``benchmarks/controller_cost.py``
measures it. ``plans:FOLDER,search=K,coarse=F`` runs the model at F times
the plant's steps (``agents.mpc``, "The model's steps"), ``threads=N`` its
rollouts on N threads ("Rolling the plans out"), ``prune=0`` rolls every
plan out in full, ``etd=1`` integrates the damper's term exactly ("The
model's steps"): ``plans:models/plan_values/TerminalEntry-v0_1/best,search=16,coarse=2,etd=1``,
chosen on validation, halves the cost again with the same choices on 88
of the 100 validation entries.

A bounded decision latency (``budget=S``, ``delay=D``). What a terminal's
computer must meet is the longest replan, not the average: the search
above takes up to 60 to 74 ms for one replan over the 100 validation
entries (its 99th percentile 20 to 22 ms; three runs on this machine, one
core), against a control period of 10 ms.
``budget=S`` caps the model steps of each replan (the search's and its
check's together; the kernels stop where the cap falls, and a plan not
rated by then cannot be adopted): the plan in force and best-passive's
are rolled out first, then the network's order, and the steps one plan's
check needs under every checked load are held back for it. If
best-passive's own rollout does not fit, best-passive's plan is played.
``delay=D`` (mpc's) gives the replan D control periods (it starts D steps
ahead, from the model's prediction). Together they bound the latency by
the budget times the cost of a model step on the machine
(``benchmarks/controller_cost.py`` measures both). A budget no replan
reaches plays the search's own actions (tested).
"""
from __future__ import annotations

import time

import numpy as np

from terminal_entry.envs import core as C
from .mpc import MPC
from .plan_values import PlanValues

__all__ = ["PlanSearch"]

MPC_SETTINGS = {"mass": "auto", "loads": "auto"}


class PlanSearch(MPC):
    """``mpc`` searching only the plans the network rates best (module doc)."""

    name = "plans"

    def __init__(self, folder, search: int, d_passive: float | None = None, coarse: float = 1.0, threads: int = 1,
                 prune: int = 1, etd: int = 0, budget: int = 0, delay: int = 0, **overrides):
        if not isinstance(search, int) or search < 1:
            raise ValueError(f"agent 'plans': search={search!r} is not valid (the number of plans to search, >= 1)")
        if overrides:
            raise ValueError(f"agent 'plans': {', '.join(sorted(overrides))} set the policy's own choice; "
                             "with search=K mpc's rule chooses (give one or the other)")
        # mpc's check verifies every searched plan that beats best-passive at the rated load
        super().__init__({**MPC_SETTINGS, "check": search, "coarse": coarse, "threads": threads,
                          "prune": prune, "etd": etd, "budget": budget, "delay": delay}, d_passive=d_passive)
        self.policy = PlanValues(folder)
        if self.policy.load_inputs:
            raise ValueError(f"agent 'plans': {folder} reads the load estimate's evidence (load_inputs); "
                             "search=K asks a network of the observation, or of it and the carrier mass")
        self.stats.update(rated=0, checked=0)

    def bind(self, env):
        super().bind(env)                  # the network is only asked for values: its policy stays unbound
        self.min_horizon = max(self.settings["switches"]) + 1       # every switch inside: the network's plan set
        first = self.candidates(self.min_horizon, None)[0][:, 0]
        if len(first) != self.policy.nb or not np.allclose(first, self.policy.first_action, atol=1e-6):
            raise ValueError(f"agent 'plans': {self.policy.folder} was trained on another plan set "
                             f"({self.policy.nb} plans) than mpc's ({len(first)}) with this damper range")
        return self

    def rate(self, q, i: int, mass: float, obs=None) -> np.ndarray:
        """The network's predicted gain of every plan of its set from row
        ``i``'s state, or from observation ``obs`` (at carrier ``mass`` for a
        mass-input network); the search order. Its predicted peak rises are
        not used: the model's rollouts test every searched plan's peak (on
        validation, filtering by them first searched fewer plans for less:
        +0.0490 against +0.0498 at K = 8)."""
        gain, _ = self.policy.values_at(q.raw[i:i + 1] if obs is None else obs[None], [mass])
        self.stats["rated"] += 1
        return gain[0]

    def best_plan(self, q, i: int, step: int, tail, mass: float | None = None, loads=None, ahead=None):
        """``mpc``'s choice among the ``search`` plans the network rates best,
        best-passive's and the plan in force (module doc); ``ahead``: mpc's
        (``delay=D``: the plan from the model's prediction D steps on, the
        network asked at the predicted observation)."""
        m = self.model_mass if mass is None else mass
        t0 = time.perf_counter()
        row, n = self.model_row(q, i, step, m, ahead)
        if row is None:
            return None, -np.inf
        D = 0 if ahead is None else len(ahead)
        A = self.candidates(max(n - step - D, self.min_horizon), tail)[0]
        obs = None
        if D:    # the observation as the environment would give it (float32)
            obs = row[C.O_OBS:C.O_OBS + q.raw.shape[1]].astype(np.float32).astype(np.float64)
        r = self.rate(q, i, m, obs)
        jp = self.passive_plan
        top = [int(b) for b in np.argsort(-r, kind="stable") if b != jp][:self.settings["check"]]
        self.stats["replans"] += 1
        # best-passive's, the plan in force (the last candidate: the tail), then the
        # network's order (the order changes no rating; it is what a budget reaches)
        rows = [jp] + list(range(len(r), len(A))) + top
        # a plan whose peak passes best-passive's is never adopted: its rollout stops there
        b, ran = self.rated_in_order(q, i, step, row, A, rows, m, loads, ahead, count=len(rows), bound_plan=0)
        self.stats["checked"] += ran
        self.stats["plan_seconds"] += time.perf_counter() - t0
        return A[b], self.last_return

    def params(self):
        return {"folder": str(self.policy.folder), "search": self.settings["check"], "mass": "auto", "loads": "auto",
                "coarse": self.settings["coarse"], "threads": self.settings["threads"],
                "prune": self.settings["prune"], "etd": self.settings["etd"], "budget": self.settings["budget"],
                "delay": self.settings["delay"]}
