"""A consortium-style round on the virtual flat track, made as rude as a real one.

Two files of one tyre (by default the bundled FSAE tyre ``mf61_fsae_defaults.tir``): a cornering run
(slip-angle sweeps at three loads and two cambers) and a drive/brake run (slip-ratio
sweeps at two slip angles and three loads), both at finite sweep rates (transient) and
at one held pressure, with the drift of a real rig put into the set points the tyre runs
at (``../shared/docs/REAL_RUNS.md``): the load wanders by a few per cent within a sweep
and the pressure rises by about 8 kPa as the tyre warms. ``one_load=True`` holds one load
level only.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

import tyrefit
from tyrefit.io.measurements import write_measurements
from tyrefit.resources import tyres_dir
from tyrefit.rig import find_rig, parse_programme, simulate

TYRE = "mf61_fsae_defaults.tir"

CORNERING = """
[programme]
name = "rude_cornering"
rig = "flat_track"
mode = "transient"
[conditions]
vs = "40 km/h"
p = "1.0 p0"
gamma = "0, 2 deg"
fz = "{loads}"
[[runs]]
name = "cornering"
steps = ["Free roll for 2 s", "Sweep alpha from 0 deg to -12 deg at 4 deg/s",
         "Sweep alpha from -12 deg to 12 deg at 4 deg/s",
         "Sweep alpha from 12 deg to 0 deg at 4 deg/s"]
"""

DRIVE_BRAKE = """
[programme]
name = "rude_drive_brake"
rig = "flat_track"
mode = "transient"
[conditions]
vs = "40 km/h"
p = "1.0 p0"
gamma = "0 deg"
alpha = "0, -3 deg"
fz = "{loads}"
[[runs]]
name = "drive_brake"
steps = ["Free roll for 2 s", "Sweep kappa from 0 to -0.25 at 0.1 /s",
         "Sweep kappa from -0.25 to 0.25 at 0.1 /s", "Sweep kappa from 0.25 to 0 at 0.1 /s"]
"""

LOADS = "0.5, 1.0, 1.5 Fz0"


def drift(t: np.ndarray, channels: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Load control wandering ±3 % within a sweep; pressure rising 8 kPa as the tyre
    warms (time constant 60 s) with a 1 kPa ripple."""
    fz = channels["fz"] * (1.0 + 0.03 * np.sin(2.0 * np.pi * t / 5.3))
    p = channels["p"] + 8.0e3 * (1.0 - np.exp(-t / 60.0)) + 1.0e3 * np.sin(
        2.0 * np.pi * t / 11.0)
    return {"fz": fz, "p": p}


@dataclass(frozen=True)
class RudeRound:
    truth: tyrefit.Tyre
    cornering: Path
    drive_brake: Path


def rude_round(folder: Path, *, tyre: str = TYRE, one_load: bool = False, seed: int = 3
               ) -> RudeRound:
    """Write the two files of the round of the bundled ``tyre`` into ``folder`` (native
    CSV, ISO-W, SI)."""
    truth = tyrefit.load(tyres_dir() / tyre)
    loads = "1.0 Fz0" if one_load else LOADS
    paths = []
    for number, text in enumerate((CORNERING, DRIVE_BRAKE)):
        programme = parse_programme(text.replace("{loads}", loads))
        run = simulate(truth, find_rig("flat_track"), programme, seed=seed + number,
                       drift=drift)
        path = folder / f"{programme.name}.csv"
        write_measurements(path, run.data, to="native", metadata=run.metadata)
        paths.append(path)
    return RudeRound(truth, *paths)
