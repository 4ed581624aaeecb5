"""The per-step CSV table of a contact run (one row per time step, the README's units)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .atomic import AtomicFile

__all__ = ["HISTORY_COLUMNS", "write_history_csv", "read_history_csv"]

# name -> attribute of warpplate.contact.ContactStep
HISTORY_COLUMNS = {
    "step": "step",
    "t": "time",  # c1 t / H
    "penetration": "penetration",  # p / H
    "velocity": "velocity",  # (dp/dt) / c1
    "force": "force",  # the paper's Table I units, negative in compression
    "contact_radius": "contact_radius",  # S / H (a / H)
    "contact_nodes": "contact_nodes",
    "trials": "trials",
    "sweeps": "sweeps",
    "outcome": "outcome",
    "max_sigma_rr": "max_sigma_xx",  # largest tensile radial (plane: sigma_xx) face stress at this step
    "max_sigma_rr_at": "max_sigma_xx_at",  # where, r / H (x / H)
    "released": "released",  # contact nodes released in tension in this step's search
    # energies (units (lambda + 2 mu) H^3 axisymmetric, (lambda + 2 mu) H^2 per unit length in plane strain)
    "plate_kinetic": "plate_kinetic",
    "plate_strain": "plate_strain",
    "indenter_kinetic": "indenter_kinetic",
    "work": "work",  # done on the plate by the indenter
    "total_energy": "total_energy",  # plate + indenter
}


def write_history_csv(path: str | Path, history) -> Path:
    """Write ``history`` (a list of ContactStep) to ``path`` through a temporary sibling; floats are written with
    17 significant digits, so they read back exactly."""
    f = AtomicFile(path)
    try:
        with open(f.tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(HISTORY_COLUMNS)
            for c in history:
                row = []
                for attr in HISTORY_COLUMNS.values():
                    v = getattr(c, attr)
                    row.append(repr(float(v)) if isinstance(v, float) else v)
                w.writerow(row)
        return f.commit()
    except BaseException:
        f.discard()
        raise


def read_history_csv(path: str | Path) -> dict[str, np.ndarray]:
    """The CSV back as columns: numbers as float64 arrays (step, counts as int64), outcome as strings."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    out = {}
    for name in (rows[0].keys() if rows else HISTORY_COLUMNS):
        vals = [r[name] for r in rows]
        if name == "outcome":
            out[name] = np.array(vals, dtype=str)
        elif name in ("step", "contact_nodes", "trials", "sweeps"):
            out[name] = np.array(vals, dtype=np.int64)
        else:
            out[name] = np.array(vals, dtype=np.float64)
    return out
