"""Magic Formula throughput: MF 6.1 combined slip, every output, one core.

Random operating points over the bundled MF 6.1 tyre's range (load 0.3-1.8 FNOMIN,
kappa +-0.3, alpha +-0.25 rad, camber +-0.08 rad, 5-40 m/s, pressure +-10 %), omega
estimated, limit checks on, all 30 outputs (including kya_inst) at 10^3, 10^4, 10^5 and
10^6 points. Target: 3.5 million points/s at 10^6 points. For context also: omega given,
turn slip, MF 5.2 and MF 6.2 (secant loaded radius) at 10^5 points.

Per-call overhead (issue 14): one evaluation of 100 points, pure Fy (``outputs=("fy",)``)
and all outputs, with a new parameter set per call as a fit makes them (targets 50 us and
150 us); and a finite-difference Jacobian of 30 aligning-moment columns on 300 points:
31 calls, one :meth:`~tyrefit.models.mf.model.MagicFormula.evaluate_varied` call on the
points repeated 31 times, and one
:meth:`~tyrefit.models.mf.model.MagicFormula.evaluate_sets` call (which evaluates the
forces once: the varied coefficients touch only the aligning moment).

Run ``python -m benchmarks.bench_mf`` from the project root (``--quick``: up to 10^5;
``--overhead``: only the per-call rows).
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

# isort: off
from benchmarks.common import best_time, print_table, row  # (first: one BLAS thread)
import numpy as np
from tyrefit import load
# isort: on
from tyrefit.core import as_inputs

TARGET = 3.5e6


def operating_points(params, n: int, seed: int = 1, **fixed):
    """Random combined-slip points with camber, speed and pressure variation."""
    rng = np.random.default_rng(seed)
    values = {"fz": rng.uniform(0.3, 1.8, n) * params["FNOMIN"],
              "kappa": rng.uniform(-0.3, 0.3, n), "alpha": rng.uniform(-0.25, 0.25, n),
              "gamma": rng.uniform(-0.08, 0.08, n), "vx": rng.uniform(5.0, 40.0, n),
              "p": rng.uniform(0.9, 1.1, n) * params["NOMPRES"]}
    values.update(fixed)
    return as_inputs(**values)


def _rate_row(name: str, tyre, n: int, target: float | None, quick: bool,
              note: str = "", **options) -> dict:
    inputs = operating_points(tyre.params, n, **options.pop("inputs", {}))
    seconds = best_time(lambda: tyre.model.evaluate(inputs, tyre.params, **options),
                        repeat=3 if quick else 5, min_time=0.2 if quick else 1.0)
    return row(name, n, seconds, target=target, note=note)


def _per_call_row(name: str, fn, calls: int, target_us: float | None, quick: bool) -> dict:
    seconds = best_time(fn, repeat=3 if quick else 7, min_time=0.2 if quick else 1.0)
    per_call = seconds / calls
    return row(name, calls, seconds, "calls/s",
               target=None if target_us is None else 1e6 / target_us,
               note=f"{1e6 * per_call:.0f} us per call")


def overhead_rows(quick: bool = False) -> list[dict]:
    """Fixed cost of small evaluations: rows of 100 calls on 100 points each."""
    tyre = load("mf61")
    model, params = tyre.model, tyre.params
    inputs = operating_points(params, 100)
    sets = [params.with_values(PKY1=params["PKY1"] * (1.0 + 1e-9 * i)) for i in range(100)]
    rows = [
        _per_call_row("MF 6.1 100 points, pure Fy", lambda: [
            model.evaluate(inputs, s, outputs=("fy",)) for s in sets], 100, 50.0, quick),
        _per_call_row("MF 6.1 100 points, all outputs", lambda: [
            model.evaluate(inputs, s) for s in sets], 100, 150.0, quick),
    ]
    names = sorted(model.per_point_parameters() & {n for n in params if n[:3] in (
        "QBZ", "QDZ", "QEZ", "QHZ", "SSZ")})[:30]
    points = operating_points(params, 300)
    columns = len(names) + 1
    tiled = points.take(np.tile(np.arange(300), columns))
    varied = {}
    for j, name in enumerate(names):
        values = np.full((columns, 300), params[name])
        values[j + 1] += 1e-8 * max(abs(params[name]), 1.0)
        varied[name] = values.ravel()
    steps = [params.with_values(**{name: varied[name][300 * (j + 1)]})
             for j, name in enumerate(names)]
    rows.append(_per_call_row(f"MF 6.1 Mz Jacobian {len(names)} columns x 300, calls",
                              lambda: [model.evaluate(points, s, outputs=("mz",))
                                       for s in [params, *steps]], 1, None, quick))
    rows.append(_per_call_row(f"MF 6.1 Mz Jacobian {len(names)} columns x 300, varied",
                              lambda: model.evaluate_varied(tiled, params, varied,
                                                            outputs=("mz",)), 1, None, quick))
    per_set = {name: values[::300] for name, values in varied.items()}
    rows.append(_per_call_row(f"MF 6.1 Mz Jacobian {len(names)} columns x 300, sets",
                              lambda: model.evaluate_sets(points, params, per_set,
                                                          outputs=("mz",)), 1, None, quick))
    return rows


def run(quick: bool = False) -> list[dict]:
    """Benchmark rows (see ``benchmarks/common.py``)."""
    mf61 = load("mf61")
    sizes = (10**3, 10**4, 10**5) if quick else (10**3, 10**4, 10**5, 10**6)
    rows = [_rate_row("MF 6.1 combined, all outputs", mf61, n, TARGET if n == 10**6 else None,
                      quick, note="omega estimated") for n in sizes]
    context = 10**4 if quick else 10**5
    rows.append(_rate_row("MF 6.1 combined, omega given", mf61, context, None, quick,
                          inputs={"omega": 50.0}))
    rows.append(_rate_row("MF 6.1 combined + turn slip", mf61, context, None, quick,
                          turn_slip=True, inputs={"phit": 0.05}))
    rows.append(_rate_row("MF 5.2 combined, all outputs", load("mf52"), context, None, quick))
    rows.append(_rate_row("MF 6.2 combined, all outputs", load("mf62"), context, None, quick,
                          note="secant loaded radius"))
    return rows + overhead_rows(quick)


if __name__ == "__main__":
    if "--overhead" in sys.argv:
        print_table(overhead_rows(quick="--quick" in sys.argv))
    else:
        print_table(run(quick="--quick" in sys.argv))
