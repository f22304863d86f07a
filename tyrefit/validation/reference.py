"""tyrefit's Magic Formula against MFeval's outputs (``../shared/data/reference/mfeval``).

The one implementation of the agreement rule of the reference README, used by the golden
test and by ``tyrefit validate``. Every file, every point, every column:
``|tyrefit - MFeval| <= 1e-9 max|MFeval column in that file| + 1e-12``, except

* ``re`` and an estimated ``omega``: relative 1e-4 (MFeval stops its omega iteration when
  any point of a call has converged; tyrefit converges every point);
* ``rho``, ``rl``, ``cz``: relative 1e-6. These depend on omega, so they are compared with
  tyrefit evaluated at MFeval's own omega (for a given omega both models agree to the
  full tolerance; with its unconverged estimate MFeval's rho is off by up to ~1e-6 at
  60 m/s);
* ``kya_inst``: not compared (MFeval differentiates between consecutive rows);
* NaN or infinite reference values are not compared (tyrefit must be finite there), and
  neither are ``rho``, ``rl``, ``cz`` where MFeval's Fy is NaN (its radii then come from
  a NaN lateral force).

Each main block of the reference grid was one MFeval call and is one call here; each
``edge`` row was its own call and is here too.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from tyrefit.conventions import GLOSSARY
from tyrefit.core import as_inputs
from tyrefit.errors import InputError, TyrefitError
from tyrefit.io.tir.tir import load_tir
from tyrefit.models import get
from tyrefit.validation.summary import Metric, failed, measured, skipped

#: MFeval output column -> tyrefit output name
COLUMNS = {
    "out_Fx[N]": "fx", "out_Fy[N]": "fy", "out_Fz[N]": "fz", "out_Mx[Nm]": "mx",
    "out_My[Nm]": "my", "out_Mz[Nm]": "mz", "out_kappa[-]": "kappa",
    "out_alpha[rad]": "alpha", "out_gamma[rad]": "gamma", "out_phit[1/m]": "phit",
    "out_Vx[m/s]": "vx", "out_P[Pa]": "p", "out_Re[m]": "re", "out_rho[m]": "rho",
    "out_2a[m]": "contact_length", "out_t[m]": "trail", "out_mux[-]": "mux",
    "out_muy[-]": "muy", "out_omega[rad/s]": "omega", "out_Rl[m]": "rl",
    "out_2b[m]": "contact_width", "out_Mzr[Nm]": "mzr", "out_Cx[N/m]": "cx",
    "out_Cy[N/m]": "cy", "out_Cz[N/m]": "cz", "out_Kya[N/rad]": "kya",
    "out_sigmax[m]": "sigma_x", "out_sigmay[m]": "sigma_y", "out_Kxk[N]": "kxk",
}
#: relative tolerances (the others are absolute: ABSOLUTE · max|reference column|)
RELATIVE = {"re": 1e-4, "omega": 1e-4, "rho": 1e-6, "rl": 1e-6, "cz": 1e-6}
ABSOLUTE = 1e-9
FLOOR = 1e-12
AT_REFERENCE_OMEGA = ("rho", "rl", "cz")
INPUTS = {"fz": "in_Fz[N]", "kappa": "in_kappa[-]", "alpha": "in_alpha[rad]",
          "gamma": "in_gamma[rad]", "phit": "in_phit[1/m]", "vx": "in_Vx[m/s]",
          "p": "in_P[Pa]"}
OMEGA_INPUT = "in_omega[rad/s]"


@dataclass(frozen=True)
class ColumnAgreement:
    """One output column of one reference file.

    ``worst`` is the largest error as a fraction of each point's tolerance (the column
    agrees when it is ≤ 1 and every value is finite); ``max_error`` the largest
    absolute error [SI unit of the column]; ``tolerance`` says which rule applied.
    """

    name: str
    unit: str
    compared: int
    max_error: float
    worst: float
    failing: int
    non_finite: int
    tolerance: str
    worst_row: str = ""

    @property
    def ok(self) -> bool:
        return self.failing == 0 and self.non_finite == 0


@dataclass(frozen=True)
class FileAgreement:
    """Every compared column of one reference file."""

    file: str
    tir: str
    options: dict[str, bool]
    rows: int
    columns: tuple[ColumnAgreement, ...]

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.columns)

    def failures(self) -> list[str]:
        """One line per column that does not agree."""
        out = []
        for c in self.columns:
            if c.non_finite:
                out.append(f"{c.name}: {c.non_finite} non-finite values")
            if c.failing:
                out.append(f"{c.name}: {c.failing} points, worst {c.worst_row}")
        return out

    def summary(self) -> str:
        """Failures, then the worst error of every column (for assertion messages)."""
        lines = [f"{self.file}: " + ("agrees" if self.ok else "; ".join(self.failures()))]
        lines += [f"{c.name}: max err {c.max_error:.3g} ({c.worst:.2g} of tol)"
                  for c in self.columns]
        return "\n".join(lines)


def mfeval_folder(reference: str | Path) -> Path:
    """The MFeval folder under ``reference`` (``reference`` itself if it holds the CSVs,
    else ``reference/mfeval``)."""
    reference = Path(reference)
    return reference if any(reference.glob("*__mode*.csv")) else reference / "mfeval"


def reference_files(reference: str | Path) -> list[Path]:
    """The reference CSV files (sorted; empty when the folder has none)."""
    return sorted(mfeval_folder(reference).glob("*__mode*.csv"))


def tir_for(csv: Path) -> Path:
    """The tyre file a reference file was made from: ``../../tir/<stem before __>.tir``
    relative to the CSV (the layout of ``../shared/data``)."""
    return csv.resolve().parent.parent.parent / "tir" / (csv.name.split("__")[0] + ".tir")


def options_from_name(name: str) -> dict[str, bool]:
    """useMode digits of the file name: limits (1 on / 2 off), alpha-star, turn slip."""
    found = re.search(r"__mode(\d)(\d)(\d)", name)
    if found is None:
        raise InputError(f"'{name}' is not a reference file name (no __modeXYZ)")
    limits, star, turn = found.groups()
    return {"limits": limits == "1", "alpha_star": star == "2", "turn_slip": turn == "2"}


def _calls(frame: pd.DataFrame) -> list[pd.DataFrame]:
    """The rows of each MFeval call: a main block at once, every edge row alone."""
    calls = []
    for block, rows in frame.groupby("block", sort=False):
        if block == "edge":
            calls.extend(rows.iloc[[i]] for i in range(len(rows)))
        else:
            calls.append(rows)
    return calls


def evaluate_reference_inputs(frame: pd.DataFrame, tir: Path, options: dict[str, bool]
                              ) -> dict[str, np.ndarray]:
    """tyrefit's outputs at the reference inputs, call by call as MFeval made them
    (``rho``, ``rl``, ``cz`` at MFeval's omega)."""
    name, params = load_tir(tir)
    model = get(name)
    omega_given = OMEGA_INPUT in frame
    ours = {column: np.full(len(frame), np.nan) for column in COLUMNS.values()}
    for rows in _calls(frame):
        values = {key: rows[column].to_numpy() for key, column in INPUTS.items()}
        given = rows[OMEGA_INPUT].to_numpy() if omega_given else None
        out = model.evaluate(as_inputs(**values, omega=given), params, **options)
        at_ref = model.evaluate(as_inputs(**values, omega=rows["out_omega[rad/s]"].to_numpy()),
                                params, **options)
        where = frame.index.get_indexer(rows.index)
        for column in COLUMNS.values():
            source = at_ref if column in AT_REFERENCE_OMEGA else out
            ours[column][where] = source[column]
    return ours


def compare_file(csv: str | Path, tir: str | Path | None = None) -> FileAgreement:
    """Compare tyrefit with one MFeval reference file (``tir``: default :func:`tir_for`)."""
    csv = Path(csv)
    tir = Path(tir) if tir is not None else tir_for(csv)
    frame = pd.read_csv(csv)
    options = options_from_name(csv.name)
    ours = evaluate_reference_inputs(frame, tir, options)
    omega_given = OMEGA_INPUT in frame
    fy_defined = np.isfinite(frame["out_Fy[N]"].to_numpy())
    columns = []
    for column, name in COLUMNS.items():
        ref = frame[column].to_numpy()
        mine = ours[name]
        compared = np.isfinite(ref)
        if name in AT_REFERENCE_OMEGA:
            compared &= fy_defined
        err = np.abs(mine - ref)
        if name in RELATIVE and not (name == "omega" and omega_given):
            tol = RELATIVE[name] * np.abs(ref) + FLOOR
            rule = f"relative {RELATIVE[name]:g}"
        else:
            scale = float(np.max(np.abs(ref[compared]))) if compared.any() else 0.0
            tol = np.full(ref.shape, ABSOLUTE * scale + FLOOR)
            rule = f"{ABSOLUTE:g}·max|ref| + {FLOOR:g} = {ABSOLUTE * scale + FLOOR:.3g}"
        bad = compared & ~(err <= tol)  # a NaN of ours is bad too
        worst_row = ""
        if bad.any():
            i = np.flatnonzero(bad)[np.argmax(np.nan_to_num(err[bad], nan=np.inf))]
            worst_row = (f"row {frame['row'][i]} ({frame['block'][i]}): {mine[i]!r} vs "
                         f"{ref[i]!r}")
        shown = compared & np.isfinite(err)
        columns.append(ColumnAgreement(
            name=name, unit=GLOSSARY[name].unit, compared=int(compared.sum()),
            max_error=float(np.max(err[shown])) if shown.any() else 0.0,
            worst=float(np.max(err[shown] / tol[shown])) if shown.any() else 0.0,
            failing=int(bad.sum()), non_finite=int((~np.isfinite(mine)).sum()),
            tolerance=rule, worst_row=worst_row))
    return FileAgreement(file=csv.name, tir=tir.name, options=options, rows=len(frame),
                         columns=tuple(columns))


#: one file per Magic Formula version: the reduced reference check of a quick run
QUICK_FILES = ("MagicFormula52_Paramerters__mode111.csv",
               "MagicFormula61_Paramerters__mode111.csv",
               "MagicFormula62_Paramerters__mode111.csv")


def reference_metrics(reference: Path | None, *, quick: bool = False) -> list[Metric]:
    """One gate metric per reference file and column: the worst error as a fraction of
    the tolerance (must be ≤ 1; every value finite), with the largest absolute error in
    the details. Without a reference folder: one skipped metric."""
    title = "Magic Formula agreement with the MFeval reference outputs"
    if reference is None or not reference_files(reference):
        where = f" in {reference}" if reference is not None else ""
        return [skipped("reference/mfeval", "reference", title,
                        f"no reference outputs available{where} (pass --reference DIR, "
                        "the folder holding mfeval/*.csv)", threshold=1.0,
                        unit="of tolerance")]
    metrics = []
    for csv in reference_files(reference):
        stem = csv.stem
        if quick and csv.name not in QUICK_FILES:
            metrics.append(skipped(f"reference/{stem}", "reference", f"{title}: {csv.name}",
                                   "quick run: one file per Magic Formula version",
                                   threshold=1.0, unit="of tolerance"))
            continue
        try:
            agreement = compare_file(csv)
        except TyrefitError as exc:
            metrics.append(failed(f"reference/{stem}", "reference", f"{title}: {csv.name}",
                                  str(exc), threshold=1.0, unit="of tolerance"))
            continue
        for c in agreement.columns:
            metrics.append(measured(
                f"reference/{stem}/{c.name}", "reference", f"{csv.name}: {c.name}",
                c.worst, 1.0, unit="of tolerance", passed=c.ok,
                reason="; ".join(x for x in agreement.failures()
                                 if x.startswith(f"{c.name}:")),
                details={"max_abs_error": c.max_error, "unit": c.unit,
                         "tolerance": c.tolerance, "points": c.compared,
                         "failing_points": c.failing, "non_finite": c.non_finite,
                         "worst": c.worst_row, "tir": agreement.tir,
                         "options": agreement.options}))
    return metrics
