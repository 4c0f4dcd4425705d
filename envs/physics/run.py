"""Scenario -> time series and summary (docs/model.md, sections 8, 3 and 9).

``simulate`` runs one entry in the scenario's contact model: the compiled
fixed-step integrator for ``compliant``, the event-driven reference
(reference.py) for ``rigid``. Both return a :class:`RunResult` whose columns
are the CSV columns of docs/model.md, section 9, followed by per-side extras.
"""
from __future__ import annotations

import errno
import math
import os
import stat
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import layout as Lo
from .chain import G, vehicle_energy
from .contact import compliant_sample, sheave_centre
from .ledger import trumpet_energy
from .pack import initial_state, pack
from .params import Scenario, load_scenario
from .step import advance, new_work, rows_accelerations

COLUMNS = ("t", "x", "phi_1", "dphi_1", "phi_2", "dphi_2", "phi_3", "dphi_3", "phi_T", "dphi_T",
           "F_N", "F_x", "F_y", "d", "E_vehicle", "E_trumpet", "E_contact", "W_damper",
           "W_joints", "W_contact", "W_rope")
EXTRA_COLUMNS = ("F_N_left", "F_N_right", "F_N_rail", "gap_left", "gap_right", "y_S",
                 "balance_residual")
# appended after every earlier column (docs/model.md, section 9): the carrier's
# and the passenger point's accelerations, the grip's lateral give on the rope
LOAD_COLUMNS = ("a_y", "a_z", "a_y_passenger", "a_z_passenger", "u_grip", "du_grip")
# summary maxima of the accelerations: key -> stats slot (each also in g as key + "_g")
ACCELERATION_KEYS = {"max_lateral_acceleration": Lo.R_MAX_AY, "max_vertical_acceleration": Lo.R_MAX_AZ,
                     "max_lateral_acceleration_passenger": Lo.R_MAX_AY_P,
                     "max_vertical_acceleration_passenger": Lo.R_MAX_AZ_P,
                     "max_acceleration_passenger": Lo.R_MAX_A_P}
SUMMARY_KEYS = ("peak_contact_force", "peak_contact_force_trumpet", "peak_contact_force_rail",
                "time_of_peak", "impulse", "contact_time", "n_contacts", "max_trumpet_angle",
                "energy_transferred", "damper_work", "residual_swing")


class SimulationError(RuntimeError):
    """A run that cannot go on: the mouth too narrow for the swing, or a blow-up."""


@dataclass
class RunResult:
    scenario: Scenario
    columns: dict            # name -> 1-D array over output rows
    summary: dict = field(default_factory=dict)
    impacts: list = field(default_factory=list)   # rigid mode: (t, side, impulse, rail)

    def __len__(self):
        return len(self.columns["t"])

    def csv_bytes(self) -> bytes:
        return csv_bytes(self.columns, COLUMNS + EXTRA_COLUMNS + LOAD_COLUMNS, self.scenario.nbodies)

    def to_csv(self, path) -> None:
        atomic_write_bytes(path, self.csv_bytes())


def _fmt(v):
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else repr(float(v))


_UMASK = os.umask(0o022)
os.umask(_UMASK)


def check_regular_target(path) -> None:
    """An output must be a regular file or a new path: the rename would
    replace a symlink, FIFO or device node by a regular file (as root,
    ``/dev/full`` itself), and a directory cannot be replaced."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    if not stat.S_ISREG(st.st_mode):
        kind = ("a symbolic link" if stat.S_ISLNK(st.st_mode) else "a directory" if stat.S_ISDIR(st.st_mode)
                else "a FIFO" if stat.S_ISFIFO(st.st_mode) else "a device or special file")
        raise OSError(errno.EEXIST, f"{kind}, not a regular file; name a regular file or a new path", str(path))


def atomic_write_many(files) -> None:
    """Write several files all or none: each to a temporary file in its
    folder, fsynced; only when every one is written whole are they renamed
    into place (a kill or a full disk before that leaves every old file).
    ``files``: a mapping path -> bytes."""
    items = [(Path(p), data) for p, data in dict(files).items()]
    for path, _ in items:
        check_regular_target(path)
    tmps = []
    try:
        for path, data in items:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            tmps.append(tmp)
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the usual mode
        for (path, _), tmp in zip(items, tmps):
            os.replace(tmp, path)
    except BaseException:
        for tmp in tmps:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise


def atomic_write_bytes(path, data: bytes) -> None:
    """Write a file whole or not at all: temporary file in the same folder,
    fsync, rename (a kill at any moment leaves the old file or the new one)."""
    atomic_write_many({path: data})


def atomic_write_text(path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def atomic_write_npz(path, arrays: Mapping, compressed: bool = True) -> None:
    """``numpy.savez[_compressed]`` of ``arrays``, written whole or not at all."""
    import io
    buf = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())


def csv_bytes(columns: dict, names, nbodies: int) -> bytes:
    empty = {f"{v}_{i}" for i in range(nbodies + 1, 4) for v in ("phi", "dphi")}
    names = [n for n in names if n in columns]
    lines = [",".join(names)]
    data = [columns[n] for n in names]
    for r in range(len(columns["t"])):
        lines.append(",".join("" if n in empty else _fmt(col[r]) for n, col in zip(names, data)))
    return ("\n".join(lines) + "\n").encode()


def write_csv(path, columns: dict, names, nbodies: int) -> None:
    atomic_write_bytes(path, csv_bytes(columns, names, nbodies))


def output_times(s: Scenario) -> np.ndarray:
    dt = s.data["output"]["dt"]
    t_end = s.t_end
    n = int(math.floor(t_end / dt + 1e-9))
    t = np.arange(n + 1) * dt
    if t_end - t[-1] > 1e-9 * dt:
        t = np.append(t, t_end)
    else:
        t[-1] = min(t[-1], t_end)
    return t


def sample_row(p, t, y, d, e0, cs, row: dict) -> None:
    """One output row from (t, y): states, forces, energies, works (the
    accelerations of all rows come after, from load_columns)."""
    compliant_sample(p, t, y, cs)
    X, Y, _ = sheave_centre(p, t, y)
    row["t"] = t
    row["x"] = X
    for i in range(3):
        row[f"phi_{i + 1}"] = y[Lo.S_PHI + i]
        row[f"dphi_{i + 1}"] = y[Lo.S_DPHI + i]
    row["phi_T"] = y[Lo.S_PHIT]
    row["dphi_T"] = y[Lo.S_DPHIT]
    row["F_N"] = cs[Lo.C_FN]
    row["F_x"] = cs[Lo.C_FX]
    row["F_y"] = cs[Lo.C_FY]
    row["d"] = d
    ev = vehicle_energy(p, y, t)
    et = trumpet_energy(p, y)
    row["E_vehicle"] = ev
    row["E_trumpet"] = et
    row["E_contact"] = cs[Lo.C_ECON]
    row["W_damper"] = y[Lo.S_WD]
    row["W_joints"] = y[Lo.S_WJ]
    row["W_contact"] = y[Lo.S_WC]
    row["W_rope"] = y[Lo.S_WR]
    row["F_N_left"] = cs[Lo.C_FL]
    row["F_N_right"] = cs[Lo.C_FR]
    row["F_N_rail"] = cs[Lo.C_FRAIL]
    row["gap_left"] = cs[Lo.C_GAPL]
    row["gap_right"] = cs[Lo.C_GAPR]
    row["y_S"] = Y
    row["balance_residual"] = (ev + et + cs[Lo.C_ECON] + y[Lo.S_WD] + y[Lo.S_WJ] + y[Lo.S_WC]
                               - y[Lo.S_WR]) - e0
    row["u_grip"] = y[Lo.S_U]
    row["du_grip"] = y[Lo.S_DU]


ACCELERATION_COLUMNS = LOAD_COLUMNS[:4]


def load_columns(p, out: dict) -> None:
    """The acceleration columns of a compliant run's rows from its state
    columns (one compiled call for all rows)."""
    n = len(out["t"])
    Y = np.zeros((n, Lo.S_SIZE))
    for i in range(3):
        Y[:, Lo.S_PHI + i] = out[f"phi_{i + 1}"]
        Y[:, Lo.S_DPHI + i] = out[f"dphi_{i + 1}"]
    Y[:, Lo.S_PHIT] = out["phi_T"]
    Y[:, Lo.S_DPHIT] = out["dphi_T"]
    Y[:, Lo.S_U] = out["u_grip"]
    Y[:, Lo.S_DU] = out["du_grip"]
    A = np.zeros((n, 4))
    rows_accelerations(p, np.ascontiguousarray(out["t"]), Y, A)
    for j, name in enumerate(ACCELERATION_COLUMNS):
        out[name] = A[:, j]


def state_text(t, y, nb) -> str:
    names = [f"phi_{i + 1}" for i in range(nb)] + [f"dphi_{i + 1}" for i in range(nb)] + ["phi_T", "dphi_T"]
    vals = list(y[Lo.S_PHI:Lo.S_PHI + nb]) + list(y[Lo.S_DPHI:Lo.S_DPHI + nb]) + [y[Lo.S_PHIT], y[Lo.S_DPHIT]]
    return f"t = {t:.6g} s, " + ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, vals))


def raise_status(status, t, y, s: Scenario):
    if status == Lo.MOUTH_OUTSIDE:
        raise SimulationError(
            f"the sheave reached the trumpet mouth outside the channel at t = {t:.4f} s "
            f"(y_S = {s.data['vehicle']['sheave']['distance'] * math.sin(y[Lo.S_PHI]):.4f} m): "
            f"the mouth is too narrow for this swing")
    if status == Lo.NONFINITE:
        raise SimulationError(f"the simulation blew up (non-finite state) after {state_text(t, y, s.nbodies)}")


def run_summary(p, nbodies: int, stats: np.ndarray, e_start: float, e_end: float,
                damper_work: float) -> dict:
    """Summary figures of a run or an episode from its running statistics and
    the vehicle's energy (E_vehicle + E_contact) at its start and end; peaks of
    the trumpet and the rail apart. Shared by run.simulate and the environment."""
    return {
        "peak_contact_force": float(stats[Lo.R_PEAK]),
        "peak_contact_force_trumpet": float(stats[Lo.R_PEAK_TRUMPET]),
        "peak_contact_force_rail": float(stats[Lo.R_PEAK_RAIL]),
        "time_of_peak": float(stats[Lo.R_T_PEAK]),
        "impulse": float(stats[Lo.R_IMPULSE]),
        "contact_time": float(stats[Lo.R_CONTACT_TIME]),
        "rail_contact_time": float(stats[Lo.R_RAIL_TIME]),
        "n_contacts": int(stats[Lo.R_N_CONTACTS]),
        "max_trumpet_angle": float(stats[Lo.R_MAX_PHIT]),
        "energy_transferred": float(e_start - e_end),
        "damper_work": float(damper_work),
        "residual_swing": residual_swing(p, e_end, nbodies),
        **acceleration_summary(stats),
    }


def acceleration_summary(stats: np.ndarray) -> dict:
    """The accelerations' maxima over every step, in m/s^2 and in g."""
    out = {}
    for key, slot in ACCELERATION_KEYS.items():
        out[key] = float(stats[slot])
    for key, slot in ACCELERATION_KEYS.items():
        out[key + "_g"] = float(stats[slot]) / G
    return out


def summarize(s: Scenario, columns: dict, stats: np.ndarray) -> dict:
    """Summary figures of a simulated run (run_summary and the ledger's largest residual)."""
    e0 = columns["E_vehicle"][0] + columns["E_contact"][0]
    e1 = columns["E_vehicle"][-1] + columns["E_contact"][-1]
    out = run_summary(pack(s), s.nbodies, stats, e0, e1, columns["W_damper"][-1])
    out["max_balance_residual"] = float(np.max(np.abs(columns["balance_residual"])))
    return out


def residual_swing(p, energy: float, nb: int) -> float:
    """Swing amplitude (of the last body, on the lowest mode) whose energy equals
    ``energy`` (the vehicle's at the end): 0.5 omega_1^2 (u^T M u) A^2 = E."""
    C = p[Lo.P_C:Lo.P_C + 9].reshape(3, 3)[:nb, :nb]
    M0 = C + np.diag(p[Lo.P_IDIAG:Lo.P_IDIAG + nb])
    K = np.diag(p[Lo.P_GM:Lo.P_GM + nb]).astype(float)
    for j in range(nb - 1):
        k = p[Lo.P_JK + j]
        K[j, j] += k; K[j + 1, j + 1] += k; K[j, j + 1] -= k; K[j + 1, j] -= k
    K[0, 0] += p[Lo.P_ROPE_K]
    from scipy.linalg import eigh
    w2, U = eigh(K, M0)
    u = U[:, 0] / U[-1, 0]
    e_unit = 0.5 * w2[0] * float(u @ M0 @ u)   # energy of unit amplitude
    e = max(float(energy), 0.0)
    return math.sqrt(e / e_unit)


def simulate_compliant(s: Scenario, d_schedule=None) -> RunResult:
    p = pack(s)
    y = initial_state(s)
    d = p[Lo.P_D]
    work = new_work()
    stats = np.zeros(Lo.R_SIZE)
    last = np.zeros(Lo.S_SIZE + 1)
    cs = np.zeros(Lo.C_SIZE)
    times = output_times(s)
    names = COLUMNS + EXTRA_COLUMNS + LOAD_COLUMNS
    row_names = [n for n in names if n not in ACCELERATION_COLUMNS]
    out = {n: np.empty(len(times)) for n in names}
    row = {}
    compliant_sample(p, 0.0, y, cs)
    e0 = vehicle_energy(p, y) + trumpet_energy(p, y) + cs[Lo.C_ECON]
    t = 0.0
    for r, tr in enumerate(times):
        if r > 0:
            status, t, _ = advance(p, t, y, d, d, 0.0, tr, stats, work, last)
            if status != Lo.OK:
                raise_status(status, t if status == Lo.MOUTH_OUTSIDE else last[Lo.S_SIZE],
                             y, s)
            t = tr  # advance lands on tr up to rounding
        sample_row(p, t, y, d, e0, cs, row)
        for n in row_names:
            out[n][r] = row[n]
    load_columns(p, out)
    res = RunResult(s, out)
    res.summary = summarize(s, out, stats)
    return res


def simulate(scenario: str | os.PathLike | Mapping[str, Any] | Scenario | None = None,
             overrides: Mapping[str, Any] | None = None) -> RunResult:
    """Run one terminal entry. ``scenario``: anything :func:`load_scenario` takes."""
    s = load_scenario(scenario, overrides)
    if s.data["contact"]["model"] == "rigid":
        from .reference import simulate_rigid
        return simulate_rigid(s)
    return simulate_compliant(s)
