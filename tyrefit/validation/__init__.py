"""The validation suite behind ``tyrefit validate``: does the whole toolkit still work?

:func:`run_validation` runs the checks and writes ``DIR/index.html`` and
``DIR/summary.json`` (schema in :mod:`tyrefit.validation.summary`):

* ``reference`` — Magic Formula agreement with the MFeval reference outputs, per file
  and column (:mod:`~tyrefit.validation.reference`); skipped without a reference;
* ``closed_loop`` — every fittable model recovered from its own rig data, on the flat
  track (steady and transient) and on a drum (steady), within 1 % NRMSE of peak on
  held-out conditions (:mod:`~tyrefit.validation.closed_loop`);
* ``cross_model`` — MF 6.1 fitted to Gim and Guo–Xu data, Gim to MF data: converged, and
  the error achieved (:mod:`~tyrefit.validation.cross_model`);
* ``drum_limit`` — a drum of radius 1e9 m against the flat track
  (:mod:`~tyrefit.validation.drum_limit`);
* ``speed`` — the benchmark figures of this machine (:mod:`~tyrefit.validation.speed`).

The checks other than ``speed`` run as independent jobs, longest first, in ``jobs``
worker processes; the benchmarks run afterwards, alone, so that the fits do not slow
them down. A quick run (``quick=True``) is the reduced suite — one reference file per
Magic Formula version, the closed loop of the fast models, one cross-model fit, quick
benchmark sizes — and says so everywhere; everything it leaves out is listed as skipped.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import platform
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from tyrefit._version import __version__
from tyrefit.errors import InputError, OutputError
from tyrefit.io.atomic import atomic_path
from tyrefit.validation.summary import GROUPS, SCHEMA_ID, Metric, Summary, failed, skipped

CHECKS = GROUPS
#: where the reference outputs are looked for when none is given (relative to the
#: current folder, the project root in a checkout)
DEFAULT_REFERENCE = Path("..") / "shared" / "data" / "reference"
OUTPUTS = ("index.html", "summary.json")

ProgressFn = Callable[[str], None]


@dataclass(frozen=True)
class Job:
    """One independent check: ``function`` ("module:name") called with ``args`` returns
    a list of metrics. ``cost`` is a rough duration [s], to start the longest first."""

    group: str
    label: str
    function: str
    args: tuple
    cost: float = 1.0
    kwargs: tuple[tuple[str, Any], ...] = ()


def _closed_loop_jobs(quick: bool) -> tuple[list[Job], list[Metric]]:
    from tyrefit.validation.closed_loop import RECOVERY_THRESHOLD, TRUTHS

    cost = {"mf61": 60.0, "guo_xu": 20.0}
    jobs, left_out = [], []
    for model in TRUTHS:
        for rig, mode in (("flat_track", "steady"), ("flat_track", "transient"),
                          ("drum", "steady")):
            key = f"closed_loop/{model}/{rig}/{mode}"
            if quick and (model in cost or (rig, mode) != ("flat_track", "steady")):
                why = "quick run: only the fast models on steady flat-track data"
                label = f"{model} from {mode} {rig.replace('_', ' ')} data"
                left_out += [skipped(key, "closed_loop", f"{label}: held-out NRMSE", why,
                                     threshold=RECOVERY_THRESHOLD, unit="%"),
                             skipped(f"{key}/converged", "closed_loop",
                                     f"{label}: stages that did not converge", why,
                                     threshold=0.0, unit="stages")]
                continue
            weight = cost.get(model, 3.0) * (2.0 if mode == "transient" else 1.0)
            jobs.append(Job("closed_loop", f"{model} {rig} {mode}",
                            "tyrefit.validation.closed_loop:recovery_metrics",
                            (model, rig, mode), weight))
    return jobs, left_out


def _cross_model_jobs(quick: bool) -> tuple[list[Job], list[Metric]]:
    from tyrefit.validation.cross_model import LOOSE_THRESHOLD, PAIRS

    jobs, left_out = [], []
    for truth, model in PAIRS:
        label = f"{model} fitted to {truth} data"
        if quick and model == "mf61":
            key, why = f"cross_model/{truth}-data/{model}", "quick run: no Magic Formula fits"
            left_out += [skipped(f"{key}/converged", "cross_model", label, why,
                                 threshold=0.0, unit="stages"),
                         skipped(f"{key}/held_out_nrmse", "cross_model", label, why,
                                 threshold=LOOSE_THRESHOLD, unit="%", severity="info")]
            continue
        jobs.append(Job("cross_model", label,
                        "tyrefit.validation.cross_model:cross_model_metrics", (truth, model),
                        60.0 if model == "mf61" else 3.0))
    return jobs, left_out


def _drum_limit_jobs() -> list[Job]:
    from tyrefit.validation.drum_limit import LIMIT_MODELS

    return [Job("drum_limit", f"{m} drum limit", "tyrefit.validation.drum_limit:limit_metrics",
                (m,), 4.0) for m in LIMIT_MODELS]


def resolve_reference(reference: str | Path | None) -> Path | None:
    """The reference folder: as given (an error if it does not exist), else
    :data:`DEFAULT_REFERENCE` when it exists, else None (the check is skipped)."""
    if reference is not None:
        path = Path(reference)
        if not path.is_dir():
            raise InputError(f"no such reference folder {path}",
                             hint="pass the folder holding mfeval/*.csv, for example "
                             "../shared/data/reference")
        return path
    return DEFAULT_REFERENCE if DEFAULT_REFERENCE.is_dir() else None


def check_output_folder(out_dir: str | Path, *, overwrite: bool = False) -> Path:
    """Refuse an output folder that cannot be written, and existing outputs that are
    not an earlier validation report (those are replaced) unless ``overwrite``."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out} exists and is not a folder",
                          hint="give a folder for the validation report, e.g. "
                          "reports/validation")
    if not overwrite:
        for name in OUTPUTS:
            if (out / name).exists() and not _earlier_report(out):
                raise OutputError(f"{out / name} exists and is not a tyrefit validation "
                                  "report", hint="pass --overwrite to replace it, or "
                                  "choose another folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create folder {out}: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise OutputError(f"folder {out} is not writable")
    return out


def _earlier_report(out: Path) -> bool:
    try:
        doc = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(doc, dict) and doc.get("schema") == SCHEMA_ID


def run_validation(
    out_dir: str | Path,
    reference: str | Path | None = None,
    *,
    quick: bool = False,
    progress: ProgressFn | None = None,
    checks: Sequence[str] = CHECKS,
    jobs: int = 1,
    overwrite: bool = False,
) -> Summary:
    """Run the ``checks`` and write ``out_dir/index.html`` and ``out_dir/summary.json``.

    ``reference``: the folder of the MFeval reference outputs (see
    :func:`resolve_reference`). ``jobs``: worker processes for the independent checks
    (1 runs them in this process). Returns the :class:`Summary`; its ``exit_code`` is 3
    when a gate metric failed.
    """
    unknown = [c for c in checks if c not in CHECKS]
    if unknown:
        raise InputError(f"unknown check '{unknown[0]}'",
                         hint="checks: " + ", ".join(CHECKS))
    out = check_output_folder(out_dir, overwrite=overwrite)
    ref = resolve_reference(reference)
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    t0 = time.perf_counter()
    say = progress or (lambda _message: None)
    planned: list[Job] = []
    metrics: dict[str, list[Metric]] = {g: [] for g in CHECKS}
    if "reference" in checks:
        planned.append(Job("reference", "MFeval reference",
                           "tyrefit.validation.reference:reference_metrics", (ref,), 8.0,
                           (("quick", quick),)))
    if "closed_loop" in checks:
        found, left_out = _closed_loop_jobs(quick)
        planned += found
        metrics["closed_loop"] += left_out
    if "cross_model" in checks:
        found, left_out = _cross_model_jobs(quick)
        planned += found
        metrics["cross_model"] += left_out
    if "drum_limit" in checks:
        planned += _drum_limit_jobs()
    measured_by_group: dict[str, list[Metric]] = {g: [] for g in CHECKS}
    for job, found in zip(planned, _run_jobs(planned, jobs, say), strict=True):
        measured_by_group[job.group] += found
    for group in CHECKS:
        metrics[group] = measured_by_group[group] + metrics[group]
    if "speed" in checks:
        from tyrefit.validation.speed import speed_metrics

        metrics["speed"] += speed_metrics(quick=quick, progress=say,
                                          elapsed=time.perf_counter() - t0)
    summary = Summary(
        metrics=tuple(m for g in CHECKS for m in metrics[g]), started=started,
        seconds=time.perf_counter() - t0, quick=quick,
        reference=None if ref is None else str(ref), checks=tuple(c for c in CHECKS
                                                                   if c in checks),
        environment={"python": platform.python_version(), "platform": platform.platform(),
                     "machine": platform.machine(), "cpus": os.cpu_count() or 1,
                     "jobs": jobs},
        tyrefit_version=__version__)
    write_outputs(out, summary)
    return summary


def write_outputs(out: Path, summary: Summary) -> list[Path]:
    """Write ``summary.json`` and ``index.html`` into ``out``: both are rendered first,
    then moved into place, so that a failure leaves the earlier report whole."""
    from tyrefit.validation.page import render_page

    texts = {"summary.json": summary.to_json(), "index.html": render_page(summary)}
    with contextlib.ExitStack() as stack:
        temporaries = {name: stack.enter_context(atomic_path(out / name, overwrite=True))
                       for name in OUTPUTS}
        for name, tmp in temporaries.items():
            tmp.write_text(texts[name], encoding="utf-8")
    return [out / name for name in OUTPUTS]


def _run_jobs(planned: list[Job], jobs: int, say: ProgressFn) -> list[list[Metric]]:
    """Every job's metrics, in the order planned (the longest start first)."""
    order = sorted(range(len(planned)), key=lambda i: -planned[i].cost)
    results: list[list[Metric] | None] = [None] * len(planned)
    if jobs <= 1 or len(planned) <= 1:
        for i in order:
            results[i] = _timed(planned[i], say)
        return [r or [] for r in results]
    say(f"running {len(planned)} checks in {jobs} worker processes (longest first)")
    with _single_threaded(), ProcessPoolExecutor(
            max_workers=jobs, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(run_job, planned[i]): i for i in order}
        for future in as_completed(futures):
            i = futures[future]
            try:
                found, seconds = future.result()
            except Exception as exc:  # a worker that died: the check failed to run
                found, seconds = [_crashed(planned[i], exc)], 0.0
            results[i] = found
            say(_done(planned[i], found, seconds))
    return [r or [] for r in results]


def _timed(job: Job, say: ProgressFn) -> list[Metric]:
    say(f"{job.group}: {job.label} ...")
    found, seconds = run_job(job)
    say(_done(job, found, seconds))
    return found


def run_job(job: Job) -> tuple[list[Metric], float]:
    """Run one job (in a worker process or here); an error becomes a failed metric."""
    t0 = time.perf_counter()
    module, _, name = job.function.partition(":")
    function = getattr(importlib.import_module(module), name)
    try:
        found = function(*job.args, **dict(job.kwargs))
    except Exception as exc:  # a check that breaks is reported, not raised
        found = [_crashed(job, exc)]
    return found, time.perf_counter() - t0


def _crashed(job: Job, exc: BaseException) -> Metric:
    key = f"{job.group}/" + "/".join(str(a) for a in job.args if isinstance(a, str))
    return failed(key.rstrip("/") or job.group, job.group, job.label,
                  f"the check could not run: {type(exc).__name__}: {exc}")


def _done(job: Job, found: list[Metric], seconds: float) -> str:
    states = ", ".join(sorted({m.status for m in found})) or "no metrics"
    return f"{job.group}: {job.label} done in {seconds:.0f} s ({states})"


@contextlib.contextmanager
def _single_threaded() -> Iterator[None]:
    """Worker processes inherit single-threaded BLAS (one fit per core)."""
    names = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    saved = {n: os.environ.get(n) for n in names}
    for n in names:
        os.environ.setdefault(n, "1")
    try:
        yield
    finally:
        for n, value in saved.items():
            if value is None:
                os.environ.pop(n, None)
            else:
                os.environ[n] = value


def default_jobs() -> int:
    """Worker processes for a full run: two, or one on a single core."""
    return max(1, min(2, os.cpu_count() or 1))


__all__ = ["CHECKS", "Summary", "check_output_folder", "default_jobs", "resolve_reference",
           "run_validation"]
