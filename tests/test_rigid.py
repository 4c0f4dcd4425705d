"""Rigid contact (envs/physics/reference.py): kinematics, ledger, unilateral
force, and the compliant -> rigid limit (issue 2, items 1, 3 and 5)."""
from __future__ import annotations

import math

from pathlib import Path

import numpy as np
import pytest

from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.physics import reference as R
from terminal_entry.envs.physics.chain import locked_hanger
from terminal_entry.envs.physics.pack import initial_state, pack
from terminal_entry.envs.physics.params import load_scenario
from terminal_entry.envs.physics.run import SimulationError, simulate
from terminal_entry.envs.physics.step import advance, new_work

# ../shared/vectors beside the repository, else the copy in tests/vectors
VECTORS = Path(__file__).resolve().parents[2] / "shared" / "vectors"
if not (VECTORS / "README.md").is_file():
    VECTORS = Path(__file__).resolve().parent / "vectors"
# The tests pin their scenarios to the public test vectors (v1 is the MODEL.md
# example entry: articulated hanger, 400 kg, 3 m/s, convex polyline), so that a
# recalibration of configs/params does not change which contact situations
# they exercise; the current reference set is in the ledger set as well.
V1 = f"{VECTORS}/v1_articulated_400kg_3ms.yaml"
V2 = f"{VECTORS}/v2_rigid_250kg_5ms_spline_r006.yaml"
V3 = f"{VECTORS}/v3_double_500kg_2ms_asym.yaml"
REF = load_scenario(V1)


def rigid(src=None, **over):
    return load_scenario(src, {"contact.model": "rigid", **over})


# The ledger set: together impacts, persistent contact, separations (force and
# feature driven), both walls and the rail; polyline and spline, radius 0 and
# 0.06, symmetric and asymmetric, 1 / 2 / 3 bodies, e = 0 and e > 0.
LEDGER_SET = {
    "v1_3ms": lambda: rigid(V1),
    "v1_1ms": lambda: rigid(V1, speed=1.0),
    "v1_6ms": lambda: rigid(V1, speed=6.0),
    "v1_locked_hanger": lambda: rigid({**REF.to_dict(), "vehicle": locked_hanger(REF.data["vehicle"])}),
    "v2_spline_r006": lambda: rigid(V2),
    "v3_asymmetric_double": lambda: rigid(V3),
    "v1_restitution_05": lambda: rigid(V1, **{"contact.restitution": 0.5}),
    "v1_polyline_r001": lambda: rigid(V1, **{"vehicle.sheave.radius": 0.01}),
    "reference_set": lambda: rigid(),
}


@pytest.fixture(scope="module")
def runs():
    return {name: simulate(make()) for name, make in LEDGER_SET.items()}


# ---------------------------------------------------------------------------
# kinematics of the gap


def _accelerated(z, acc, accT):
    """dt -> the state z advanced by dt at constant accelerations (acc of the
    chain, accT of the trumpet): for finite differences of gap rates."""
    def at(dt):
        zz = z.copy()
        zz[Lo.S_PHI:Lo.S_PHI + 3] += dt * z[Lo.S_DPHI:Lo.S_DPHI + 3] + 0.5 * dt * dt * acc
        zz[Lo.S_DPHI:Lo.S_DPHI + 3] += dt * acc
        zz[Lo.S_PHIT] += dt * z[Lo.S_DPHIT] + 0.5 * dt * dt * accT
        zz[Lo.S_DPHIT] += dt * accT
        return zz
    return at


def _states(s, n=40, seed=0):
    """States along a rigid run (near and in contact) with random rates."""
    res = simulate(s)
    c = res.columns
    rng = np.random.default_rng(seed)
    near = np.nonzero(np.minimum(c["gap_left"], c["gap_right"]) < 0.02)[0]
    idx = rng.choice(near, size=min(n, len(near)), replace=False)
    out = []
    for k in idx:
        z = np.zeros(R.Z_SIZE)
        for i in range(3):
            z[Lo.S_PHI + i] = c[f"phi_{i + 1}"][k]
            z[Lo.S_DPHI + i] = c[f"dphi_{i + 1}"][k] + 0.3 * rng.normal()
        z[Lo.S_PHIT] = c["phi_T"][k]
        z[Lo.S_DPHIT] = c["dphi_T"][k] + 0.2 * rng.normal()
        out.append((c["t"][k], z))
    return out


KIN_CASES = [
    rigid(V1),                                       # polyline r = 0, trumpet + rail
    rigid(V2),                                       # spline r = 0.06: curvature
    rigid(V1, **{"vehicle.sheave.radius": 0.01}),    # polyline r > 0
    rigid(V3),                                       # asymmetric, 3 bodies
]


@pytest.mark.parametrize("case", range(len(KIN_CASES)))
def test_gap_acceleration_linear_part_is_contact_jacobian(case):
    s = KIN_CASES[case]
    p = pack(s)
    g = np.empty(R.G_SIZE)
    for t, z in _states(s, 20, seed=case):
        for side in range(2):
            R.contact_info(p, t, z, side, g)
            b = R.gap_acceleration(p, t, z, side, 0.0, 0.0)
            a1 = R.gap_acceleration(p, t, z, side, 1.0, 0.0) - b
            aT = R.gap_acceleration(p, t, z, side, 0.0, 1.0) - b
            both = R.gap_acceleration(p, t, z, side, 2.0, -3.0) - b
            scale = abs(g[R.G_J1]) + abs(g[R.G_JT]) + 1e-12
            assert abs(a1 - g[R.G_J1]) <= 1e-12 * scale
            assert abs(aT - g[R.G_JT]) <= 1e-12 * scale
            assert abs(both - (2.0 * a1 - 3.0 * aT)) <= 1e-11 * scale


@pytest.mark.parametrize("case", range(len(KIN_CASES)))
def test_gap_acceleration_matches_finite_difference_of_gap_rate(case):
    """gddot (linear part + velocity part incl. kappa_eff) against a central
    difference of gdot along a motion with random accelerations."""
    s = KIN_CASES[case]
    p = pack(s)
    rng = np.random.default_rng(10 + case)
    h = 1e-6
    g = np.empty(R.G_SIZE)
    checked = 0
    features = set()
    for t, z in _states(s, 40, seed=case):
        acc = rng.normal(size=3)
        accT = rng.normal()
        at = _accelerated(z, acc, accT)

        for side in range(2):
            sigs = []
            for dt in (-h, 0.0, h):
                R.contact_info(p, t + dt, at(dt), side, g)
                sigs.append(g[R.G_SIG])
            if len(set(sigs)) > 1 or g[R.G_DIST] < 1e-4:   # a feature change inside the stencil
                continue
            fd = (R.gap_rate(p, t + h, at(h), side)[1] - R.gap_rate(p, t - h, at(-h), side)[1]) / (2 * h)
            an = R.gap_acceleration(p, t, z, side, acc[0], accT)
            assert abs(fd - an) <= 1e-5 * (1.0 + abs(an)), (t, side, fd, an, g[R.G_FEAT])
            checked += 1
            features.add((int(g[R.G_RAIL]), int(g[R.G_FEAT])))
    assert checked >= 20


def _state_at(s, xi, eta, phiT, rng):
    """A state whose sheave centre sits at (xi, eta) of the trumpet frame
    (rotated by phiT), with random rates."""
    a = s.data["vehicle"]["sheave"]["distance"]
    X = -xi * math.cos(phiT) + eta * math.sin(phiT)
    Y = xi * math.sin(phiT) + eta * math.cos(phiT)
    z = np.zeros(R.Z_SIZE)
    z[Lo.S_PHI] = math.asin(Y / a)
    z[Lo.S_DPHI:Lo.S_DPHI + s.nbodies] = 0.3 * rng.normal(size=s.nbodies)
    z[Lo.S_PHI + 1:Lo.S_PHI + s.nbodies] = 0.1 * rng.normal(size=s.nbodies - 1)
    z[Lo.S_PHIT] = phiT
    z[Lo.S_DPHIT] = 0.2 * rng.normal()
    return (X - s.x_start) / s.data["speed"], z


def test_gap_acceleration_point_features_finite_difference():
    """kappa_eff = 1/D where the sheave rolls around a point: a polyline
    station (r > 0), the mouth lip, the far end of the rail."""
    from terminal_entry.envs.physics.profile import F_LIP, F_RAIL_END, F_VERTEX
    s = rigid(V1, **{"vehicle.sheave.radius": 0.01})
    p = pack(s)
    rng = np.random.default_rng(3)
    st = s.data["trumpet"]["profile"]["stations"]
    w = s.data["trumpet"]["profile"]["half_width"]
    rail = s.data["trumpet"]["rail_length"]
    g = np.empty(R.G_SIZE)
    h = 1e-6
    def below_vertex(j, D, sign):
        # on the bisector of the two segment normals at station j, D inside
        b0 = (w[j] - w[j - 1]) / (st[j] - st[j - 1])
        b1 = (w[j + 1] - w[j]) / (st[j + 1] - st[j])
        n = np.array([b0, -1.0]) / math.hypot(b0, 1.0) + np.array([b1, -1.0]) / math.hypot(b1, 1.0)
        n /= np.linalg.norm(n)
        return st[j] + D * n[0], sign * (w[j] + D * n[1])

    slope = np.diff(w) / np.diff(st)
    convex = [j for j in range(1, len(st) - 1) if slope[j] > slope[j - 1] + 1e-3]
    assert convex
    vertices = [(below_vertex(j, D, sg), F_VERTEX) for j in convex for D, sg in ((0.008, 1.0), (0.009, -1.0))]
    for target, feature in vertices + [
                            ((st[-1] + 0.006, w[-1] - 0.004), F_LIP), (None, F_RAIL_END)]:
        for _ in range(5):
            phiT = 0.01 * rng.normal()
            if target is None:   # beyond the rail end, world frame
                t, z = _state_at(s, -(rail + 0.006), w[0] - 0.004, 0.0, rng)
                z[Lo.S_PHIT] = phiT
            else:
                t, z = _state_at(s, target[0], target[1], phiT, rng)
            side = 0 if (target is None or target[1] > 0) else 1
            R.contact_info(p, t, z, side, g)
            assert int(g[R.G_FEAT]) == feature, (target, g[R.G_FEAT])
            acc = rng.normal(size=3)
            accT = rng.normal()
            at = _accelerated(z, acc, accT)
            fd = (R.gap_rate(p, t + h, at(h), side)[1] - R.gap_rate(p, t - h, at(-h), side)[1]) / (2 * h)
            an = R.gap_acceleration(p, t, z, side, acc[0], accT)
            assert abs(fd - an) <= 1e-5 * (1.0 + abs(an)), (feature, fd, an)


def test_lcp_small_two_simultaneous_closings():
    G = np.array([[2.0, 0.5], [0.5, 1.0]])
    for q in ([-1.0, -2.0], [-1.0, 3.0], [1.0, 1.0], [-0.1, 0.05], [3.0, -1.0]):
        q = np.array(q)
        x = R.lcp_small(G, q)
        w = G @ x + q
        assert np.all(x >= 0) and np.all(w >= -1e-12) and abs(x @ w) <= 1e-12
    assert R.lcp_small(np.array([[4.0]]), np.array([-2.0]))[0] == pytest.approx(0.5)


# ---------------------------------------------------------------------------
# ledger, unilateral force, events


def test_ledger_set_covers_the_contact_situations(runs):
    kinds, sides, rail_impacts, trumpet_impacts = set(), set(), 0, 0
    for res in runs.values():
        for e in res.events:
            kinds.add((e["kind"], e.get("cause")))
            sides.add(e["side"])
        rail_impacts += sum(1 for i in res.impacts if i[3])
        trumpet_impacts += sum(1 for i in res.impacts if not i[3])
    assert ("separation", "force") in kinds and ("separation", "feature") in kinds
    assert ("contact", None) in kinds
    assert sides == {0, 1}
    assert rail_impacts > 0 and trumpet_impacts > 0
    assert any(e["kind"] == "impact" and e["restitution"] > 0 for e in runs["v1_restitution_05"].events)


@pytest.mark.parametrize("name", list(LEDGER_SET))
def test_energy_balance_rigid(runs, name):
    res = runs[name]
    c = res.columns
    e0 = c["E_vehicle"][0]
    assert np.all(np.isfinite(np.column_stack([c[k] for k in c])))
    assert np.max(np.abs(c["balance_residual"])) <= 1e-6 * e0
    assert np.all(c["E_contact"] == 0.0)
    assert np.all(np.diff(c["W_contact"]) >= -1e-12) and np.all(np.diff(c["W_damper"]) >= -1e-9)
    # the impact loss booked per impact: 0.5 (1 - e^2) m_eff gdot-^2
    for e in res.events:
        if e["kind"] == "impact":
            assert e["impulse"] == pytest.approx(-(1 + e["restitution"]) * e["m_eff"] * e["gdot"], rel=1e-9)


@pytest.mark.parametrize("name", list(LEDGER_SET))
def test_constraint_force_never_tensile_and_separations(runs, name):
    res = runs[name]
    c = res.columns
    peak = res.summary["peak_contact_force"]
    assert peak > 0
    # over rows and over every integration step
    assert min(c["F_N_left"].min(), c["F_N_right"].min(), res.summary["min_side_force"]) >= -1e-9 * peak
    for e in res.events:
        if e["kind"] != "separation":
            continue
        if e["cause"] == "force":
            # the force ran down to 0, it did not jump from a positive value
            assert abs(e["F_before"]) <= 1e-6 * peak, e
        else:
            # a step in the force only where the touching feature changed
            assert e["feature_changed"], e


def test_force_steps_at_polyline_stations_not_on_spline():
    """Radius 0 on the polyline: the normal jumps at a station, the sheave
    leaves the wall there (a force step to 0); the spline's contact ends with
    the force running down to 0."""
    poly = simulate(rigid(V1, speed=6.0))
    L = poly.scenario.length
    stations = poly.scenario.data["trumpet"]["profile"]["stations"]
    steps = [e for e in poly.events if e["kind"] == "separation" and e["cause"] == "feature"
             and e["F_before"] > 0.05 * poly.summary["peak_contact_force"]]
    # where the sheave left: the station itself (trumpet frame)
    xi = [e["q"][0] for e in steps if not e["rail"]]
    assert any(min(abs(x - st) for st in stations[1:-1]) < 1e-6 for x in xi), (xi, L)
    spl = simulate(rigid(V2))
    trumpet_seps = [e for e in spl.events if e["kind"] == "separation"]
    assert trumpet_seps and all(e["cause"] == "force" for e in trumpet_seps)


def test_mouth_outside_channel_raises():
    s = rigid(V1, **{"swing.angles": [0.6, 0.6], "swing.rates": [0.0, 0.0]})
    with pytest.raises(SimulationError, match="mouth"):
        simulate(s)


def test_nonfinite_state_raises_with_time_and_state(monkeypatch):
    orig = R._Run.rhs

    def bad(self, t, z):
        dz = orig(self, t, z)
        return dz * np.nan if t > 0.7 else dz
    monkeypatch.setattr(R._Run, "rhs", bad)
    with pytest.raises(SimulationError, match=r"non-finite.*t = 0\.\d+.*phi_1 ="):
        simulate(rigid(V1))


def test_summary_counts_impact_impulses(runs):
    res = runs["v1_3ms"]
    c = res.columns
    trumpet_impacts = sum(i[2] for i in res.impacts if not i[3])
    assert res.summary["impulse"] > trumpet_impacts > 0
    # cumulative impulse column = integral of F_N dt + impact impulses
    assert c["impulse"][-1] == pytest.approx(res.summary["impulse"] + res.summary["rail_impulse"], rel=1e-6)


# ---------------------------------------------------------------------------
# compliant -> rigid (MODEL.md section 10)


def _compliant_track(s, times):
    """Compliant run sampled at ``times``: (phi_1, phi_T, cumulative impulse on
    the sheave, trumpet and rail), the impulse integrated over every step."""
    p = pack(s)
    y = initial_state(s)
    h = s.data["numerics"]["dt"]
    work, stats, last = new_work(), np.zeros(Lo.R_SIZE), np.zeros(Lo.S_SIZE + 1)
    d, t = p[Lo.P_D], 0.0
    out = np.empty((len(times), 3))
    for k, tr in enumerate(times):
        if tr > t:
            status, t, _ = advance(p, t, y, d, d, 0.0, tr, h, stats, work, last)
            assert status == Lo.OK
        out[k] = y[Lo.S_PHI], y[Lo.S_PHIT], stats[Lo.R_IMPULSE] + stats[Lo.R_RAIL_IMPULSE]
    return out


def _max_effective_mass(res):
    """Largest effective mass at the sheave over the run's contacts (impacts and
    persistent contact, trumpet and rail), from the model's M and J."""
    p = pack(res.scenario)
    c = res.columns
    g = np.empty(R.G_SIZE)
    m = [e["m_eff"] for e in res.events if e["kind"] == "impact"]
    for k in np.nonzero(c["F_N"] > 0)[0]:
        z = np.zeros(R.Z_SIZE)
        for i in range(3):
            z[Lo.S_PHI + i] = c[f"phi_{i + 1}"][k]
        z[Lo.S_PHIT] = c["phi_T"][k]
        for side in range(2):
            if c[("F_N_left", "F_N_right")[side]][k] > 0:
                R.contact_info(p, c["t"][k], z, side, g)
                m.append(g[R.G_MEFF])
    return max(m)


def test_compliant_converges_to_rigid():
    """v1 entry (impact on the trumpet, persistent contact, force step at the
    hinge, impact on and persistent contact with the rail), rigid with e = 0
    against compliant with k = 1e9 N/m and c = 2 * 2 sqrt(k m_max).

    Twice critical: at exactly critical damping for m_max (the rail, where the
    impact-level effective mass is ~14 t) the compliant sheave still leaves
    the rail for ~20 ms after the impact, since the hanger's second body
    loads the contact on the contact's own time scale (a chain, not one
    mass); at 2x it does not, and the windowed forces agree within 3 %."""
    rig = simulate(rigid(V1))
    assert rig.impacts and any(i[3] for i in rig.impacts) and any(not i[3] for i in rig.impacts)
    m_max = _max_effective_mass(rig)
    assert m_max > 1e4          # the rail: the vehicle's effective mass at the sheave
    k = 1e9
    c = 2.0 * 2.0 * math.sqrt(k * m_max)
    # a step the compliant integrator accepts for this damping (params checks it)
    s = rig.scenario.replace({"contact.model": "compliant", "contact.stiffness": k,
                              "contact.damping": c, "numerics.dt": 1.8e-6})
    col = rig.columns
    T = col["t"]
    comp = _compliant_track(s, T)
    # trajectories
    for j, name in ((0, "phi_1"), (1, "phi_T")):
        err = np.max(np.abs(comp[:, j] - col[name])) / np.max(np.abs(col[name]))
        assert err < 0.05, (name, err)
    # impulse summed over each impact window
    I_r = col["impulse"]
    I_c = comp[:, 2]
    for t_i, side, P, rail in rig.impacts:
        i0, i1 = np.searchsorted(T, t_i - 0.005), np.searchsorted(T, t_i + 0.03)
        dr, dc = I_r[i1] - I_r[i0], I_c[i1] - I_c[i0]
        assert abs(dc - dr) <= 0.05 * dr, (t_i, dr, dc)
    # windowed mean force in persistent contact (trumpet, then rail), from
    # 40 ms after the contact starts (the compliant transient) to its end
    contact = [e for e in rig.events if e["kind"] == "contact"]
    ends = [e["t"] for e in rig.events if e["kind"] == "separation"] + [T[-1]]
    n_windows = 0
    for e in contact:
        a, b = e["t"] + 0.04, min(x for x in ends if x > e["t"]) - 0.005
        n = int((b - a) // 0.02)
        for w0 in np.linspace(a, b, n + 1)[:-1] if n > 0 else []:
            i0, i1 = np.searchsorted(T, w0), np.searchsorted(T, w0 + (b - a) / n)
            fr = (I_r[i1] - I_r[i0]) / (T[i1] - T[i0])
            fc = (I_c[i1] - I_c[i0]) / (T[i1] - T[i0])
            assert abs(fc - fr) <= 0.05 * fr, (w0, fr, fc)
            n_windows += 1
    assert n_windows >= 5
