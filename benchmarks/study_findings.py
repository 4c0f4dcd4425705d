"""The source study's findings, finding by finding, on the re-run entries
(training/study.py: 0.2 rad lowest-mode swing, phase 2 pi/3 at the mouth,
carrier variants with the reference radius of gyration).

Four models: the rigid contact (the study's method), the compliant tyre,
and the compliant tyre with the rope's lateral give (T = 200 kN, with the
grip at the mouth a tower 30 m behind it and the station's first rope sheave
4.74 m ahead, 0.5 m past the rail's end; 5 % damping), k held at its mouth
value and k following the grip. Forces,
impulses and contact times are the trumpet's (the study had no rail).
Prints the measures of each finding as a Markdown table (docs/model.md,
section 6 quotes it).

    python benchmarks/study_findings.py
"""
from __future__ import annotations

import sys


from terminal_entry.envs.physics.run import simulate
from terminal_entry.training.study import phase_at_start, study_scenario

ENTRIES = ("reference", "speed_6", "speed_1", "carrier_100", "carrier_700", "rigid")
ROPE = {"rope.model": "compliant", "rope.tension": 2.0e5, "rope.support_before": 30.0,
        "rope.support_after": 4.74, "rope.damping_ratio": 0.05}
MODELS = {"rigid contact": ("rigid", None), "compliant": ("compliant", None),
          "compliant + rope (k at mouth)": ("compliant", {**ROPE, "rope.stiffness_at": "mouth"}),
          "compliant + rope (k follows grip)": ("compliant", {**ROPE, "rope.stiffness_at": "grip"})}


def scenario(name, contact, rope):
    s = study_scenario(name, contact)
    if rope:
        s = s.replace(rope)
        s = s.replace({"swing.phase": phase_at_start(s)})   # the coupled mode's phase at the mouth
    return s


def phase_peaks(r):
    """Peak trumpet force of each contact phase, in time order."""
    F = r.columns["F_N"] - r.columns["F_N_rail"]
    on = F > 0.0
    peaks, i = [], 0
    while i < len(on):
        if on[i]:
            j = i
            while j < len(on) and on[j]:
                j += 1
            peaks.append(float(F[i:j].max()))
            i = j
        else:
            i += 1
    return peaks


def measures(runs) -> dict:
    s = {n: r.summary for n, r in runs.items()}
    F = {n: s[n]["peak_contact_force_trumpet"] for n in ENTRIES}
    eff = {n: s[n]["impulse"] / F[n] for n in ENTRIES}
    ct = {n: s[n]["contact_time"] for n in ENTRIES}
    e0 = {n: float(runs[n].columns["E_vehicle"][0]) for n in ENTRIES}
    out = {n: s[n]["energy_transferred"] / e0[n] for n in ENTRIES}
    p1 = phase_peaks(runs["speed_1"])
    return {
        "F1 peak F 1 : 3 : 6 m/s [kN]": f"{F['speed_1'] / 1e3:.1f} : {F['reference'] / 1e3:.1f} : {F['speed_6'] / 1e3:.1f}",
        "F2 damper work 1 m/s / 6 m/s": f"{s['speed_1']['damper_work'] / s['speed_6']['damper_work']:.2f}",
        "F3 1 m/s contact: raw [s] (rank of 6), effective [s] (rank)":
            f"{ct['speed_1']:.2f} ({sorted(ct.values(), reverse=True).index(ct['speed_1']) + 1}), "
            f"{eff['speed_1']:.2f} ({sorted(eff.values(), reverse=True).index(eff['speed_1']) + 1})",
        "F3 energy out at 1 m/s / E_vehicle(0)": f"{out['speed_1']:+.0%}",
        "F4 1 m/s trumpet contacts, peak of each [kN]": ", ".join(f"{p / 1e3:.1f}" for p in p1),
        "F5 100 kg: F / reference, effective contact / reference":
            f"{F['carrier_100'] / F['reference']:.2f}, {eff['carrier_100'] / eff['reference']:.2f}",
        "F6 700 kg: F / reference, effective contact / reference":
            f"{F['carrier_700'] / F['reference']:.2f}, {eff['carrier_700'] / eff['reference']:.2f}",
        "F7 F(700 kg, 3 m/s) / F(400 kg, 6 m/s)": f"{F['carrier_700'] / F['speed_6']:.2f}",
        "F8 rigid / articulated: F, effective contact, raw contact":
            f"{F['rigid'] / F['reference']:.2f}, {eff['rigid'] / eff['reference']:.2f}, {ct['rigid'] / ct['reference']:.2f}",
        "F9 max abs(phi_T) rigid / articulated":
            f"{s['rigid']['max_trumpet_angle'] / s['reference']['max_trumpet_angle']:.2f}",
        "F10 rigid / articulated: max abs(a_y) [g], energy out / E0":
            f"{s['rigid']['max_lateral_acceleration_g']:.2f} / {s['reference']['max_lateral_acceleration_g']:.2f}, "
            f"{out['rigid']:+.0%} / {out['reference']:+.0%}",
    }


def main() -> int:
    cols = {}
    for label, (contact, rope) in MODELS.items():
        runs = {n: simulate(scenario(n, contact, rope)) for n in ENTRIES}
        cols[label] = measures(runs)
    keys = list(next(iter(cols.values())))
    print("| measure | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    for k in keys:
        print(f"| {k} | " + " | ".join(cols[c][k] for c in cols) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
