"""Measurement I/O benchmark.

* import + condition a 10^6-row TTC-like file (lab precision, 7 significant digits):
  target at most 5 s, i.e. at least 2·10^5 rows/s; the same for a raw lab run (the
  consortium round with lab realism: ripple, drift, gaps, repeated stamps, warm-up and
  spring-rate ramps; issue 11's target);
* read a 10^7-row native Parquet file: target at least 5·10^6 rows/s;
* peak memory of each, as the growth of the peak resident set (``VmHWM`` of
  ``/proc/self/status``, else ``ru_maxrss``) over the resident set after the imports,
  relative to the in-memory size of the data read: target
  at most 3×. Each measurement runs in a fresh single-threaded child process (pyarrow
  CPU and I/O pools set to one thread), best of ``repeat`` runs.

Files are generated in a temporary folder from the synthetic programme of
``tests/helpers/synthetic_runs.py``. Run ``python -m benchmarks.bench_io`` from the
project root (``--quick`` for 10^5 / 10^6 rows).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from benchmarks.common import print_table, row

ROOT = Path(__file__).resolve().parents[1]

_CHILD = r"""
import json, resource, sys, time
import pyarrow, pyarrow.parquet
pyarrow.set_cpu_count(1)
pyarrow.set_io_thread_count(1)
import tyrefit.io.native, tyrefit.io.ttc
from tyrefit.conditioning import condition
from tyrefit.io.measurements import read_measurements


def memory(key):
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


kind, path, warm = sys.argv[1], sys.argv[2], sys.argv[3]
warm_up = read_measurements(warm)   # first-call costs (lazy imports) are not the rate
if kind == "ttc":
    condition(warm_up)
del warm_up
base = memory("VmRSS")
start = time.perf_counter()
measurement = read_measurements(path)
if kind == "ttc":
    conditioned = condition(measurement)
seconds = time.perf_counter() - start
peak = memory("VmHWM")
size = int(measurement.data.memory_usage(deep=True).sum())
print(json.dumps({"seconds": seconds, "growth": peak - base, "size": size,
                  "rows": len(measurement)}))
"""


def _synthetic(n_rows: int) -> pd.DataFrame:
    sys.path.insert(0, str(ROOT / "tests"))
    from helpers.synthetic_runs import DEG, RunSpec, synthetic_run

    spec = RunSpec(loads=(1500.0, 3000.0, 4500.0, 6000.0, 7500.0, 9000.0),
                   cambers=(0.0, 2 * DEG, 4 * DEG), pressures=(1.8e5, 2.2e5, 2.6e5),
                   speeds=(30 / 3.6, 60 / 3.6, 90 / 3.6), combined_alphas=(3 * DEG, 6 * DEG))
    data = synthetic_run(spec).data
    repeats = -(-n_rows // len(data))
    if repeats > 1:
        span = float(data["t"].iloc[-1]) + 0.01
        data = pd.concat([data.assign(t=data["t"] + k * span) for k in range(repeats)],
                         ignore_index=True)
    return data.iloc[:n_rows].reset_index(drop=True)


def _raw(n_rows: int) -> pd.DataFrame:
    """A raw lab run (the consortium round with lab realism, 50 Hz: ripple, drift, gaps,
    repeated stamps, warm-up and spring-rate ramps) repeated to ``n_rows`` rows."""
    from tyrefit.resources import tyres_dir
    from tyrefit.rig import find_programme, find_rig, simulate
    from tyrefit.tyre import load

    rig = find_rig("flat_track", ["measurement.realism=lab", "measurement.sample_rate=50"])
    run = simulate(load(tyres_dir() / "mf61_fsae_defaults.tir"), rig,
                   find_programme("consortium_round"), seed=3)
    data = run.data
    repeats = -(-n_rows // len(data))
    span = float(data["t"].iloc[-1]) + 5.0
    data = pd.concat([data.assign(t=data["t"] + k * span) for k in range(repeats)],
                     ignore_index=True)
    return data.iloc[:n_rows].reset_index(drop=True)


def _child(kind: str, path: Path, warm: Path, repeat: int) -> dict:
    best: dict | None = None
    for _ in range(repeat):
        out = subprocess.run([sys.executable, "-c", _CHILD, kind, str(path), str(warm)],
                             check=True, capture_output=True, text=True, cwd=ROOT)
        result = json.loads(out.stdout.strip().splitlines()[-1])
        if best is None or result["seconds"] < best["seconds"]:
            best = {**result, "growth": max(result["growth"], (best or result)["growth"])}
    assert best is not None
    return best


def run(quick: bool = False) -> list[dict]:
    """Both figures and the peak memory of each (see the module docstring)."""
    from tyrefit.io.measurements import Measurement, write_measurements

    n_ttc, n_parquet = (10**5, 10**6) if quick else (10**6, 10**7)
    repeat = 2 if quick else 3
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        ttc, warm = Path(tmp) / "run.dat", Path(tmp) / "warm.dat"
        data = _synthetic(n_ttc)
        write_measurements(ttc, Measurement(data=data), to="ttc", precision=7)
        write_measurements(warm, Measurement(data=data.iloc[:20000]), to="ttc", precision=7)
        del data
        result = _child("ttc", ttc, warm, repeat)
        rows.append(_rows("TTC-like import + condition", result, n_ttc,
                          target_rate=n_ttc / 5.0, what=f"<= 5 s for {n_ttc:.0e} rows"))
        ttc.unlink()
        raw = _raw(n_ttc)
        write_measurements(ttc, Measurement(data=raw), to="ttc", precision=6)
        write_measurements(warm, Measurement(data=raw.iloc[:20000]), to="ttc", precision=6,
                           overwrite=True)
        del raw
        result = _child("ttc", ttc, warm, repeat)
        rows.append(_rows("raw lab run (lab realism) import + condition", result, n_ttc,
                          target_rate=n_ttc / 5.0, what=f"<= 5 s for {n_ttc:.0e} rows"))
        ttc.unlink()
        parquet, warm = Path(tmp) / "run.parquet", Path(tmp) / "warm.parquet"
        frame = _synthetic(n_parquet)
        write_measurements(parquet, Measurement(data=frame))
        write_measurements(warm, Measurement(data=frame.iloc[:20000]))
        del frame
        result = _child("parquet", parquet, warm, repeat)
        rows.append(_rows("native Parquet read", result, n_parquet, target_rate=5e6,
                          what=">= 5e6 rows/s"))
    return [r for pair in rows for r in pair]


def _rows(name: str, result: dict, n: int, *, target_rate: float, what: str) -> list[dict]:
    ratio = result["growth"] / result["size"]
    speed = row(name, n, result["seconds"], unit="rows/s", target=target_rate,
                note=f"{result['seconds']:.2f} s; target {what}")
    memory = row(f"{name}: peak memory / data size", n, result["seconds"], unit="rows/s",
                 note=f"peak growth {result['growth'] / 1e6:.0f} MB = {ratio:.2f}x the "
                 f"{result['size'] / 1e6:.0f} MB of data; target <= 3x "
                 f"{'ok' if ratio <= 3 else 'MISSED'}")
    memory["peak_ratio"] = float(np.round(ratio, 3))
    return [speed, memory]


if __name__ == "__main__":
    print_table(run(quick="--quick" in sys.argv))
