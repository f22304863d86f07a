"""Closed-loop identification: simulate a known tyre on a rig with sensor noise, fit from
the default start, and compare the fitted curves with the true ones at conditions the
fit did not see (a held-out load level and camber).

Used by the integration tests (``tests/integration/test_closed_loop.py``) and by
``tyrefit validate``. On the drum (``rigs.md`` §3.2) the data file carries the drum's
surface curvature as the ``curvature`` input channel, as a lab knows its drum radius.
Models that compute their contact from the curvature (``uses_curvature``: Gim, Fiala,
Guo–Xu) are then fitted with the drum's contact length and recover the tyre itself: the
fitted tyre on the drum must reproduce what the drum measures of the true one. The Magic
Formula has no contact length: its fit gives a drum-equivalent tyre (``mf_fitting.md``
§5: drum data fitted as a tyre/surface of their own), which on the flat track must
reproduce what the drum measures.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from tyrefit.fit import default_plan
from tyrefit.fit.result import FitResult
from tyrefit.fit.session import load_fit_data, run_fit
from tyrefit.io.formats import read_measurements, write_measurements
from tyrefit.models import get as get_model
from tyrefit.rig import Rig, find_rig, parse_programme, simulate
from tyrefit.rig.drum import uses_curvature
from tyrefit.tyre import Tyre, load
from tyrefit.validation.summary import Metric, measured

#: training conditions: four load levels around the held-out one (1.0 Fz0), and three
#: cambers around the held-out one (3 deg)
PROGRAMME = """
[programme]
name = "closed_loop"
rig = "flat_track"
mode = "{mode}"

[conditions]
vs = "40 km/h"
p = "1.0 p0"
gamma = "0, 1.5, 5 deg"
fz = "0.4, 0.7, 1.3, 1.6 Fz0"

[[runs]]
name = "vertical"
conditions = {{ gamma = "0 deg", fz = "0.7 Fz0", vs = "20, 60 km/h" }}
steps = ["Free roll for 2 s", "Sweep fz from 0.2 Fz0 to 1.8 Fz0 and back at 4 kN/s"]

[[runs]]
name = "free_rolling"
conditions = {{ gamma = "0 deg", vs = "20, 60, 100 km/h" }}
steps = ["Free roll for 2 s"]

[[runs]]
name = "fx0"
steps = ["Free roll for 2 s", "Sweep kappa from 0 to -0.25 at 0.1 /s",
         "Sweep kappa from -0.25 to 0.25 at 0.1 /s", "Sweep kappa from 0.25 to 0 at 0.1 /s"]

[[runs]]
name = "fy0"
steps = ["Free roll for 2 s", "Sweep alpha from 0 deg to -12 deg at 4 deg/s",
         "Sweep alpha from -12 deg to 12 deg at 4 deg/s",
         "Sweep alpha from 12 deg to 0 deg at 4 deg/s"]

[[runs]]
name = "combined"
conditions = {{ gamma = "0 deg", alpha = "3, 6 deg" }}
steps = ["Free roll for 2 s", "Hold for 1 s", "Sweep kappa from -0.25 to 0.25 at 0.1 /s"]

[[runs]]
name = "relaxation"
conditions = {{ gamma = "0 deg", fz = "0.7, 1.3 Fz0", vs = "20, 60 km/h" }}
steps = ["Free roll for 2 s", "Step alpha to 1 deg for 3 s", "Step alpha to -1 deg for 3 s",
         "Step alpha to 0 deg for 3 s", "Hold for 1 s with kappa 0",
         "Step kappa to 0.02 for 3 s", "Step kappa to -0.02 for 3 s",
         "Step kappa to 0 for 3 s"]
"""

HELD_OUT = """
[programme]
name = "held_out"
rig = "flat_track"
mode = "steady"

[conditions]
vs = "40 km/h"
p = "{p} Pa"
fz = "{fz} N"
gamma = "0, 3 deg"

[[runs]]
name = "fy0"
steps = ["Free roll for 1 s", "Sweep alpha from -12 deg to 12 deg at 4 deg/s"]

[[runs]]
name = "fx0"
conditions = {{ gamma = "0 deg" }}
steps = ["Free roll for 1 s", "Sweep kappa from -0.25 to 0.25 at 0.1 /s"]
"""

#: the drum of the closed loop: the bundled SAE drum with the load cell's moments
#: transferred to the contact centre and the flat track's sample rate
DRUM_OVERRIDES = ("measurement.moment_reference=contact", "measurement.sample_rate=100")
RIGS: dict[str, Callable[[], Rig]] = {
    "flat_track": lambda: find_rig("flat_track"),
    "drum": lambda: find_rig("drum", DRUM_OVERRIDES),
}

#: model -> the tyre that makes the data (never the fit's default start)
TRUTHS: dict[str, Callable[[], Tyre]] = {
    "mf61": lambda: load("mf61"),          # 255/55 R20; the fit starts from the
                                           # Pacejka-book template
    "gim": lambda: load("gim").with_params(CSLIP=95000.0, CALPHA=52000.0, CGAMMA=2500.0,
                                           UMAX=1.1, UMIN=0.8, REL_LEN_LAT=0.5),
    "fiala": lambda: load("fiala").with_params(CSLIP=90000.0, CALPHA=55000.0, UMAX=1.05,
                                               UMIN=0.85),
    "guo_xu": lambda: load("guo_xu").with_params(CY=55000.0, CX=90000.0, MU_M=1.2,
                                                 KCTHETA=6000.0),
}


def simulate_file(truth: Tyre, mode: str, folder: Path, rig: str = "flat_track") -> Path:
    """Run the training programme (``mode`` steady or transient) on ``rig`` (a name of
    :data:`RIGS`, default sensors, seed 7) into a native CSV in ``folder``."""
    programme = parse_programme(PROGRAMME.format(mode=mode))
    machine = RIGS[rig]()
    run = simulate(truth, machine, programme, seed=7)
    data = run.data if machine.curvature == 0 else run.data.assign(
        curvature=machine.curvature)
    path = folder / f"closed_loop_{truth.model.name}_{rig}_{mode}.csv"
    write_measurements(path, data, to="native", metadata=run.metadata, overwrite=True)
    return path


def fit_file(path: Path, model_name: str) -> FitResult:
    """Fit the file with the model's built-in plan from the default start."""
    model = get_model(model_name)
    prepared = load_fit_data([read_measurements(path)])
    result, _ = run_fit(model, prepared, default_plan(model.name), None)
    return result


def comparison_rig(model, rig: str) -> str:
    """Where the fitted tyre runs to be compared with the truth measured on ``rig``: the
    same rig, except a drum-equivalent fit (a model without its own contact length,
    fitted to drum data) runs on the flat track."""
    return rig if uses_curvature(model) else "flat_track"


def held_out_errors(truth: Tyre, fitted: Tyre, rig: str = "flat_track",
                    pressure: float | None = None) -> dict[str, float]:
    """NRMSE [% of peak] of fx, fy, mz at the held-out load (1.0 Fz0) and camber (3 deg):
    slip-angle sweeps at free rolling and a slip-ratio sweep, as ``rig`` measures the
    true tyre (ideal sensors) against the fitted tyre on :func:`comparison_rig`, both at
    ``pressure`` [Pa] (default: the true tyre's nominal pressure)."""
    # absolute load and pressure: the fitted tyre's FNOMIN and NOMPRES come from the data
    # and may differ
    neutral = truth.neutral_inputs()
    p = pressure if pressure is not None else neutral.get("p", 2.2e5)
    programme = parse_programme(HELD_OUT.format(fz=neutral["fz"], p=p))
    runs = [simulate(tyre, RIGS[where](), programme, ideal=True).data
            for tyre, where in ((truth, rig), (fitted, comparison_rig(fitted.model, rig)))]
    errors = {}
    for (_, gamma), rows in runs[0].groupby(["step", "gamma_set"]):
        if np.ptp(rows["alpha"]) > 0.1:
            channels: Sequence[str] = ("fy", "mz")
        elif np.ptp(rows["kappa"]) > 0.1:
            channels = ("fx",)
        else:
            continue  # free rolling
        for channel in channels:
            y = rows[channel].to_numpy()
            p = runs[1].loc[rows.index, channel].to_numpy()
            key = f"{channel}@{np.degrees(gamma):.0f}deg"
            errors[key] = float(100 * np.sqrt(np.mean((p - y) ** 2)) / np.max(np.abs(y)))
    return errors


#: held-out NRMSE [% of peak] a closed-loop fit must reach
RECOVERY_THRESHOLD = 1.0


def recovery_metrics(model_name: str, rig: str = "flat_track", mode: str = "steady"
                     ) -> list[Metric]:
    """Closed-loop recovery of ``model_name`` on ``rig`` from ``mode`` data: two gates,
    the worst held-out NRMSE (:data:`RECOVERY_THRESHOLD`) and the number of stages that
    did not converge (none may)."""
    truth = TRUTHS[model_name]()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="tyrefit-validate-") as folder:
        path = simulate_file(truth, mode, Path(folder), rig)
        result = fit_file(path, model_name)
    seconds = time.perf_counter() - t0
    errors = held_out_errors(truth, Tyre(truth.model, result.params), rig)
    worst = max(errors.values())
    failed = [s.name for s in result.failed_stages]
    key = f"closed_loop/{model_name}/{rig}/{mode}"
    label = f"{model_name} from {mode} {rig.replace('_', ' ')} data"
    return [
        measured(key, "closed_loop", f"{label}: worst held-out NRMSE of Fx, Fy, Mz", worst,
                 RECOVERY_THRESHOLD, unit="%",
                 reason=f"held-out NRMSE {worst:.3g} % > {RECOVERY_THRESHOLD:g} %",
                 details={"held_out_nrmse_pct": errors, "seconds": round(seconds, 2),
                          "compared_on": comparison_rig(truth.model, rig)}),
        measured(f"{key}/converged", "closed_loop", f"{label}: stages that did not converge",
                 float(len(failed)), 0.0, unit="stages",
                 reason=f"stage(s) {', '.join(failed)} did not converge",
                 details={"stages": {s.name: s.status for s in result.stages},
                          "messages": {s.name: s.message for s in result.failed_stages}}),
    ]
