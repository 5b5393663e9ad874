"""Tiny synthetic VCI clips (DUT / CITR file format) for the loader tests."""

from __future__ import annotations

import numpy as np
import pandas as pd


def write_clip(folder, name="intersection_01", frames=120, fps=23.98, vehicle=True):
    """One clip: a 1 m/s walker, a short 0.5 m/s track, and (``vehicle``) a 3 m/s car and a parked one.
    Positions follow the velocity columns at the given frame rate."""
    folder.mkdir(parents=True, exist_ok=True)
    f = np.arange(1, frames + 1)
    t = (f - 1) / fps
    ped = pd.DataFrame({"id": 0, "frame": f, "label": "ped", "x_est": 1.0 * t, "y_est": 2.0,
                        "vx_est": 1.0, "vy_est": 0.0})
    ped2 = pd.DataFrame({"id": 1, "frame": f[:30], "label": "ped", "x_est": 5.0, "y_est": 0.5 * t[:30],
                         "vx_est": 0.0, "vy_est": 0.5})
    pd.concat([ped, ped2]).to_csv(folder / f"{name}_traj_ped_filtered.csv", index=False)
    if vehicle:
        car = pd.DataFrame({"id": 0, "frame": f, "label": "veh", "x_est": 3.0 * t, "y_est": -2.0,
                            "psi_est": 0.0, "vel_est": 3.0})
        parked = pd.DataFrame({"id": 1, "frame": f, "label": "veh", "x_est": 10.0, "y_est": 10.0,
                               "psi_est": 1.0, "vel_est": 0.0})
        pd.concat([car, parked]).to_csv(folder / f"{name}_traj_veh_filtered.csv", index=False)
