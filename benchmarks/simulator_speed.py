"""Speed of the simulator on the ``reference`` entry.

Prints, for the reference entry (configs/params/reference.yaml) in
``compliant`` mode on one core:
  * the real-time factor (simulated s per wall-clock s) of the compiled
    kernel alone: one ``step.advance`` call over the whole entry, median of
    repeats after a warm-up (compilation) run;
  * the real-time factor of the whole ``simulate()`` call (scenario
    validation, packing, kernel, CSV-row sampling, summary);
  * the same kernel in pure Python (a subprocess with NUMBA_DISABLE_JIT=1,
    fewer repeats), and Numba's gain as the ratio of the two;
  * the ``rigid`` mode's wall time for the same entry, if the rigid
    simulator (envs/physics/reference.py) is present.

Usage:
    python benchmarks/simulator_speed.py [--repeats 21] [--python-repeats 2]
        [--no-python] [--no-rigid]

Threads are pinned to one (NUMBA_NUM_THREADS=1 and the BLAS variables) before
NumPy and Numba load, so the figures are one core's.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402


def kernel_times(repeats: int):
    """(simulated seconds, [wall seconds of each repeat]) of step.advance over
    the whole reference entry; the first (warm-up) call is not counted."""
    from terminal_entry.envs.physics import layout as Lo
    from terminal_entry.envs.physics.pack import initial_state, pack
    from terminal_entry.envs.physics.params import load_scenario
    from terminal_entry.envs.physics.step import advance, new_work

    s = load_scenario("reference", {"contact.model": "compliant"})
    p = pack(s)
    y0 = initial_state(s)
    d = p[Lo.P_D]
    t_end = s.t_end
    walls = []
    for r in range(repeats + 1):
        y = y0.copy()
        stats = np.zeros(Lo.R_SIZE)
        work = new_work()
        last = np.zeros(Lo.S_SIZE + 1)
        t0 = time.perf_counter()
        status, t, _ = advance(p, 0.0, y, d, d, 0.0, t_end, stats, work, last)
        w = time.perf_counter() - t0
        if status != Lo.OK:
            raise RuntimeError(f"kernel status {status} at t = {t}")
        if r > 0:
            walls.append(w)
    return t_end, walls, float(stats[Lo.R_PEAK])


def simulate_times(repeats: int):
    from terminal_entry.envs.physics.params import load_scenario
    from terminal_entry.envs.physics.run import simulate

    s = load_scenario("reference", {"contact.model": "compliant"})
    walls = []
    for r in range(repeats + 1):
        t0 = time.perf_counter()
        res = simulate(s)
        w = time.perf_counter() - t0
        if r > 0:
            walls.append(w)
    return s.t_end, walls, len(res)


def rigid_time(repeats: int):
    from terminal_entry.envs.physics.params import load_scenario
    from terminal_entry.envs.physics.run import simulate

    s = load_scenario("reference", {"contact.model": "rigid"})
    walls = []
    for r in range(repeats + 1):
        t0 = time.perf_counter()
        simulate(s)
        w = time.perf_counter() - t0
        if r > 0:
            walls.append(w)
    return s.t_end, walls


def python_kernel(repeats: int):
    """Run kernel_times in a subprocess with the JIT disabled."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, __file__, "--kernel-only", str(repeats)], env=env,
                         cwd=ROOT, capture_output=True, text=True, check=True)
    t, w, pk = json.loads(out.stdout.strip().splitlines()[-1])
    return t, w, pk


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--python-repeats", type=int, default=2)
    ap.add_argument("--no-python", action="store_true", help="skip the pure-Python kernel run")
    ap.add_argument("--no-rigid", action="store_true", help="skip the rigid-mode timing")
    ap.add_argument("--kernel-only", type=int, metavar="N", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.kernel_only is not None:   # the subprocess of python_kernel()
        print(json.dumps(list(kernel_times(a.kernel_only))))
        return

    t_sim, walls, peak = kernel_times(a.repeats)
    wk = float(np.median(walls))
    rtf_k = t_sim / wk
    print(f"reference entry, compliant mode: {t_sim:.4f} s simulated, peak F_N {peak:.1f} N")
    print(f"compiled kernel (step.advance, whole entry): median {wk * 1e3:.3f} ms "
          f"(min {min(walls) * 1e3:.3f} ms, {a.repeats} repeats)  ->  RTF {rtf_k:.0f}")

    t_sim2, walls2, rows = simulate_times(max(5, a.repeats // 2))
    ws = float(np.median(walls2))
    print(f"simulate() incl. validation, {rows} CSV rows: median {ws * 1e3:.3f} ms  ->  RTF {t_sim2 / ws:.0f}")

    if not a.no_python:
        _, pw, ppeak = python_kernel(a.python_repeats)
        wp = float(np.median(pw))
        print(f"pure-Python kernel (NUMBA_DISABLE_JIT=1): median {wp:.3f} s "
              f"({a.python_repeats} repeats)  ->  RTF {t_sim / wp:.2f}; "
              f"Numba gain x{wp / wk:.0f} (peak F_N {ppeak:.1f} N)")

    if not a.no_rigid:
        if (ROOT / "envs" / "physics" / "reference.py").exists():
            try:
                t_r, wr = rigid_time(3)
                print(f"rigid mode (event-driven solve_ivp), whole simulate(): median "
                      f"{np.median(wr):.3f} s  ->  RTF {t_r / np.median(wr):.2f}")
            except Exception as e:  # the rigid mode is being written elsewhere
                print(f"rigid mode: not timed ({type(e).__name__}: {e})")
        else:
            print("rigid mode: envs/physics/reference.py not present, not timed")


if __name__ == "__main__":
    main()
