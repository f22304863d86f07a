"""Fitted parameters that stay valid: shape-factor penalties during a fit, and the checks
``tyrefit check`` runs, applied to the fitted parameters before a file is written.

:func:`stage_penalty` gives a Magic Formula stage that fits shape factors a function of
the parameters returning penalty residuals, appended to the stage's residuals, that keep
C > 0, D > 0, E <= 1 and the slip stiffnesses' signs (the conditions of
:mod:`tyrefit.models.mf.checks`) on a small fixed grid around the stage's data:

- the data's range: loads 0.5 to 1.0 times the stage's load range (:data:`LOAD_MARGIN`),
  the cambers and pressures of the data (and zero camber), at slips zero and the data's
  largest |kappa| / |alpha|, both signs;
- the nominal condition (FNOMIN, zero camber, NOMPRES), where ``tyrefit check`` grades a
  failure as an error, at those slips and the checks' nominal limits (|kappa| <= 1,
  |alpha| <= 0.35 rad);
- a combined stage takes every pair of slip ratio and slip angle.

Each condition is tested with a small safety margin (:data:`CONDITIONS`), so that the
little violation a penalised optimum keeps still passes the check. A violation ``v`` of a
dimensionless factor (C, E, B, G; D, Kxk and Kya divided by Fz) at every grid point
costs as much as a fit error of ``v`` (fraction of the channel's peak, the stage's
residual scale) at every fitted point: E = 1.05 everywhere weighs like a 5 % fit error.

:func:`check_fitted` runs the model's own checks on a parameter set: for the Magic
Formula :func:`tyrefit.io.tir.mf_lint.lint` (what ``tyrefit check`` runs on a ``.tir``);
for other models their ``traits.checks`` where they have them, and whether the model
evaluates the parameters at all (cross-parameter rules such as Gim's CARCASS_RADIUS <
UNLOADED_RADIUS).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pandas as pd

from tyrefit.core import Finding, TyreModel, as_inputs
from tyrefit.errors import ParameterError
from tyrefit.params import ParameterSet

#: the stage's load range is widened to [0.5 min, 1.0 max] for the penalty grid (the
#: written file keeps FZMAX = 1.3 max, where ``tyrefit check`` only warns)
LOAD_MARGIN = (0.5, 1.0)
#: loads of the penalty grid
LOAD_POINTS = 5
#: smallest data slip extents of the penalty grid: |kappa| [-], |alpha| [rad]
MIN_DATA_SLIP = {"kappa": 0.02, "alpha": math.radians(2.0)}
#: cambers [rad] / pressures [Pa] closer than this count as one grid value
SAME_CAMBER = math.radians(0.1)
SAME_PRESSURE = 1000.0
#: violation given to a factor that is undefined (NaN) at a grid point, and the largest
#: violation counted (keeps the residuals finite)
UNDEFINED_VIOLATION = 1.0
MAX_VIOLATION = 1.0e6


@dataclass(frozen=True)
class Condition:
    """A shape-factor condition: ``value / Fz`` (``per_load``) times ``sign`` must be
    >= ``margin`` (``positive``), or ``value`` <= 1 - ``margin``."""

    factor: str
    channel: str
    positive: bool
    margin: float
    per_load: bool = False
    keep_sign: bool = False

    def violation(self, value: np.ndarray, fz: np.ndarray, sign: float) -> np.ndarray:
        """How far each point is from the condition (0 where it holds) [-]."""
        x = value / fz if self.per_load else value
        if self.keep_sign:
            x = sign * x
        v = self.margin - x if self.positive else x - (1.0 - self.margin)
        v = np.where(np.isfinite(v), v, UNDEFINED_VIOLATION)
        return np.clip(v, 0.0, MAX_VIOLATION)


#: the conditions of :mod:`tyrefit.models.mf.checks` with their safety margins; Kya
#: keeps the sign the data show (ISO-W: negative)
CONDITIONS = {c.factor: c for c in (
    Condition("Cx", "fx", True, 0.05),
    Condition("Dx", "fx", True, 0.01, per_load=True),
    Condition("Ex", "fx", False, 0.01),
    Condition("Kxk", "fx", True, 0.1, per_load=True),
    Condition("Cy", "fy", True, 0.05),
    Condition("Ey", "fy", False, 0.01),
    Condition("Kya", "fy", True, 0.1, per_load=True, keep_sign=True),
    Condition("Bxa", "fx", True, 0.05),
    Condition("Exa", "fx", False, 0.01),
    Condition("Gxa", "fx", True, 0.01),
    Condition("Byk", "fy", True, 0.05),
    Condition("Eyk", "fy", False, 0.01),
    Condition("Gyk", "fy", True, 0.01),
    Condition("Bt", "mz", True, 0.05),
    Condition("Ct", "mz", True, 0.05),
    Condition("Et", "mz", False, 0.01),
)}

_TRAIL = ("Bt", "Ct", "Et")
#: Magic Formula stage name -> the factors its parameters shape, and the slips its grid
#: spans
STAGE_FACTORS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "fx0": (("Cx", "Dx", "Ex", "Kxk"), ("kappa",)),
    "fy0": (("Cy", "Ey", "Kya"), ("alpha",)),
    "fx_combined": (("Gxa", "Bxa", "Exa"), ("kappa", "alpha")),
    "fy_combined": (("Gyk", "Byk", "Eyk"), ("kappa", "alpha")),
    "mz0_core": (_TRAIL, ("alpha",)),
    "mz0": (_TRAIL, ("alpha",)),
    "mz_combined": (_TRAIL, ("kappa", "alpha")),
}

#: penalty weights of a refit from a fit that violates the conditions, in order (on the
#: bundled FSAE sample's fx0 stage: Fx NRMSE 1.9 % this way, 16 % in one step at weight 1
#: from the violating fit, 2.5 % from the start values; 0.87 % without the conditions)
CONTINUATION = (0.03, 0.1, 0.3, 1.0)

def mf_version(model: TyreModel) -> str | None:
    """``"52"``, ``"61"`` or ``"62"`` for a Magic Formula model, else None."""
    from tyrefit.io.tir.mf import is_mf_model

    return model.name.lower().removeprefix("mf") if is_mf_model(model.name) else None


def stage_penalty(model: TyreModel, stage_name: str, channels: tuple[str, ...],
                  rows: pd.DataFrame, *, weight: float = 1.0) -> StagePenalty | None:
    """Penalty residuals keeping the shape factors that stage ``stage_name`` fits valid
    around the data ``rows`` (glossary columns, ISO-W, SI), or None for a stage or model
    without such factors (see the module docstring for the grid and the scaling).

    The returned function maps a parameter set to a finite 1-D array (zeros where every
    condition holds, of fixed length), to be appended to the stage's residual vector.
    ``weight`` multiplies the scaling (1: a violation weighs like the same fit error);
    refitting from a fit that violates the conditions badly, raise it in steps
    (:data:`CONTINUATION`), each fit starting from the previous one: one step at full
    weight from there trades the fit for the conditions.
    """
    version = mf_version(model)
    entry = STAGE_FACTORS.get(stage_name)
    if version is None or entry is None or rows.empty or "fz" not in rows:
        return None
    factors, slips = entry
    conditions = [CONDITIONS[f] for f in factors if CONDITIONS[f].channel in channels]
    if not conditions:
        return None
    from tyrefit.models.mf.checks import NOMINAL_ALPHA, NOMINAL_KAPPA

    limits = {"kappa": NOMINAL_KAPPA, "alpha": NOMINAL_ALPHA}
    near = _slip_grid(rows, slips, None)       # the data's loads, cambers, pressures
    far = _slip_grid(rows, slips, limits)      # the nominal condition (check: errors)
    conditions_grid = np.meshgrid(_loads(rows), _levels(rows, "gamma", SAME_CAMBER, (0.0,)),
                                  _levels(rows, "p", SAME_PRESSURE, ()), indexing="ij")
    held = [a.ravel() for a in conditions_grid]
    n_points = held[0].size * near[0].size + far[0].size
    return StagePenalty(version, conditions, held, near, far,
                        weight * math.sqrt(len(rows) / n_points),
                        _cornering_sign(rows) if any(c.keep_sign for c in conditions)
                        else -1.0)


class StagePenalty:
    """The penalty residuals of :func:`stage_penalty`: called with a parameter set, a
    finite 1-D array; :meth:`sets` gives those of several parameter sets in one
    vectorised evaluation."""

    def __init__(self, version: str, conditions: list[Condition], held: list[np.ndarray],
                 near: tuple[np.ndarray, np.ndarray], far: tuple[np.ndarray, np.ndarray],
                 scale: float, sign: float) -> None:
        from tyrefit.models.mf.parameters import SPECS

        self.version, self.conditions = version, conditions
        self.spec = SPECS[version]
        self.held, self.n_near, self.n_far = held, near[0].size, far[0].size
        self.scale, self.sign = scale, sign
        n_held = held[0].size
        self.kappa = np.concatenate([np.tile(near[0], n_held), far[0]])
        self.alpha = np.concatenate([np.tile(near[1], n_held), far[1]])
        self.names = [c.factor for c in conditions]

    def __call__(self, params: ParameterSet) -> np.ndarray:
        return self.sets(params, {})[0]

    def sets(self, params: ParameterSet, varied: Mapping[str, np.ndarray]) -> np.ndarray:
        """Penalty residuals (rows) of ``params`` with the parameters ``varied`` given
        per set (1-D arrays of one length ``k``): ``k`` x the length of one set's
        residuals (one row when nothing varies)."""
        from tyrefit.models.mf.checks import shape_factors
        from tyrefit.models.mf.model import coefficients

        P = coefficients(params, self.spec)
        count = len(next(iter(varied.values()))) if varied else 1
        n = self.kappa.size
        fz_held, gamma_held, p_held = self.held
        if not np.all(np.isfinite(p_held)):
            p_held = np.full(fz_held.size, P.NOMPRES)
        fz = np.concatenate([np.repeat(fz_held, self.n_near), np.full(self.n_far, P.FNOMIN)])
        gamma = np.concatenate([np.repeat(gamma_held, self.n_near), np.zeros(self.n_far)])
        p = np.concatenate([np.repeat(p_held, self.n_near), np.full(self.n_far, P.NOMPRES)])
        kappa, alpha = self.kappa, self.alpha
        if varied:
            P = SimpleNamespace(**{**vars(P), **{
                (self.spec[k].name if k in self.spec else k):
                    np.repeat(np.asarray(v, dtype=float), n) for k, v in varied.items()}})
            fz, kappa, alpha, gamma, p = (np.tile(a, count)
                                          for a in (fz, kappa, alpha, gamma, p))
        with np.errstate(all="ignore"):
            values = shape_factors(P, self.version, fz, kappa, alpha, gamma, p, self.names)
            out = np.concatenate([c.violation(np.asarray(values[c.factor], dtype=float)
                                              * np.ones_like(fz), fz, self.sign
                                              ).reshape(count, n)
                                  for c in self.conditions], axis=1)
        return self.scale * out


def _slip_grid(rows: pd.DataFrame, slips: tuple[str, ...],
               limits: dict[str, float] | None) -> tuple[np.ndarray, np.ndarray]:
    """Every pair of slip ratio and slip angle of the penalty grid (kappa, alpha): up to
    the data's extent, and to the checks' nominal limits when ``limits`` are given."""
    axes = {name: _slip_axis(rows, name, (limits or {}).get(name)) if name in slips
            else np.zeros(1) for name in ("kappa", "alpha")}
    kappa, alpha = np.meshgrid(axes["kappa"], axes["alpha"], indexing="ij")
    return kappa.ravel(), alpha.ravel()


def _slip_axis(rows: pd.DataFrame, name: str, limit: float | None) -> np.ndarray:
    """Zero and both signs of the data's largest |slip| (the combined weighting factors
    Bxa, Byk peak at zero of the other slip), and of the checks' nominal ``limit`` when
    given."""
    extent = MIN_DATA_SLIP[name]
    if name in rows:
        x = np.abs(rows[name].to_numpy(dtype=float))
        x = x[np.isfinite(x)]
        if x.size:
            extent = max(extent, float(x.max()))
    if limit is None:
        return np.array([-extent, 0.0, extent])
    far = max(limit, extent)
    return np.array([-far, -extent, 0.0, extent, far])


def _loads(rows: pd.DataFrame) -> np.ndarray:
    fz = rows["fz"].to_numpy(dtype=float)
    fz = fz[np.isfinite(fz) & (fz > 0.0)]
    if not fz.size:
        return np.array([1.0])
    hi = LOAD_MARGIN[1] * float(fz.max())
    lo = max(LOAD_MARGIN[0] * float(fz.min()), 0.05 * hi)
    return np.linspace(lo, hi, LOAD_POINTS)


def _levels(rows: pd.DataFrame, name: str, same: float, extra: tuple[float, ...]
            ) -> np.ndarray:
    """The smallest and largest value of ``name`` in ``rows`` and ``extra``, merged when
    closer than ``same``; NaN when the rows do not have the channel (the nominal value
    is then used)."""
    values = list(extra)
    if name in rows:
        x = rows[name].to_numpy(dtype=float)
        x = x[np.isfinite(x)]
        if x.size:
            values += [float(x.min()), float(x.max())]
    if not values:
        return np.array([np.nan])
    values.sort()
    kept = [values[0]]
    for v in values[1:]:
        if v - kept[-1] > same:
            kept.append(v)
    return np.array(kept)


def _cornering_sign(rows: pd.DataFrame) -> float:
    """The sign of dFy/dalpha the data show near zero slip angle (-1 in ISO-W, and when
    the data do not tell)."""
    if "alpha" not in rows or "fy" not in rows:
        return -1.0
    alpha = rows["alpha"].to_numpy(dtype=float)
    fy = rows["fy"].to_numpy(dtype=float)
    near = np.isfinite(alpha) & np.isfinite(fy) & (np.abs(alpha) <= MIN_DATA_SLIP["alpha"])
    if near.sum() < 3 or np.ptp(alpha[near]) <= 0.0:
        return -1.0
    slope = np.polyfit(alpha[near], fy[near], 1)[0]
    return 1.0 if slope > 0 else -1.0


def check_fitted(model: TyreModel, params: ParameterSet) -> list[Finding]:
    """The findings ``tyrefit check`` would report for ``params`` of ``model`` written to a
    file (model checks only: no parse, unit or default notes), errors first.

    Magic Formula: :func:`tyrefit.io.tir.mf_lint.lint` (signs, ranges, C > 0, D > 0,
    E <= 1 over the declared ranges, slip stiffnesses). Other models: their
    ``traits.checks`` if they have them, and an error when the model refuses to evaluate
    the parameters at its neutral inputs.
    """
    if mf_version(model) is not None:
        from tyrefit.io.tir import mf_lint as tir_mf_lint

        found = tir_mf_lint.lint(params, model.name)
    else:
        check = model.traits.checks
        found = list(check(params)) if check is not None else []
        try:
            model.evaluate(as_inputs(model.neutral_inputs(params)), params)
        except ParameterError as exc:
            found.append(Finding("error", f"{model.name} refuses the parameters: {exc.message}",
                                 details={"hint": exc.hint} if exc.hint else {}))
    order = {"error": 0, "warning": 1, "info": 2}
    return sorted(found, key=lambda f: order.get(f.severity, 3))
