"""A DAgger run's figures for docs/training.md (training/imitate.py).

    python benchmarks/imitate_pilot.py runs/imitate/pilot [--cost-entries 3] \
        [--refit action=discrete:6 --refit passive_weight=1.0 ...]

Prints, from the run folder: per iteration the validation return and the
paired differences to best-passive and to the expert (95 % bootstrap,
training/stats.py) and the share of the expert's gain; the wall time per
control step of the best policy (the project's SB3Agent on one observation,
and its bare forward pass) against the expert's (mpc on the first
``--cost-entries`` validation entries, in this process); and for each
``--refit KEY=VALUE[;KEY=VALUE]`` a policy fitted with those settings on the
run's own aggregated data set and scored on the same validation entries (an
offline comparison of fit choices on one data set: it does not re-run
DAgger, so its policy's states were not relabelled)."""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml


def _value(text):
    return yaml.safe_load(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--cost-entries", type=int, default=3)
    ap.add_argument("--refit", action="append", default=[], metavar="KEY=VALUE[;KEY=VALUE]")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    import torch as th
    from terminal_entry.agents import make_agent
    from terminal_entry.agents.policy import load_sb3_agent
    from terminal_entry.training import imitate as I
    from terminal_entry.training.evaluate import (Evaluator, column, make_env, make_vector_env, read_episodes_csv,
                                                  rollout_batch)
    th.set_num_threads(1)
    run = Path(a.run)
    cfg = yaml.safe_load((run / "config.yml").read_text())["TerminalEntry-v0"]
    rows = json.loads((run / "iterations.json").read_text())
    status = json.loads((run / "status.json").read_text())
    bp = read_episodes_csv(run / "validation" / "best-passive.csv")
    ex = read_episodes_csv(run / "validation" / "expert.csv")
    n = len(bp)
    print(f"run {run}: {len(rows)} iterations, {rows[-1]['samples']} samples, wall {status['wall_time_s']:.0f} s; "
          f"validation: first {n} of {cfg['validation_suite']}")
    print(f"  best-passive {column(bp, 'return').mean():.4f}, expert ({cfg['expert']}) {column(ex, 'return').mean():.4f}"
          f", expert - best-passive {I._paired(column(ex, 'return'), column(bp, 'return'))}")
    for r in rows:
        v = r.get("validation") or {}
        print(f"  iteration {r['iteration']}: {r['samples']} samples, loss {r['loss_start']:.4f} -> {r['loss_end']:.4f}, "
              f"validation {r.get('val_mean_return', float('nan')):.4f}; vs best-passive "
              f"{r['val_vs_best_passive']:+.4f} [{r['val_vs_best_passive_low']:+.4f}, {r['val_vs_best_passive_high']:+.4f}]"
              f"; vs expert {r['val_vs_expert']:+.4f} [{r['val_vs_expert_low']:+.4f}, {r['val_vs_expert_high']:+.4f}]; "
              f"expert's gain captured {r['val_expert_gain_captured']}; p95 peak {v.get('p95_peak_contact_force', 0) / 1e3:.1f} kN"
              f"; wall {r['wall_s']:.0f} s (labels {r['label_s']:.0f} s of CPU)")
    print(f"  p95 peak: best-passive {np.percentile(column(bp, 'peak_contact_force'), 95) / 1e3:.1f} kN, expert "
          f"{np.percentile(column(ex, 'peak_contact_force'), 95) / 1e3:.1f} kN")

    # -- cost per control step
    best = run / "best" / "model.zip"
    step_s = I.per_step_seconds(best)
    agent = load_sb3_agent(best, make_env())
    x = th.as_tensor(agent.normalize(np.zeros((1, 16), np.float32)))
    pol = agent.model.policy
    with th.no_grad():
        for _ in range(50):
            I._head(pol, x)
        t0 = time.perf_counter()
        for _ in range(2000):
            I._head(pol, x)
        fwd = (time.perf_counter() - t0) / 2000
    # the same network in NumPy (SB3's MlpPolicy: Linear + Tanh layers, then the head): what a
    # terminal's controller would run, without torch's per-call overhead
    layers = [(m.weight.detach().numpy().astype(np.float64), m.bias.detach().numpy().astype(np.float64))
              for m in pol.mlp_extractor.policy_net if isinstance(m, th.nn.Linear)]
    head = (pol.action_net.weight.detach().numpy().astype(np.float64), pol.action_net.bias.detach().numpy())
    xn = np.asarray(x.numpy()[0], dtype=np.float64)

    def forward(v):
        for w, b in layers:
            v = np.tanh(w @ v + b)
        return head[0] @ v + head[1]
    with th.no_grad():
        assert np.allclose(forward(xn), I._head(pol, x).numpy()[0], atol=1e-5)
    t0 = time.perf_counter()
    for _ in range(5000):
        forward(xn)
    fwd_np = (time.perf_counter() - t0) / 5000
    from terminal_entry.training.evaluate import suite_entries
    entries = suite_entries(cfg["validation_suite"], a.cost_entries)
    venv = make_vector_env(1)
    mpc = make_agent(cfg["expert"], venv)
    steps, wall = 0, 0.0
    for i, e in enumerate(entries):
        t0 = time.perf_counter()
        r = rollout_batch(mpc, venv, [i], [e], [i])
        wall += time.perf_counter() - t0
        steps += r[0]["episode_length"]
    print(f"  cost per control step: policy {1e6 * step_s:.0f} us (SB3Agent.predict, one observation; forward pass "
          f"{1e6 * fwd:.0f} us in torch, {1e6 * fwd_np:.1f} us in NumPy); expert {1e3 * wall / steps:.1f} ms ({steps} steps of {len(entries)} validation entries"
          f", {1e3 * mpc.stats['plan_seconds'] / max(1, mpc.stats['replans']):.1f} ms per replan); "
          f"ratio {wall / steps / step_s:.0f}x")

    # -- offline refits on the run's data set
    if a.refit:
        data = np.load(run / "dataset.npz")
        val = suite_entries(cfg["validation_suite"], n)
        with Evaluator(1, progress=False) as ev, tempfile.TemporaryDirectory() as tmp:
            for k, spec in enumerate(a.refit):
                over = dict(p.split("=", 1) for p in spec.split(";"))
                c = I.resolve_config({**cfg, **{kk: _value(v) for kk, v in over.items()}})
                stats = I.statistics_of(data["obs"])
                model = I.new_model(c, a.seed)
                eps = I.episode_ids(data["entry"], data["iteration"]) if c["episode_balance"] else None
                losses = I.fit(model, data["obs"], data["label"],
                               I.sample_weights(data["window"], c["passive_weight"], eps), stats, c, a.seed)
                path = I.save_policy(Path(tmp) / f"refit_{k}", model, stats)
                pr = ev.run(f"sb3:{path}", val, env_kwargs={})
                rep = I.validation_report(pr, bp, ex)
                d, e = rep["vs_best_passive"], rep["vs_expert"]
                print(f"  refit {spec}: loss {losses[0]:.4f} -> {losses[-1]:.4f}, validation {rep['mean_return']:.4f}; vs "
                      f"best-passive {d['mean']:+.4f} [{d['ci_low']:+.4f}, {d['ci_high']:+.4f}]; vs expert "
                      f"{e['mean']:+.4f} [{e['ci_low']:+.4f}, {e['ci_high']:+.4f}]; gain captured "
                      f"{rep['expert_gain_captured']}; p95 peak {rep['p95_peak_contact_force'] / 1e3:.1f} kN")
    return 0


if __name__ == "__main__":
    sys.exit(main())
