"""Model-predictive control of the trumpet damper (``mpc``).

A causal controller: at a replanning step it copies the *observed* state
into a row of its own plant model (the environment's row, stepped with the
environment's own compiled ``row_step``: the physics is not copied here),
rolls every candidate plan out from that snapshot to the episode's end, and
applies the first commands of the best one; between replans it plays the
rest of that plan.

What the model knows (and what it does not)
-------------------------------------------
The model scenario is the environment's base parameter set (the
installation's design values) with

* the line speed read from the observation (``speed``);
* the carrier mass **not** taken from the scenario. The load range is
  ``carrier=LO/HI`` [kg], by default the one the environment's distribution
  draws (the default distribution's when the environment replays given
  entries: the evaluator's): 400 to 800 kg on ``reference`` under
  ``legacy``, 400 to 1200 kg under ``envelope``. The model's mass is
  ``mass=KG``, by default the range's middle (its inertia scaled with it, as
  the distribution scales it; ``load=F``: F times the set's carrier mass, so
  a spec means the same load on any set), or ``mass=auto``: an online
  estimate, the mass of :data:`LOAD_POINTS` points across the range whose
  model has predicted the observed vehicle and trumpet state one control
  step ahead best so far, summed over the steps with contact (the middle
  until then);
* at each replan, the state of the ``full`` observation: the vehicle's
  angles and rates (every body: an ideal state estimator's output, the
  premise of the ``full`` mode), the trumpet's angle and rate, the actuator
  state (``damper``) and the running peak contact force; the time from the
  controller's own count of control steps. The swing amplitude and phase,
  the true carrier mass and inertia are never read.

So the model is wrong exactly where a terminal's would be: the load. The
hanger type must be the base set's (refused otherwise).

Candidate plans (one compiled call per replan, shared prefixes stepped once)
----------------------------------------------------------------------------
``levels`` constant commands log-spaced over the damper range, the tuned
``best-passive`` coefficient, bang-bang plans between ``d_min`` and
``d_max`` with one switch after ``s`` steps and with two switches (after
``s1`` and ``s2``), ``s`` from ``switches``, both directions; and the rest
of the plan in force (so a replan never picks a plan its model rates worse
than the current one). The horizon is the episode's end (``horizon=0``): the
plan must see the rail impact, about 1 s ahead.

The load check (``check=K``, 0: off)
------------------------------------
The model's load is a guess, and a plan that is best for the guessed load
can be much worse than the passive damper for the true one (a switch timed
to the swing of a heavier carrier arrives late for a lighter one). So a
plan is adopted only if, rolled out from the same snapshot under each load
of the load range's ends (the empty and the full carrier), and under the
model's own load, it returns at least what holding ``best-passive``'s
coefficient does under that load *and* its peak contact force is no higher:
the best of the model's ``K`` highest-rated candidates that passes, else
``best-passive``'s constant. Passing every load of the range is what makes
the plan no worse than the passive damper whatever the carrier carries
(the return is close to monotone in the load between the ends); the peak
condition keeps it from buying energy with load (a damper that raises the
worst loads is no better). Cost: up to ``2 (K + 1)`` rollouts per replan
beside the ~60 candidates'; the best-rated plan is checked alone first
and the rest only where it fails, under each further load only the plans
that passed every load before it, and (``prune=1``, the default) a
plan's rollout stops at the first step its peak exceeds the passive
plan's under that load: the same choice as checking them all in full
(``prune=0`` does; tested).

``loads=auto`` checks under the online load estimate of ``mass=auto`` and
its neighbours one grid step (a quarter of the range) to either side, within
the range, once the sheave has touched the trumpet (before that: the range's
ends, as ``loads=range``, the default). Why: told the true load and checked
under it alone, ``mpc`` gains about a quarter more on validation, and
planning at the estimate alone (``mass=auto``) gains almost none of it, so
the value of knowing the load lies in the check, which at the range's ends
refuses plans that would serve the actual carrier
(``benchmarks/load_knowledge.py``). The estimate's neighbours are kept in
the check because the five-point estimate is only as fine as its grid.
Combined with ``mass=auto`` the plans are rated at the estimate too.

The estimate is trusted only while its model class explains the motion
(``floor=S``, default 0.05): the model loads scale the carrier's inertia
with its mass, as the distribution does, and a carrier outside that class
(a full load with the empty cabin's inertia) is predicted badly by every
model load, so the narrowed check would run under wrong loads and can pass
a plan that loses to ``best-passive``. :func:`error_floor` is the part of
the accumulated prediction errors that no load explains (the least of the
parabola through the best grid load and its neighbours), as a share of the
largest; while it exceeds ``floor`` the check stays at the range's ends and
the plans are rated at the nominal mass, as ``mpc``'s. Inside the class the
error grows as the square of the load's distance from the true one and the
floor is at most 0.049 after the first contact step (0.059 at it) on the
``train`` and ``validation`` entries under ``best-passive``; on validation
``floor=0.05`` changes no return of ``mpc:mass=auto,loads=auto``. Early in
a contact a misspecified carrier can look like a well-specified lighter one
(a floor of 0.055 to 0.097 in its first steps on the README's example
entry), hence the tight default; ``floor=1`` trusts every estimate (the
controller as first evaluated). docs/training.md, "`mpc` checked on its
load estimate", has the figures.

The model's steps (``coarse=F``, default 1)
-------------------------------------------
The model integrates with the plant's integrator at F times the steps its
rules allow (the model row's ``numerics.step_scale`` times F, F in [1, 2]:
at 2 every rule, h omega <= 1 of the tyre mode and h d x_d^2 / I_T <= 1 of
the damper, stays below RK4's stability limit of 2.79, and a free step still
cannot close more than the gap bound). The prediction barely moves: from
the reset state, every candidate's return is the plant-step model's to
8e-5 and its peak to 1.4e-4 (relative), at 1.7 to 1.9 times fewer
integrator steps (5 m/s, 900 kg and the corners 1 m/s, 400 kg and 7 m/s,
1200 kg; tested to 2e-4 and 1e-3; 1.3e-3 at 2 m/s, 950 kg); at F = 3 the
returns move by 3e-3 and the steps no longer shrink. The environment itself
keeps the plant's steps.

``etd=1`` (default 0): in the model's steps where the sheave touches the
trumpet, the trumpet's rate is advanced by exponential RK4, the damper's
linear term taken exactly, and the damper's rate no longer limits the step
(``envs/physics/step.py``; docs/model.md, section 4). At d_max that rule
held the step near 0.17 ms: the stiffest constant plan now takes 228
integrator steps instead of 1 137 at ``coarse=2`` (5 m/s, 900 kg), at a
return 6e-3 off a fine-step reference where ``coarse=2`` alone is 6e-5
off (1e-4 to 1.4e-3 elsewhere; tested).

Rolling the plans out
---------------------
Plans that share a prefix step it once (:func:`prefix_tree`: each plan
departs from the earlier plan it shares the longest prefix with, from an
exact copy of that plan's row), for the candidates and for any subset of
them (the load check's, the plan search's); the returns equal separate
rollouts bit for bit (tested, also where a parent ends before its
children depart). ``threads=N`` (default 1) shares the trees out over N
numba threads (:func:`tree_bins`: whole trees, balanced by their steps;
bit for bit the serial kernel's returns): for one vehicle on a machine
with cores to spare, not beside the evaluator's worker processes, which
already fill the cores (on this 2-core machine 1.3 to 1.5 times faster on
six validation entries, nothing reliable over the whole suite).

A plan whose running peak contact force exceeds a bound can stop
(``returns_of(bound_plan=, bound=)``: return -inf, its peak the running
peak at the stop, its later children too, since they share that prefix):
the peak only grows, and a plan with a higher peak than the passive
plan's under the same load is never adopted. The load check uses it
(above); ``mpc``'s own search does not, because its rule checks the
``check`` candidates of highest return whatever their peaks, so a
stopped plan's unknown return could change which of them are checked.
The plan search (``agents.plan_search``) checks every plan it searched
and stops its search's rollouts too.

When it replans
---------------
Every ``replan`` control steps from ``lead`` steps before the sheave reaches
the trumpet's mouth until it passes the hinge (position s = 1; after that
the trumpet no longer touches it and the command has no effect on the
return). Before that the command is ``best-passive``'s coefficient (the
trumpet is at rest: only the actuator lag carries over). Deterministic: the
rollouts are serial and exact; the first best candidate wins ties.
The defaults were chosen on the ``validation`` suite (100 entries, this
integrator; ``benchmarks/strong_baselines.py --suite validation --no-oracle``
measures any spec), difference to best-passive [95 % CI], worst entry,
95th-percentile peak contact force (best-passive: 46.3 kN):

=====================================================  ==========================  ========  =======
spec                                                   diff. to best-passive       worst     p95 F
=====================================================  ==========================  ========  =======
replan=4, levels=4, switches to 45, no check (v2)      +0.0396 [+0.0299, +0.0502]  -0.0123   49.0 kN
  the same, load check on the return only, check=3     +0.0374 [+0.0279, +0.0480]  -0.0090   49.8 kN
  the same, load check on return and peak, check=3     +0.0308 [+0.0234, +0.0388]  -0.0079   45.9 kN
  check=8                                              +0.0318 [+0.0242, +0.0398]  -0.0079   45.9 kN
  check=8, replan=3                                    +0.0319 [+0.0245, +0.0400]  0         44.8 kN
  **check=8, levels=6, switches to 60**                +0.0330 [+0.0255, +0.0410]  0         44.8 kN
  check=8, levels=6, switches to 60, replan=2          +0.0355 [+0.0273, +0.0441]  0         43.8 kN
=====================================================  ==========================  ========  =======

``replan=2`` gains 0.0025 more at twice the cost per control step (and
twice the oracle's warm start, which replays ``mpc``): the default keeps
``replan=4``, the spec ``mpc:replan=2`` gives the other.

The check was added after version 2 lost 0.067 to best-passive on one test
entry (its model 600 kg, the carrier 464 kg); the choice among the variants
was made on validation only.

Replans computed over D control steps (``delay=D``, default 0)
--------------------------------------------------------------
As simulated, a replan acts at once on the state sampled at its step: its
computation must fit in the instant between sample and command. A real
controller needs time. With ``delay=D`` (0 to ``replan``) the plan that
takes over at step k is started at step k - D, from the model's
prediction of the state at step k (the row of step k - D stepped through
the D commands already fixed: the plan in force's, or best-passive's
before the first plan), under each load it is rated and checked at; the
load estimate is step k - D's. So the computation has D control periods,
and nothing observed after step k - D enters it (tested). The first plan
takes over where the window opens, as without the delay.

A work budget per replan (``budget=S``, default 0: none)
--------------------------------------------------------
The delay gives a replan D control periods; what fills them is its
rollouts. ``budget=S`` caps each replan at S model steps, the rating's and
the check's together, so its latency is at most about S times the wall
time of a model step on the computer at hand (``benchmarks/controller_cost.py``
measures both). The plans are rolled out in a fixed order: best-passive's,
the plan in force, then the candidate list (constant levels, then the
bang-bang plans by switch time); the kernels stop where the cap falls,
and a plan not rated by then cannot be adopted. The steps of one plan's
check and best-passive's under every checked load are held back for the
check; if best-passive's own rollout does not fit, its plan is played. A
budget no replan reaches plays the same actions as none (tested).
``agents.plan_search`` uses the same rule with a learned order.

Spec: ``mpc`` or ``mpc:replan=4,lead=10,levels=6,switches=2/5/10/15/20/30/45/60,mass=600,horizon=0,check=8``
(``mass=auto``: the online load estimate; ``loads=auto``: the check on it; ``floor=0.05``: when the estimate
is trusted; ``load=1``: the set's empty carrier; ``coarse=2``: the model at twice the plant's steps; ``threads=2``: its rollouts on two threads;
``prune=0``: no rollout stopped early, the same choices; ``etd=1``: the damper's term exactly; ``delay=2``: each replan
started two steps ahead; ``budget=1200``: at most 1200 model steps per replan; ``mass`` and ``load`` left out:
the nominal load).
Cost counters (``stats``): model steps, replans, their wall time, control
steps; ``benchmarks/strong_baselines.py`` reports them per control step
and the real-time factor.
"""
from __future__ import annotations

import math
import time

import numpy as np
import numba
from numba import njit, prange

from terminal_entry.envs import core as C
from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.scenarios import carrier_key, value_at

from .base import Controller, damper_actions, find_core
from .passive import positive

__all__ = ["MPC", "parse_mpc", "parse_floor", "parse_coarse", "COARSE_MAX", "step_count", "error_floor", "planning_window", "episode_steps",
           "MAX_PLAN", "LOAD_POINTS", "LOAD_FEATURES", "prefix_tree", "tree_bins"]

LOAD_POINTS = 5                # mass=auto: the loads it tells apart, evenly across the load range
LOAD_FEATURES = LOAD_POINTS + 1  # MPC.load_evidence: per load its relative fit, and whether it is trusted
PREDICTED = ("phi_1", "phi_2", "phi_3", "dphi_1", "dphi_2", "dphi_3", "phi_T", "dphi_T")
_PRED = np.array([C.FULL_NAMES.index(c) for c in PREDICTED])
_FORCE = C.FULL_NAMES.index("contact_force")
MAX_PLAN = 1024                # control steps a plan holds (episodes: 80 to 300)
DEFAULTS = {"replan": 4, "lead": 10, "levels": 6, "switches": (2, 5, 10, 15, 20, 30, 45, 60),
            "mass": None, "load": None, "carrier": None, "horizon": 0, "check": 8, "loads": "range",
            "floor": 0.05, "coarse": 1.0, "threads": 1, "prune": 1, "etd": 0, "delay": 0, "budget": 0}
COARSE_MAX = 2.0               # the model's step factor at which every step rule stays in RK4's stability
LOADS = ("range", "auto")      # the load check's loads: the range's ends, or the estimate and its neighbours
# state columns: step count, last position, step the plan started at, the
# load estimate's squared prediction errors, the last action and observation, the plan
S_STEP, S_POS, S_PLAN0, S_ERR = 0, 1, 2, 3
S_PREV_A = S_ERR + LOAD_POINTS
S_PREV_OBS = S_PREV_A + 1
S_PLAN = S_PREV_OBS + len(C.FULL_NAMES)
# delay=D: the step a plan being computed is for (-1: none), and that plan
S_PEND0 = S_PLAN + MAX_PLAN
S_PEND = S_PEND0 + 1
NO_BUDGET = np.iinfo(np.int64).max // 4     # the kernels' work budget when none is set [model steps]


@njit(cache=True)
def _row_return(row):
    aux = row[C.O_AUX:C.O_Y]
    ctl = row[C.O_CTL:C.O_STATS]
    return (aux[C.A_WE] * (ctl[C.K_E0] - ctl[C.K_E]) / aux[C.A_EREF]
            - aux[C.A_WP] * row[C.O_STATS + Lo.R_PEAK] / aux[C.A_FREF])


@njit(cache=True)
def _roll_plan(b, row0, A, PARENT, SLOT, START, SOFF, SNAP_STEP, SNAPS, RET, PEAK, done, bound, budget):
    """Plan ``b`` of :func:`_plan_returns` (its parent already rolled out),
    stopped once its running peak contact force exceeds ``bound`` [N] (RET
    -inf, PEAK that running peak: the plan cannot be adopted) or once it has
    taken ``budget`` model steps (RET -inf, PEAK inf: not rated); returns its
    model steps."""
    if PARENT[b] >= 0 and done[SLOT[b]]:
        RET[b] = RET[PARENT[b]]          # the parent ended (or was stopped) before this plan departs from it
        PEAK[b] = PEAK[PARENT[b]]
        for j in range(SOFF[b], SOFF[b + 1]):
            done[j] = True               # and so did this one before its own children depart
        return 0
    steps = 0
    row = row0.copy() if PARENT[b] < 0 else SNAPS[SLOT[b]].copy()
    j = SOFF[b]
    code = C.CODE_RUNNING
    over = False
    cut = False
    for k in range(START[b], A.shape[1]):
        while j < SOFF[b + 1] and SNAP_STEP[j] == k:
            SNAPS[j, :] = row
            j += 1
        if steps >= budget:
            cut = True                   # the work budget is spent: this plan goes unrated
            break
        code = C.row_step(row, A[b, k])
        steps += 1
        if row[C.O_STATS + Lo.R_PEAK] > bound:
            over = True                  # the peak only grows: the plan is out whatever follows
            break
        if code != C.CODE_RUNNING:
            break
    while j < SOFF[b + 1]:
        done[j] = True
        j += 1
    if over or cut or code == C.CODE_NONFINITE or code == C.CODE_MOUTH:
        RET[b] = -np.inf
    else:
        RET[b] = _row_return(row)
    PEAK[b] = np.inf if cut else row[C.O_STATS + Lo.R_PEAK]
    return steps


@njit(cache=True)
def _plan_returns(row0, A, PARENT, SLOT, START, SOFF, SNAP_STEP, SNAPS, RET, PEAK, B0, BOUND, BUDGET):
    """Roll every plan A[b] out to termination (or A's length). A plan that
    differs from an earlier one (PARENT[b]) only from step START[b] on starts
    from that plan's row before step START[b] (snapshot SNAPS[SLOT[b]], taken
    while the parent ran: SNAP_STEP[SOFF[p]:SOFF[p + 1]] are the steps plan p
    keeps), so shared prefixes are stepped once; the rows are exact
    snapshots, so the returns equal separate rollouts. RET[b]: the return's
    value (-inf if the rollout blew up or reached a lip); PEAK[b]: the
    episode's peak contact force [N]. Every plan is stopped once its running
    peak exceeds ``BOUND`` (RET -inf, PEAK the running peak at the stop:
    :func:`_roll_plan`; np.inf: none), or, if ``B0 >= 0`` (a plan without
    a parent), plan B0's episode peak: B0 is rolled out first. Why: a plan
    whose peak is higher than the passive plan's is never adopted. The plans
    together take at most ``BUDGET`` model steps (B0 first, then in index
    order): past it they go unrated (RET -inf, PEAK inf). Returns model steps."""
    steps = 0
    done = np.zeros(SNAPS.shape[0], dtype=np.bool_)
    bound = BOUND
    if B0 >= 0:
        steps += _roll_plan(B0, row0, A, PARENT, SLOT, START, SOFF, SNAP_STEP, SNAPS, RET, PEAK, done, np.inf, BUDGET)
        bound = PEAK[B0]
    for b in range(A.shape[0]):
        if b != B0:
            steps += _roll_plan(b, row0, A, PARENT, SLOT, START, SOFF, SNAP_STEP, SNAPS, RET, PEAK, done, bound,
                                BUDGET - steps)
    return steps


@njit(cache=True, parallel=True)
def _plan_returns_parallel(row0, A, PARENT, SLOT, START, SOFF, SNAP_STEP, SNAPS, RET, PEAK, B0, BOUND, BUDGET,
                           BIN_OFF, ORDER, BIN_WORK):
    """:func:`_plan_returns` with the plans' trees shared out over threads:
    bin ``t`` rolls plans ORDER[BIN_OFF[t]:BIN_OFF[t + 1]] out in turn (whole
    trees, parents first), the bins in parallel, after plan B0 (if >= 0).
    Trees share no snapshot, so every plan is rolled out as the serial
    kernel does it: the same returns bit for bit. The budget left after B0
    is shared between the bins in proportion to their planned model steps
    ``BIN_WORK`` (a bin with nothing to do takes none: a check of one plan
    gets it all)."""
    done = np.zeros(SNAPS.shape[0], dtype=np.bool_)
    n = len(BIN_OFF) - 1
    steps = np.zeros(n, dtype=np.int64)
    first = 0
    bound = BOUND
    if B0 >= 0:
        first = _roll_plan(B0, row0, A, PARENT, SLOT, START, SOFF, SNAP_STEP, SNAPS, RET, PEAK, done, np.inf, BUDGET)
        bound = PEAK[B0]
    total = BIN_WORK.sum()
    for t in prange(n):
        share = np.int64((BUDGET - first) * (BIN_WORK[t] / total)) if total > 0 else np.int64(0)
        for i in range(BIN_OFF[t], BIN_OFF[t + 1]):
            if ORDER[i] != B0:
                steps[t] += _roll_plan(ORDER[i], row0, A, PARENT, SLOT, START, SOFF, SNAP_STEP, SNAPS, RET, PEAK, done,
                                       bound, share - steps[t])
    return steps.sum() + first


def tree_bins(A, parent, start, n: int, in_order: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(BIN_OFF, ORDER, BIN_WORK) for :func:`_plan_returns_parallel`: the plans' trees
    (a root and the plans departing from it, at any depth) in ``n`` bins of
    about equal model steps, each bin's plans in index order, so parents
    come first. The largest tree goes first into the lightest bin; with
    ``in_order`` (a work budget: the plans' order is what it reaches) the
    trees go in the order of their roots, each into the lightest bin, so
    that every bin's share of the budget reaches the plans earliest in the
    order first. BIN_WORK: each bin's model steps if its plans ran in full."""
    B, H = A.shape
    root = np.arange(B)
    for b in range(B):
        if parent[b] >= 0:
            root[b] = root[parent[b]]
    cost = np.bincount(root, weights=H - np.asarray(start), minlength=B)
    load, bins = np.zeros(n), [[] for _ in range(n)]
    for r in (np.flatnonzero(cost) if in_order else sorted(np.flatnonzero(cost), key=lambda r: -cost[r])):
        k = int(np.argmin(load))
        bins[k].append(r)
        load[k] += cost[r]
    order = [np.flatnonzero(np.isin(root, bn)) for bn in bins]
    off = np.zeros(n + 1, dtype=np.int64)
    off[1:] = np.cumsum([len(o) for o in order])
    return off, np.concatenate(order).astype(np.int64), load


def prefix_tree(A) -> tuple:
    """The prefix tree of plans ``A`` (B, H) for :func:`_plan_returns`:
    (PARENT, SLOT, START, SOFF, SNAP_STEP), each plan departing from the
    earlier plan it shares the longest prefix with (none: from the row), so
    shared prefixes are stepped once; the returns equal separate rollouts."""
    A = np.ascontiguousarray(A, dtype=np.float64)
    parent, start = _prefix_parents(A)
    keep = [[] for _ in range(len(A))]
    for b in np.flatnonzero(parent >= 0):
        if start[b] not in keep[parent[b]]:
            keep[parent[b]].append(int(start[b]))
    for k in keep:
        k.sort()
    return tree_arrays(parent, start, keep)


@njit(cache=True)
def _prefix_parents(A):
    """:func:`prefix_tree`'s (PARENT, START): for each plan the first earlier
    plan with the most steps in common (none if no step is), and the step it
    departs at (compiled: a replan's subset of plans gets its tree in
    microseconds, not the milliseconds of the array loop)."""
    B, H = A.shape
    parent, start = -np.ones(B, dtype=np.int64), np.zeros(B, dtype=np.int64)
    for b in range(1, B):
        best, p = 0, -1
        for c in range(b):
            k = 0
            while k < H and A[c, k] == A[b, k]:
                k += 1
            if k > best:
                best, p = k, c
        if p >= 0:
            parent[b], start[b] = p, min(best, H - 1)
    return parent, start


def tree_arrays(parent, start, keep) -> tuple:
    """(PARENT, SLOT, START, SOFF, SNAP_STEP) of :func:`_plan_returns` from each
    plan's parent (-1: none), departure step and the ascending steps ``keep``
    at which its children depart (its snapshots)."""
    soff = np.zeros(len(keep) + 1, dtype=np.int64)
    soff[1:] = np.cumsum([len(k) for k in keep])
    slot = np.array([soff[p] + keep[p].index(k0) if p >= 0 else -1 for p, k0 in zip(parent, start)], dtype=np.int64)
    return (np.asarray(parent, dtype=np.int64), slot, np.asarray(start, dtype=np.int64), soff,
            np.array([k for ks in keep for k in ks], dtype=np.int64))


def error_floor(err) -> float:
    """The part of the load estimate's accumulated prediction errors ``err``
    (one per grid load, evenly spaced) that no load explains, as a share of
    the largest: the least of the parabola through the best load and its two
    neighbours (the three end loads at an end), within their span. Near 0
    when the carrier is in the model's class (the error grows as the square
    of the load's distance from the true one); a large floor says no model
    load reproduces the motion (a carrier whose inertia does not scale with
    its mass), so the estimate must not be trusted."""
    e = np.asarray(err, dtype=float)
    top = float(e.max())
    if top <= 0.0:
        return 1.0
    j = min(max(int(np.argmin(e)), 1), len(e) - 2)
    y0, y1, y2 = e[j - 1], e[j], e[j + 1]
    a, b = 0.5 * (y0 + y2) - y1, 0.5 * (y2 - y0)
    x = min(1.0, max(-1.0, -b / (2.0 * a))) if a > 0.0 else 0.0
    return max(0.0, y1 + b * x + a * x * x) / top


def step_count(ctrl, state, i: int, position: float) -> int:
    """Row ``i``'s control steps so far (column ``S_STEP``), after starting
    its memory afresh (``ctrl.initial_state``) if the sheave went back since
    the last step (column ``S_POS``): a new episode (autoreset)."""
    if position < state[i, S_POS] - 1e-9:
        state[i] = ctrl.initial_state(1)[0]
    state[i, S_POS] = position
    return int(state[i, S_STEP])


def planning_window(position, speed, trumpet_length: float, control_dt: float, lead: int):
    """Whether the sheave at ``position`` (0 at the mouth, 1 at the hinge) and
    line ``speed`` lies in the planning window: from ``lead`` control steps
    before the mouth until the hinge (elementwise for arrays)."""
    to_mouth = -np.asarray(position) * trumpet_length / np.maximum(np.asarray(speed) * control_dt, 1e-12)
    return (np.asarray(position) < 1.0) & (to_mouth <= lead)      # to_mouth: control steps


def episode_steps(p, control_dt: float) -> int:
    """Control steps of an episode whose parameter vector is ``p`` (until the rail end)."""
    return int(math.ceil(float(p[Lo.P_TEND]) / control_dt - 1e-9))


def check_delay(agent: str, delay: int, replan: int) -> None:
    """A plan computed over ``delay`` control steps must be ready by the next
    replan (ValueError naming ``agent``)."""
    if delay > replan:
        raise ValueError(f"agent '{agent}': delay={delay} is longer than replan={replan} (a plan's computation "
                         "must end by the next replan)")


def parse_floor(agent: str, v: str) -> float:
    """The ``floor=`` setting (mpc's and the shield's): a share in (0, 1]
    (ValueError naming ``agent`` and the key)."""
    try:
        f = float(v)
    except ValueError:
        f = math.nan
    if not 0.0 < f <= 1.0:
        raise ValueError(f"agent '{agent}': floor={v!r} is not valid (a share in (0, 1]; 1: trust every estimate)")
    return f


def parse_coarse(agent: str, v: str) -> float:
    """The ``coarse=`` setting (mpc's, the plan search's, the shield's): the
    model's step factor in [1, COARSE_MAX] (ValueError naming ``agent``)."""
    try:
        f = float(v)
    except ValueError:
        f = math.nan
    if not 1.0 <= f <= COARSE_MAX:
        raise ValueError(f"agent '{agent}': coarse={v!r} is not valid (the model's step factor, "
                         f"1 to {COARSE_MAX:g}; 1: the plant's steps)")
    return f


def parse_mpc(arg: str | None) -> dict:
    """Settings from ``"replan=2,switches=2/5/10,mass=600"`` (ValueError naming the key)."""
    st = dict(DEFAULTS)
    for part in (p.strip() for p in (arg or "").split(",") if p.strip()):
        k, sep, v = (x.strip() for x in part.partition("="))
        if not sep or k not in DEFAULTS:
            raise ValueError(f"agent 'mpc': expected key=value settings (keys: {', '.join(DEFAULTS)}), got {part!r}")
        try:
            if k == "switches":
                vals = tuple(int(x) for x in v.split("/"))
                if not vals or min(vals) < 1 or list(vals) != sorted(set(vals)):
                    raise ValueError
                st[k] = vals
            elif k == "mass":
                st[k] = "auto" if v == "auto" else positive("agent 'mpc': mass", float(v),
                                                            "expected a carrier mass > 0 kg or auto")
            elif k == "carrier":
                lo, hi = (positive("agent 'mpc': carrier", float(x), "expected LO/HI carrier masses > 0 kg")
                          for x in v.split("/"))
                if not lo < hi:
                    raise ValueError
                st[k] = (lo, hi)
            elif k == "loads":
                if v not in LOADS:
                    raise ValueError(f"agent 'mpc': loads={v!r} is not valid (range or auto)")
                st[k] = v
            elif k == "floor":
                st[k] = parse_floor("mpc", v)
            elif k == "coarse":
                st[k] = parse_coarse("mpc", v)
            elif k == "load":
                st[k] = positive("agent 'mpc': load", float(v), "expected a factor > 0 of the set's carrier mass")
            else:
                n = int(v)
                if n < {"replan": 1, "lead": 0, "levels": 2, "horizon": 0, "check": 0, "threads": 1, "prune": 0,
                         "etd": 0, "delay": 0, "budget": 0}[k] or (k in ("prune", "etd") and n > 1):
                    raise ValueError
                st[k] = n
        except ValueError as e:
            if str(e).startswith("agent"):
                raise
            raise ValueError(f"agent 'mpc': {k}={v!r} is not valid (replan >= 1, lead >= 0, levels >= 2, "
                             "horizon >= 0 steps, check >= 0 candidates, switches increasing integers >= 1 "
                             "joined by '/', mass > 0 kg or auto, load > 0, carrier LO/HI kg with LO < HI, "
                             "floor in (0, 1], coarse in [1, 2], threads >= 1, prune and etd 0 or 1, "
                             "delay >= 0 steps, budget >= 0 model steps)") from None
    check_delay("mpc", st["delay"], st["replan"])
    if st["mass"] is not None and st["load"] is not None:
        raise ValueError("agent 'mpc': give mass or load, not both")
    return st


class MPC(Controller):
    """Plan-selection model-predictive control (module doc)."""

    name = "mpc"
    requires = "full"
    state_size = S_PEND + MAX_PLAN

    def __init__(self, settings: str | dict | None = None, d_passive: float | None = None):
        super().__init__()
        self.settings = parse_mpc(settings) if not isinstance(settings, dict) else {**DEFAULTS, **settings}
        check_delay(self.name, self.settings["delay"], self.settings["replan"])    # (parse_mpc's own, for a dict)
        self.d_passive = d_passive
        self.core = None
        self._templates: dict = {}
        self.stats = {"model_steps": 0, "replans": 0, "plan_seconds": 0.0, "control_steps": 0,
                      "checks_failed": 0}
        self.last_steps = 0                        # model steps of the last returns_of call

    # -- binding: the model's parameter set ------------------------------
    def bind(self, env):
        super().bind(env)
        core = find_core(env) if not isinstance(env, C.EnvCore) else env
        self.core = core if core is not None else C.EnvCore(distribution=None)
        if self.core.mode != "full":
            raise ValueError("mpc: needs observation='full'")
        base = self.core.base
        self._ck = carrier_key(base)
        self._m0 = float(value_at(base.data, self._ck))
        ik = self._ck[:-len("mass")] + "inertia"
        try:
            self._inertia = (ik, float(value_at(base.data, ik)))
        except Exception:
            self._inertia = None
        m = self.settings["mass"]
        self.auto = m == "auto"
        lo, hi = self.settings["carrier"] or self.load_range(self.core, self._m0)
        self.carrier_range = (lo, hi)
        load = self.settings["load"]
        self.model_mass = (m if m is not None and not self.auto else
                           load * self._m0 if load is not None else 0.5 * (lo + hi))
        self.mass_grid = tuple(float(x) for x in np.linspace(lo, hi, LOAD_POINTS))
        self.check_masses = (lo, hi)
        self.band = (hi - lo) / (LOAD_POINTS - 1)      # loads=auto: the estimate +- one grid step
        self.loads_auto = self.settings["loads"] == "auto"
        self.nbodies = base.nbodies
        if self.d_passive is None:
            self.d_passive = self.plant.d_nominal
        self._templates = {}
        return self

    @staticmethod
    def load_range(core, m0: float) -> tuple[float, float]:
        """(low, high) carrier mass [kg] of the loads the environment draws: its
        distribution's (a suite's: its entries' extremes), or the default
        distribution's when it draws none (replayed entries: the evaluator);
        the base's own carrier if nothing varies it."""
        from terminal_entry.envs.scenarios import DEFAULT_DISTRIBUTION
        r = core.carrier_range() or DEFAULT_DISTRIBUTION.carrier_range(m0)
        return (float(r[0]), float(r[1])) if r is not None else (m0, m0 * (1 + 1e-9))

    def params(self):
        s = self.settings
        return {"replan": s["replan"], "lead": s["lead"], "levels": s["levels"],
                "switches": "/".join(str(x) for x in s["switches"]),
                "model_mass": "auto" if self.auto else self.model_mass,
                "carrier": "/".join(f"{x:g}" for x in self.carrier_range),
                "horizon": s["horizon"], "check": s["check"], "loads": s["loads"], "floor": s["floor"],
                "coarse": s["coarse"], "threads": s["threads"], "prune": s["prune"], "etd": s["etd"],
                "delay": s["delay"], "budget": s["budget"]}

    def overrides(self, mass: float) -> dict:
        """The model scenario's carrier keys at ``mass`` (inertia scaled with it)."""
        over = {self._ck: float(mass)}
        if self._inertia is not None:
            over[self._inertia[0]] = self._inertia[1] * mass / self._m0
        return over

    def _template(self, speed: float, mass: float):
        """The model row at reset for line speed ``speed`` and carrier ``mass``
        (cached), and its episode's steps."""
        key = (float(speed), float(mass))
        t = self._templates.get(key)
        if t is None:
            # the environment's fast path for drawn entries (speed, carrier mass and inertia
            # patched into the base's packed arrays; bit for bit the general path's, tested)
            p, y0, aux, _ = self.core.prepare({**self.overrides(mass), "speed": key[0]}, None)
            row = np.zeros(C.ROW_SIZE)
            v = C.row_views(row)
            v["p"][:], v["y"][:], v["aux"][:] = p, y0, aux
            v["p"][Lo.P_STEP_SCALE] *= self.settings["coarse"]      # the model's integrator steps (coarse=F)
            v["p"][Lo.P_ETD] = float(self.settings["etd"])           # the damper's term exactly (etd=1)
            C.row_reset(row)
            n = episode_steps(p, self.core.control_dt)
            t = (row, n)
            if len(self._templates) > 256:
                self._templates.clear()
            self._templates[key] = t
        return t

    def prepare_rows(self, speed: float) -> None:
        """Build the model's rows at reset for line ``speed`` and every load it
        may rate, check or estimate at, so that no later replan has to: on
        an entry's first step (a terminal knows the line speed before the
        vehicle arrives, so it could build them earlier still). The same
        choices."""
        loads = {self.model_mass, *self.check_masses}
        if self.auto or self.loads_auto:
            loads.update(self.mass_grid)
        for m in sorted(loads):
            self._template(speed, m)

    def model_row(self, q, i: int, step: int, mass: float | None = None, ahead=None):
        """The model's row (carrier ``mass``, default the model's) with the
        observed state of row ``i`` at control step ``step``; with ``ahead``
        (actions), that row stepped through them: the model's prediction of
        the state ``len(ahead)`` steps later (None if the entry ends first)."""
        row0, n = self._template(q.speed[i], self.model_mass if mass is None else mass)
        row = row0.copy()
        y = row[C.O_Y:C.O_CTL]
        y[:] = 0.0
        for j in range(self.nbodies):
            y[Lo.S_PHI + j] = getattr(q, f"phi_{j + 1}")[i]
            y[Lo.S_DPHI + j] = getattr(q, f"dphi_{j + 1}")[i]
        y[Lo.S_PHIT] = q.phi_T[i]
        y[Lo.S_DPHIT] = q.dphi_T[i]
        ctl = row[C.O_CTL:C.O_STATS]
        ctl[C.K_T] = step * self.core.control_dt
        ctl[C.K_STEP] = step
        ctl[C.K_D] = ctl[C.K_CMD] = q.damper[i]
        ctl[C.K_PEAK] = q.peak_contact_force[i]
        ctl[C.K_E] = ctl[C.K_E0] = 0.0        # a common offset: plans compare by energy at their end
        row[C.O_STATS:C.O_WORK] = 0.0
        row[C.O_STATS + Lo.R_PEAK] = q.peak_contact_force[i]
        if ahead is not None:
            for a in ahead:
                if C.row_step(row, float(a)) != C.CODE_RUNNING:
                    return None, n
            self.stats["model_steps"] += len(ahead)
        return row, n

    # -- candidates --------------------------------------------------------
    def candidates(self, H: int, tail: np.ndarray | None):
        """Candidate plans (B, H) in action units (module doc) and their prefix
        tree for :func:`_plan_returns`: (A, PARENT, SLOT, START, SOFF, SNAP_STEP).
        Plan :attr:`passive_plan` (after the ``levels`` constants) holds
        best-passive's coefficient."""
        s = self.settings
        plans, parent, start, keep = [], [], [], []       # keep[b]: steps plan b snapshots

        def add(p, par=-1, k0=0):
            plans.append(p)
            parent.append(par)
            start.append(k0)
            keep.append([])
            return len(plans) - 1

        sw = [x for x in s["switches"] if x < H]
        levels = np.linspace(-1.0, 1.0, s["levels"])
        trunk = {float(a): add(np.full(H, a)) for a in levels}
        add(np.full(H, float(damper_actions(self.d_passive, self.plant.d_min, self.plant.d_max))))
        for a, b in ((-1.0, 1.0), (1.0, -1.0)):
            t = trunk[a]
            for s1 in sw:
                p = np.full(H, b)
                p[:s1] = a
                keep[t].append(s1)
                one = add(p, t, s1)
                for s2 in sw:
                    if s2 > s1:
                        p2 = p.copy()
                        p2[s2:] = a
                        keep[one].append(s2)
                        add(p2, one, s2)
        if tail is not None and len(tail):
            p = np.empty(H)
            m = min(H, len(tail))
            p[:m] = tail[:m]
            p[m:] = tail[m - 1]
            add(p)
        A = np.clip(np.stack(plans).astype(np.float32).astype(np.float64), -1.0, 1.0)
        return (A, *tree_arrays(parent, start, keep))

    @property
    def passive_plan(self) -> int:
        """The index of best-passive's constant among :meth:`candidates`' plans."""
        return self.settings["levels"]

    def best_plan(self, q, i: int, step: int, tail, mass: float | None = None, loads=None, ahead=None):
        """The best candidate plan for row ``i`` at ``step`` and its model return
        (``loads``: the check's, default :attr:`check_masses`); with ``ahead``
        (the actions of the next D steps), the plan from the model's
        prediction of the state D steps later, to start there (``delay=D``;
        None if the entry ends first)."""
        row, n = self.model_row(q, i, step, mass, ahead)
        if row is None:
            return None, -np.inf
        H = max(1, n - step - (0 if ahead is None else len(ahead)))
        if self.settings["horizon"]:
            H = min(H, self.settings["horizon"])
        A, *tree = self.candidates(H, tail)
        t0 = time.perf_counter()
        rated = self.model_mass if mass is None else mass
        self.stats["replans"] += 1
        if self.settings["budget"]:
            # best-passive's, the plan in force (the tail: the last candidate), then the list
            jp, base = self.passive_plan, len(A) - int(tail is not None and len(tail) > 0)
            rows = [jp] + list(range(base, len(A))) + [b for b in range(base) if b != jp]
            b = self.rated_in_order(q, i, step, row, A, rows, rated, loads, ahead)[0]
        else:
            R, PK = self.returns_of(row, A, tree)
            b = int(np.argmax(R))
            if self.settings["check"] and b != self.passive_plan:
                b = self.checked(q, i, step, A, R, PK, loads, rated=rated, ahead=ahead)
            self.last_return = float(R[b])
        self.stats["plan_seconds"] += time.perf_counter() - t0
        return A[b], self.last_return

    def rated_in_order(self, q, i: int, step: int, row, A, rows, rated: float, loads=None, ahead=None,
                       count: int | None = None, bound_plan: int = -1) -> tuple[int, bool]:
        """mpc's rule over the plans ``rows`` of ``A`` (best-passive's first),
        rolled out from ``row`` in that order within ``budget`` model steps
        (module doc, "A work budget per replan"): (the chosen plan, whether
        the check ran). The steps of one plan's check and best-passive's under
        every checked load are held back for the check; a plan not rated
        within the rest cannot be adopted, and if best-passive's own rollout
        does not fit, best-passive's plan is played. ``count``, ``ahead``:
        :meth:`checked`'s; ``bound_plan=0`` stops a plan's rollout where its
        peak passes best-passive's (``prune``). :attr:`last_return` holds the
        chosen plan's model return."""
        jp = self.passive_plan
        budget = self.settings["budget"] or None
        main = None
        if budget is not None:
            main = max(0, budget - 2 * len(self.check_loads(loads, rated)) * A.shape[1])
        ret, peak = self.returns_of(row, A[rows], bound_plan=bound_plan, budget=main)
        used = self.last_steps
        R, PK = np.full(len(A), -np.inf), np.full(len(A), np.inf)
        R[rows], PK[rows] = ret, peak
        b = int(np.argmax(R)) if np.isfinite(PK[jp]) else jp    # best-passive unrated: nothing can be adopted
        ran = b != jp and bool(self.settings["check"])
        if ran:
            b = self.checked(q, i, step, A, R, PK, loads, count=count, rated=rated,
                             budget=None if budget is None else budget - used, ahead=ahead)
        self.last_return = float(R[b])
        return b, ran

    def returns_of(self, row, plans, tree=None, bound_plan: int = -1, bound: float = np.inf,
                   budget: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(model return, episode peak contact force [N]) of each of ``plans``
        (B, H) rolled out from ``row``, their shared prefixes stepped once
        (``tree``: (PARENT, SLOT, START, SOFF, SNAP_STEP), :func:`prefix_tree`'s
        of ``plans`` if not given), the trees over ``threads`` threads,
        counted in ``stats``' model steps. A plan whose running peak exceeds
        ``bound`` [N], or plan ``bound_plan``'s episode peak (>= 0: a plan
        without a parent, rolled out first), is stopped there: return -inf,
        its peak the running peak at the stop (it cannot be adopted); with
        ``prune=0`` every plan is rolled out in full. ``budget``: at most so
        many model steps in all, ``bound_plan`` first, then in ``plans``'
        order; the plans past it go unrated (return -inf, peak inf).
        :attr:`last_steps` holds the model steps taken."""
        parent, slot, start, soff, snap_step = prefix_tree(plans) if tree is None else tree
        if bound_plan >= 0 and parent[bound_plan] >= 0:
            raise ValueError(f"mpc: the bounding plan {bound_plan} departs from another plan")
        if not self.settings["prune"]:
            bound_plan, bound = -1, np.inf
        ret, peak = np.empty(len(plans)), np.empty(len(plans))
        snaps = np.empty((max(1, len(snap_step)), C.ROW_SIZE))
        n = min(self.settings["threads"], numba.config.NUMBA_NUM_THREADS)
        args = (row, plans, parent, slot, start, soff, snap_step, snaps, ret, peak, int(bound_plan), float(bound),
                NO_BUDGET if budget is None else max(0, int(budget)))
        if n > 1:                                    # the trees over n threads (threads=N)
            before = numba.get_num_threads()
            numba.set_num_threads(n)
            try:
                off, order, work = tree_bins(plans, parent, start, n, budget is not None)
                if bound_plan >= 0:                              # rolled out before the bins
                    work[np.searchsorted(off, np.flatnonzero(order == bound_plan)[0], "right") - 1] -= \
                        plans.shape[1] - start[bound_plan]
                steps = _plan_returns_parallel(*args, off, order, work)
            finally:
                numba.set_num_threads(before)        # the caller's (the vector environment's batch step) kept
        else:
            steps = _plan_returns(*args)
        self.stats["model_steps"] += int(steps)
        self.last_steps = int(steps)
        return ret, peak

    def check_loads(self, loads=None, rated: float | None = None) -> list:
        """The loads :meth:`checked` rolls out: ``loads`` (default both ends
        of the load range) but the rated one (its rollouts are the search's)."""
        return [m for m in (self.check_masses if loads is None else loads)
                if rated is None or float(m) != float(rated)]

    def checked(self, q, i: int, step: int, A, R, PK, loads=None, count: int | None = None,
                rated: float | None = None, budget: int | None = None, ahead=None) -> int:
        """The best of the ``count`` (default ``check``) highest-rated plans
        that returns at least the passive plan's, with a peak contact force
        no higher, under the model's load (R, PK: the rollouts at load
        ``rated``) and under each of ``loads`` (default both ends of the load
        range); else the passive plan (module doc: the load check). With a
        ``budget`` of model steps, a plan whose check cannot be finished
        within it fails; ``ahead``: :meth:`best_plan`'s (each load's row is
        its own prediction)."""
        jp = self.passive_plan
        top = [int(b) for b in np.argsort(-R, kind="stable")[:self.settings["check"] if count is None else count]
               if R[b] > R[jp] and PK[b] <= PK[jp]]
        if not top:
            return jp
        rows = [self.model_row(q, i, step, m, ahead)[0] for m in self.check_loads(loads, rated)]
        if not rows:
            return top[0]
        if any(r is None for r in rows):
            return jp
        left = budget                               # None: no limit
        base = {}                                   # per load: the passive plan's (return, peak)
        # the best-rated plan alone first (where it passes, the others are not rolled
        # out), then the rest, first under the load where it failed; under each
        # further load only the plans that passed every load before it, and a plan's
        # rollout stops at the first step its peak exceeds the passive plan's: the
        # same choice as checking them all in full (a plan must pass every load), in
        # fewer rollouts
        order = list(range(len(rows)))
        for chunk in (top[:1], top[1:]):
            alive = list(chunk)
            for k in order:
                if not alive:
                    break
                row = rows[k]
                with_jp = k not in base
                sub = A[([jp] if with_jp else []) + alive]
                if with_jp:
                    ret, peak = self.returns_of(row, sub, bound_plan=0, budget=left)
                    base[k] = (ret[0], peak[0])
                    ret, peak = ret[1:], peak[1:]
                else:
                    ret, peak = self.returns_of(row, sub, bound=base[k][1], budget=left)
                if left is not None:
                    left -= self.last_steps
                # an unrated passive plan (budget spent: peak inf) passes nothing
                alive = [b for b, r, pk in zip(alive, ret, peak)
                         if np.isfinite(base[k][1]) and r >= base[k][0] and pk <= base[k][1]]
                if not alive:                       # the rest first under the load the best-rated failed
                    order = [k] + [x for x in order if x != k]
            if alive:
                return alive[0]                     # the best-rated plan that passed every load
        self.stats["checks_failed"] += 1
        return jp

    # -- acting --------------------------------------------------------------
    def initial_state(self, n: int):
        st = np.zeros((n, self.state_size))
        st[:, S_POS] = -np.inf
        st[:, S_PLAN0] = -1.0                      # no plan yet
        st[:, S_PEND0] = -1.0                      # none being computed
        return st

    def estimate(self, q, i: int, state) -> float:
        """mass=auto: add row ``i``'s one-step prediction errors of each load
        (from the last observation and action) and return the best load so far
        (the nominal mass while :meth:`trusted` says no)."""
        err = state[i, S_ERR:S_ERR + LOAD_POINTS]
        k = int(state[i, S_STEP])
        if k > 0 and (q.contact_force[i] > 0.0 or state[i, S_PREV_OBS + _FORCE] > 0.0):
            prev = self.view(state[i, S_PREV_OBS:S_PLAN])
            obs = q.raw[i, _PRED]
            for j, m in enumerate(self.mass_grid):
                row, _ = self.model_row(prev, 0, k - 1, m)
                C.row_step(row, float(state[i, S_PREV_A]))
                pred = row[C.O_OBS + _PRED]
                err[j] += float(np.sum((pred - obs) ** 2))
            self.stats["model_steps"] += len(self.mass_grid)
        if not self.trusted(state, i):
            return self.model_mass
        return self.mass_grid[int(np.argmin(err))]

    @staticmethod
    def estimated(state, i: int) -> bool:
        """Whether row ``i``'s load estimate has seen a contact step."""
        return bool(np.any(state[i, S_ERR:S_ERR + LOAD_POINTS] > 0.0))

    def trusted(self, state, i: int) -> bool:
        """Whether row ``i``'s estimate has seen a contact step and its model
        class explains the motion: :func:`error_floor` at most ``floor``."""
        return self.estimated(state, i) and error_floor(state[i, S_ERR:S_ERR + LOAD_POINTS]) <= self.settings["floor"]

    def estimate_loads(self, q, i: int, state) -> tuple:
        """(:meth:`estimate`, the loads ``loads=auto`` checks under): the
        estimate and its neighbours one grid step (:attr:`band`) to either
        side, within the load range (sorted, no repeats); None (the range's
        ends) while the estimate is not :meth:`trusted`."""
        self.estimate(q, i, state)
        return self.held_loads(state, i)

    def held_loads(self, state, i: int) -> tuple:
        """:meth:`estimate_loads` as row ``i``'s memory holds them, without
        adding this step's evidence (a controller played on in a model
        rollout with its estimate as it was: ``agents.shield``)."""
        if not self.trusted(state, i):
            return self.model_mass, None
        m = self.mass_grid[int(np.argmin(state[i, S_ERR:S_ERR + LOAD_POINTS]))]
        lo, hi = self.carrier_range
        return m, tuple(sorted({max(lo, m - self.band), m, min(hi, m + self.band)}))

    def update_estimate(self, q, i: int, state, owner=None) -> np.ndarray:
        """This step's evidence into row ``i``'s estimate (after starting the row
        afresh on a new episode, with ``owner``'s memory layout, default this
        controller's: :func:`step_count`); returns :meth:`load_evidence`. The
        step for a controller that reads the estimate without planning."""
        step_count(owner or self, state, i, q.position[i])
        self.estimate(q, i, state)
        return self.load_evidence(state, i)

    @staticmethod
    def remember(q, i: int, state, k: int, action: float) -> None:
        """After row ``i``'s ``k``-th control step: its count, the action as the
        environment gets it (float32) and the observation, for the next
        step's one-step predictions (:meth:`estimate`)."""
        state[i, S_STEP] = k + 1
        state[i, S_PREV_A] = np.float32(action)
        state[i, S_PREV_OBS:S_PLAN] = q.raw[i]

    def load_evidence(self, state, i: int) -> np.ndarray:
        """Row ``i``'s load estimate as ``LOAD_FEATURES`` numbers (the inputs of
        a plan-value policy that reads it): per load of :attr:`mass_grid` the
        smallest summed prediction error over this load's (1 at the best
        load, smaller for loads that explain the motion worse), then 1 if the
        estimate is :meth:`trusted`; all 0 before the first contact step."""
        out = np.zeros(LOAD_FEATURES)
        if self.estimated(state, i):
            err = state[i, S_ERR:S_ERR + LOAD_POINTS]
            tiny = 1e-12 * float(err.max()) + 1e-300      # a load that predicts exactly still reads 1
            out[:LOAD_POINTS] = (err.min() + tiny) / (err + tiny)
            out[LOAD_POINTS] = float(self.trusted(state, i))
        return out

    def _passive_actions(self, q) -> np.ndarray:
        """best-passive's action for every row of ``q`` (the command outside the
        planning window), after checking the observed hanger is the model's."""
        if q.n and int(q.nbodies[0]) != self.nbodies:
            raise ValueError(f"mpc: the observed hanger has {int(q.nbodies[0])} bodies, the model's parameter "
                             f"set {self.nbodies}")
        pl = self.plant
        return np.full(q.n, float(damper_actions(self.d_passive, pl.d_min, pl.d_max)))

    def predict_actions(self, q, state):
        a = self._passive_actions(q)
        for i in range(q.n):
            k = step_count(self, state, i, q.position[i])
            if k == 0:
                self.prepare_rows(q.speed[i])
            k0 = int(state[i, S_PLAN0])
            mass = loads = None
            if self.auto or self.loads_auto:                  # the estimate sees every step
                m, near = self.estimate_loads(q, i, state)
                mass = m if self.auto else None
                loads = near if self.loads_auto else None
            D = self.settings["delay"]
            if D and int(state[i, S_PEND0]) == k:              # the plan computed over the last D steps
                state[i, S_PLAN:S_PLAN + MAX_PLAN] = state[i, S_PEND:S_PEND + MAX_PLAN]
                state[i, S_PLAN0] = k0 = k
                state[i, S_PEND0] = -1.0
            due = k + D                                        # the step the plan started now takes over at
            kw = {"ahead": D} if D else {}                     # (D = 0: the calls as without the delay)
            if int(state[i, S_PEND0]) < 0 and (k0 < 0 or due - k0 >= self.settings["replan"]) \
                    and self.replans_at(q, i, **kw):
                if D:    # from the model's prediction at step k + D under the next D commands (the plan in force's)
                    kw["ahead"] = np.array([a[i] if k0 < 0 else state[i, S_PLAN + min(k + j - k0, MAX_PLAN - 1)]
                                            for j in range(D)], dtype=np.float32)
                since = due - k0
                tail = state[i, S_PLAN + since:] if 0 <= k0 and since < MAX_PLAN else None
                plan, _ = self.best_plan(q, i, k, tail, mass, loads, **kw)
                if not D:
                    self._store(state, i, S_PLAN, plan)
                    state[i, S_PLAN0] = k0 = k
                elif plan is not None:                  # (None: the entry ends within the D steps)
                    self._store(state, i, S_PEND, plan)
                    state[i, S_PEND0] = due
            if k0 >= 0:
                a[i] = state[i, S_PLAN + min(k - k0, MAX_PLAN - 1)]
            self.remember(q, i, state, k, a[i])
        self.stats["control_steps"] += q.n
        return a, state

    @staticmethod
    def _store(state, i: int, col: int, plan) -> None:
        """``plan`` into row ``i``'s plan columns from ``col`` (held at its last command)."""
        m = min(len(plan), MAX_PLAN)
        state[i, col:col + m] = plan[:m]
        state[i, col + m:col + MAX_PLAN] = plan[m - 1]

    # -- the planning window; labelling (imitation learning: training/imitate.py)
    def replans_at(self, q, i: int, ahead: int = 0) -> bool:
        """Whether row ``i`` of ``q`` lies in the window where this controller
        plans (from ``lead`` control steps before the mouth until the hinge),
        or will ``ahead`` control steps later at its speed; outside it the
        command is ``best-passive``'s, a replan would change nothing."""
        L, dt = self.plant.trumpet_length, self.core.control_dt
        x = q.position[i] + ahead * dt * q.speed[i] / L
        return bool(planning_window(x, q.speed[i], L, dt, self.settings["lead"]))

    def label(self, observation, steps) -> np.ndarray:
        """The expert's action (n,) at each observed state, a fresh replan:
        what :meth:`predict` applies when it replans from that state at
        control step ``steps[i]`` with no plan in force (an episode's first
        replan), so a label is a function of the state and the step alone
        (no plan carried over; the DAgger relabelling of training/imitate.py).
        Outside the planning window: ``best-passive``'s action, as predict.
        Not with ``mass=auto`` or ``loads=auto`` (the estimate is a function
        of the history)."""
        self._check_bound()
        if self.auto or self.loads_auto:
            raise ValueError("mpc: label needs a fixed model mass and check (mass=auto and loads=auto estimate "
                             "the load from the history)")
        q = self.view(np.asarray(observation, dtype=np.float32).reshape(-1, self.view.obs_dim))
        steps = np.broadcast_to(np.asarray(steps, dtype=np.int64), (q.n,))
        a = self._passive_actions(q)
        for i in range(q.n):
            if self.replans_at(q, i):
                plan, _ = self.best_plan(q, i, int(steps[i]), None)
                a[i] = plan[0]
        return a.astype(np.float32)
