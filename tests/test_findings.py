"""The source study's findings as assertions on simulated numbers (issue 2,
item 6), the calibration of the `reference` set (the damper range matters),
and the parameter sets.

All entries use the study convention of training/study.py: the same carrier
swing (0.2 rad, lowest mode) with phase PHASE_AT_MOUTH = 2 pi/3 when the sheave
reaches the mouth. The study had no rail, so forces, impulses and contact
times are the trumpet's (``*_trumpet`` summary keys, ``F_N - F_N_rail``).
Every finding is asserted with a margin (MARGIN) and, in compliant mode, also
at the neighbouring phases PHASE_AT_MOUTH +- 0.25 rad.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from terminal_entry.envs.physics.chain import linear_modes
from terminal_entry.envs.physics.params import PARAMETER_SETS, load_scenario
from terminal_entry.envs.physics.run import simulate
from terminal_entry.training.study import PHASE_AT_MOUTH, STUDY_ENTRIES, study_scenario

MARGIN = 1.2          # each ratio-type finding holds by at least 20 %
ENTRIES = ("reference", "speed_6", "speed_1", "carrier_100", "carrier_700", "rigid")


def _rigid_available() -> bool:
    try:
        from terminal_entry.envs.physics.reference import simulate_rigid  # noqa: F401
    except Exception:
        return False
    return True


MODELS = ["compliant"] + (["rigid"] if _rigid_available() else [])


# --------------------------------------------------------------------------
# measures

def trumpet_force(r) -> np.ndarray:
    c = r.columns
    return c["F_N"] - c["F_N_rail"]


def contact_phases(r):
    """(start, stop) row slices where the trumpet carries a force."""
    on = trumpet_force(r) > 0.0
    out, i, n = [], 0, len(on)
    while i < n:
        if on[i]:
            j = i
            while j < n and on[j]:
                j += 1
            out.append((i, j))
            i = j
        else:
            i += 1
    return out


def effective_contact_duration(r) -> float:
    """Impulse / peak force of the trumpet contact: the length of the
    rectangular pulse with the same impulse and peak (an abrupt, hard contact
    is short, a soft sustained one long)."""
    s = r.summary
    return s["impulse"] / s["peak_contact_force_trumpet"]


def energy_given_back(r) -> float:
    """Largest rise of E_vehicle inside one trumpet contact phase, from its
    minimum in that phase, while the trumpet's stored energy falls, as a
    fraction of E_vehicle at the start of the phase (0 if none)."""
    c = r.columns
    E, ET = c["E_vehicle"], c["E_trumpet"]
    best = 0.0
    for i, j in contact_phases(r):
        seg = E[i:j]
        k = int(np.argmin(seg))
        m = k + int(np.argmax(seg[k:]))
        if m > k and ET[i + m] < ET[i + k]:
            best = max(best, (seg[m] - seg[k]) / max(E[i], 1e-12))
    return best


def station_jumps(r, window=0.005):
    """Per interior profile station: the largest change of the trumpet force
    over one output interval within +-window s of the sheave passing it."""
    c = r.columns
    F, t, x = trumpet_force(r), c["t"], c["x"]
    out = []
    for xs in r.scenario["trumpet"]["profile"]["stations"][1:-1]:
        ts = float(np.interp(-xs, x, t))
        idx = np.nonzero((t >= ts - window) & (t <= ts + window))[0]
        seg = F[idx[0]:idx[-1] + 1]
        out.append((xs, float(seg.min()), float(np.abs(np.diff(seg)).max())))
    return out


def run_entries(contact, phase_at_mouth=PHASE_AT_MOUTH):
    return {n: simulate(study_scenario(n, contact, phase_at_mouth=phase_at_mouth)) for n in ENTRIES}


def findings(runs) -> dict:
    """Each finding as a ratio that exceeds 1 when it holds."""
    F = {n: runs[n].summary["peak_contact_force_trumpet"] for n in ENTRIES}
    W = {n: runs[n].summary["damper_work"] for n in ENTRIES}
    return {
        "peak force 1 m/s < 3 m/s": F["reference"] / F["speed_1"],
        "peak force 3 m/s < 6 m/s": F["speed_6"] / F["reference"],
        "peak force 100 kg < 400 kg": F["reference"] / F["carrier_100"],
        "peak force 400 kg < 700 kg": F["carrier_700"] / F["reference"],
        "peak force articulated < rigid": F["rigid"] / F["reference"],
        "contact articulated longer than rigid": (effective_contact_duration(runs["reference"])
                                                  / effective_contact_duration(runs["rigid"])),
        "damper work 1 m/s < 1/4 of 6 m/s": 0.25 * W["speed_6"] / W["speed_1"],
    }


# --------------------------------------------------------------------------

@pytest.fixture(scope="module", params=MODELS)
def study_runs(request):
    return request.param, run_entries(request.param)


def test_study_entries_cover_the_study():
    assert set(ENTRIES) | {"articulated"} == set(STUDY_ENTRIES)
    s = study_scenario("reference", "compliant")
    # the convention: lowest-mode phase PHASE_AT_MOUTH at t = approach / speed
    w1 = linear_modes(s["vehicle"])[0][0]
    assert s["swing"]["amplitude"] == 0.2
    assert math.isclose(s["swing"]["phase"] + w1 * s["approach"] / s["speed"], PHASE_AT_MOUTH)


def test_every_entry_touches_the_trumpet(study_runs):
    _, runs = study_runs
    for n, r in runs.items():
        assert r.summary["peak_contact_force_trumpet"] > 0.0, n


def test_peak_force_rises_with_speed(study_runs):
    _, runs = study_runs
    f = findings(runs)
    assert f["peak force 1 m/s < 3 m/s"] > MARGIN
    assert f["peak force 3 m/s < 6 m/s"] > MARGIN


def test_peak_force_rises_with_carrier_mass(study_runs):
    _, runs = study_runs
    f = findings(runs)
    assert f["peak force 100 kg < 400 kg"] > MARGIN
    assert f["peak force 400 kg < 700 kg"] > MARGIN


def test_articulated_hanger_lower_force_longer_contact(study_runs):
    _, runs = study_runs
    f = findings(runs)
    assert f["peak force articulated < rigid"] > MARGIN
    assert f["contact articulated longer than rigid"] > MARGIN


def test_damper_does_little_work_at_low_speed(study_runs):
    _, runs = study_runs
    assert findings(runs)["damper work 1 m/s < 1/4 of 6 m/s"] > MARGIN


def test_trumpet_gives_energy_back_at_low_speed(study_runs):
    _, runs = study_runs
    # the vehicle's energy rises again by >= 10 % during a contact at 1 m/s,
    # while the trumpet's spring releases energy
    assert energy_given_back(runs["speed_1"]) > 0.10


def test_the_verdicts_of_the_study_table(study_runs):
    """docs/model.md section 6's verdicts that are not calibration targets, on
    the rigid rod (benchmarks/study_findings.py prints the table): F9 and F10's
    g loads hold as predictions; F3b, F5's and F6's contact lengths and F7 are
    contradicted. Each assertion is the verdict's direction with a margin."""
    _, runs = study_runs
    s = {n: r.summary for n, r in runs.items()}
    F = {n: s[n]["peak_contact_force_trumpet"] for n in ENTRIES}
    eff = {n: effective_contact_duration(runs[n]) for n in ENTRIES}
    out_1 = s["speed_1"]["energy_transferred"] / float(runs["speed_1"].columns["E_vehicle"][0])
    # F9, F10: the rigid hanger deflects the trumpet more and loads the carrier harder
    assert s["rigid"]["max_trumpet_angle"] > 1.5 * s["reference"]["max_trumpet_angle"]
    assert s["rigid"]["max_lateral_acceleration_g"] > 3.0 * s["reference"]["max_lateral_acceleration_g"]
    # F3b contradicted: at 1 m/s the longest contact of the six, most of the swing's energy taken out
    assert s["speed_1"]["contact_time"] == max(s[n]["contact_time"] for n in ENTRIES)
    assert out_1 > 0.5
    # F5, F6 contradicted: the 100 kg contact is longer, the 700 kg one shorter than the reference's
    assert eff["carrier_100"] > 1.05 * eff["reference"] and eff["carrier_700"] < 0.9 * eff["reference"]
    # F7 contradicted: 700 kg at 3 m/s is far below 400 kg at 6 m/s, not similar
    assert F["carrier_700"] < 0.5 * F["speed_6"]


@pytest.mark.parametrize("delta", [-0.25, 0.25])
def test_findings_hold_at_neighbouring_phases(delta):
    runs = run_entries("compliant", PHASE_AT_MOUTH + delta)
    for name, ratio in findings(runs).items():
        assert ratio > 1.1, (name, ratio)
    assert energy_given_back(runs["speed_1"]) > 0.05


def test_polyline_force_steps_at_stations_spline_smooth():
    """Point sheave: the polyline's normal turns abruptly at a station, the
    force steps; the spline through the same points does not. Reference entry,
    station xi = 1.08 m (the one passed in contact)."""
    res = {}
    for shape in ("polyline", "spline"):
        r = simulate(study_scenario("reference", "compliant", {"trumpet.profile.shape": shape}))
        res[shape] = {xs: (fmin, jump) for xs, fmin, jump in station_jumps(r)}
    xs = 1.08
    f_poly, j_poly = res["polyline"][xs]
    f_spl, j_spl = res["spline"][xs]
    assert f_poly > 1000.0 and f_spl > 1000.0          # in contact there, both
    assert j_poly > 4.0 * j_spl, (j_poly, j_spl)
    assert j_poly > 0.02 * f_poly                        # a visible step, > 2 % of the force


def test_damper_range_changes_the_objective_by_20_percent():
    """Calibration: over [damper.min, damper.max] the energy taken out of the
    vehicle and the peak contact force change by >= 20 % between the best and
    the worst coefficient (reference entry, passive damper)."""
    s = study_scenario("reference", "compliant")
    dmp = s["trumpet"]["damper"]
    e_out, peak = [], []
    for d in np.geomspace(dmp["min"], dmp["max"], 9):
        sm = simulate(s, {"trumpet.damper.coefficient": float(d)}).summary
        e_out.append(sm["energy_transferred"])
        peak.append(sm["peak_contact_force"])
    e0 = simulate(s).columns["E_vehicle"][0]
    assert (max(e_out) - min(e_out)) / e0 >= 0.20
    assert (max(peak) - min(peak)) / max(peak) >= 0.20


@pytest.mark.parametrize("name", PARAMETER_SETS)
def test_parameter_set_period_and_entry(name):
    s = load_scenario(name)
    omega = linear_modes(s["vehicle"])[0]
    assert 3.5 <= 2.0 * math.pi / omega[0] <= 4.5
    # enters at a 0.2 rad swing in any phase, up to 6 m/s, without the sheave
    # reaching the mouth outside the channel
    for speed in (s["speed"], 6.0):
        for phase in np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False):
            r = simulate(s, {"speed": speed, "swing.amplitude": 0.2, "swing.phase": float(phase)})
            assert all(np.all(np.isfinite(v)) for k, v in r.columns.items()
                       if k not in ("phi_2", "dphi_2", "phi_3", "dphi_3"))
            # a sanity bound only; the ledger's 1e-3 target is tested with the core
            assert r.summary["max_balance_residual"] <= 1e-2 * max(r.columns["E_vehicle"][0], 1.0)
