"""Fit benchmarks (issue 6): the full MF 6.1 default plan on a 100 000-sample transient
TTC-like rig file (import, conditioning, every stage) in at most 30 s; a Gim fit in at
most 5 s; a Guo–Xu fit in at most 60 s. Prints the per-stage time split.

Issue 10: the MF 6.1 fit of the bundled sample file (4 658 samples, transient) in at most
8 s, and of a cornering + drive/brake round of about 16 000 samples (the rude round of
``tests/helpers/rude_round.py``: two files, load and pressure drift) in at most 15 s.

Run: ``python benchmarks/bench_fit.py`` (``--rounds``: only the issue-10 rows)
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

# isort: off
from benchmarks.common import print_table, row  # (first: one BLAS thread, before numpy)
import tyrefit
# isort: on
from tyrefit.fit import default_plan
from tyrefit.fit.session import load_fit_data, run_fit
from tyrefit.io.measurements import read_measurements, write_measurements
from tyrefit.rig import find_programme, find_rig, simulate

#: model -> (sample rate giving about 10^5 samples of the full programme, target [s])
CASES = {"mf61": (62.0, 30.0), "gim": (62.0, 5.0), "guo_xu": (62.0, 60.0)}


def _rig_file(model: str, rate: float, folder: Path) -> Path:
    rig = find_rig("flat_track", [f"measurement.sample_rate={rate}"])
    run = simulate(tyrefit.load(model), rig, find_programme("full_characterisation"),
                   mode="transient", seed=11)
    path = folder / f"{model}_full.dat"
    write_measurements(path, run.data, to="ttc", metadata=run.metadata)
    return path


def _timed_fit(name: str, paths: list[Path], target_seconds: float) -> list[dict]:
    """Rows of one ``fit_files``-like run (read, condition, fit every stage) of ``paths``
    with the MF 6.1 default plan and the MF 6.1 default start."""
    from tyrefit.fit.session import fit_measurements

    model = tyrefit.models.get("mf61")
    t0, c0 = time.perf_counter(), time.process_time()
    measurements = [read_measurements(p) for p in paths]
    run = fit_measurements(measurements, model, default_plan(model.name))
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = sum(len(m.data) for m in measurements)
    result = run.result
    headline = ", ".join(f"{m.channel} {m.nrmse_pct:.2f} %" for m in result.headline
                         if m.channel in ("fx", "fy", "mz"))
    rows = [row(f"{name} ({'ok' if result.success else 'FAILED'})", n, seconds,
                "samples/s", n / target_seconds,
                note=f"{seconds:.1f} s wall, {cpu:.1f} s CPU, load "
                f"{os.getloadavg()[0]:.1f} (target {target_seconds:g} s); "
                f"{result.provenance['dynamics']}; all rows: {headline}")]
    for stage in result.stages:
        nrmse = ", ".join(f"{m.channel} {m.nrmse_pct:.2f} %" for m in stage.metrics)
        rows.append(row(f"  {stage.name} (last pass)", n, stage.seconds, "samples/s",
                        note=f"{stage.status}; {nrmse}"))
    return rows


def round_rows(quick: bool = False) -> list[dict]:
    """The bundled sample file and the rude cornering + drive/brake round (issue 10)."""
    from tests.helpers.rude_round import rude_round
    from tyrefit.resources import data_dir

    rows = _timed_fit("fit mf61 bundled sample_round_fsae.dat",
                      [data_dir() / "measurements" / "sample_round_fsae.dat"], 8.0)
    if not quick:
        with tempfile.TemporaryDirectory() as tmp:
            files = rude_round(Path(tmp))
            rows += _timed_fit("fit mf61 rude round (2 files)",
                               [files.cornering, files.drive_brake], 15.0)
    return rows


def run(quick: bool = False) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for model_name, (rate, target) in CASES.items():
            # quick: half the rate (the rig's 8 Hz filter needs a Nyquist rate above it)
            path = _rig_file(model_name, rate / 2 if quick else rate, Path(tmp))
            model = tyrefit.models.get(model_name)
            t0 = time.perf_counter()
            measurement = read_measurements(path)
            prepared = load_fit_data([measurement])
            t1 = time.perf_counter()
            result, _ = run_fit(model, prepared, default_plan(model.name), None)
            t2 = time.perf_counter()
            n = len(measurement.data)
            rows.append(row(f"fit {model_name} full plan ({'ok' if result.success else 'FAILED'})",
                            n, t2 - t0, "samples/s", n / target,
                            note=f"import+conditioning {t1 - t0:.2f} s; "
                            f"{result.provenance['dynamics']}"))
            split: dict[str, float] = {}
            for s in result.stages:
                split[s.name] = split.get(s.name, 0.0) + s.seconds
            for name, seconds in split.items():
                rows.append(row(f"  {model_name} stage {name} (last pass)", n, seconds,
                                "samples/s"))
    return rows


if __name__ == "__main__":
    if "--rounds" in sys.argv:
        print_table(round_rows(quick="--quick" in sys.argv))
    else:
        print_table(run(quick="--quick" in sys.argv) + round_rows(quick="--quick" in sys.argv))
