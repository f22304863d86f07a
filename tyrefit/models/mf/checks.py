"""Coefficient checks of a Magic Formula parameter set, in the spirit of MFeval's
``coefficientCheck.m``.

The Magic Formula factors must satisfy C > 0, D > 0 and E <= 1 (Pacejka 2012, 4.E11-4.E14,
4.E21-4.E24, 4.E40-4.E44, 4.E51-4.E64) for the curves to keep their shape. They are
evaluated here with the model's own equations (limit checks off, so E is not capped)
over the validity ranges the file declares: 11 loads from FZMIN (1 N if FZMIN <= 0) to
FZMAX, 11 cambers CAMMIN..CAMMAX, 11 pressures PRESMIN..PRESMAX, 11 slips
KPUMIN..KPUMAX and 11 slip angles ALPMIN..ALPMAX, all combinations. As in MFeval the
combined-slip checks are skipped when the combined coefficients were not fitted
(RBX1 = RBX3 = 0, RBY1 = RBY3 = 0). Differences from MFeval: Bt uses the model's
equation (A58), ``1 + QBZ4 gamma + QBZ5 |gamma|`` (``coefficientCheck.m`` has
``2 + QBZ4 + QBZ5 |gamma|``), and the normalisations use LFZO FNOMIN and NOMPRES as the
model does (``coefficientCheck.m``: FNOMIN and INFLPRES).

The file-level sign and range checks (positive divisors, inverted ranges, the ISO-W sign
of the cornering stiffness, items of other dialects) are in :mod:`tyrefit.io.tir_mf_lint`,
which runs these checks too.

Severity: ``error`` when a check fails at the nominal condition (FNOMIN, zero camber,
NOMPRES, slips within the declared ranges and |kappa| <= 1, |alpha| <= 0.35 rad, where
tyre data are usually measured) or Q_RE0 <= 0 leaves the effective rolling radius and
the omega estimate undefined: the model is unusable; ``warning`` when a check fails
only elsewhere in the declared ranges (E factors above 1 are then capped by the limit
checks) or only the deflection and loaded radius are undefined.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from tyrefit.core import Finding
from tyrefit.models.mf.aligning import aligning_factors
from tyrefit.models.mf.conditions import prepare, shared_terms
from tyrefit.models.mf.forces import (
    lateral_base,
    lateral_pure,
    lateral_weight,
    longitudinal_pure,
    longitudinal_weight,
)
from tyrefit.models.mf.model import coefficients
from tyrefit.models.mf.parameters import SPECS
from tyrefit.models.mf.radii import linear_load_term
from tyrefit.params import ParameterSet

GRID_POINTS = 11
"""Values per dimension of the check grid (as coefficientCheck.m)."""
NOMINAL_KAPPA = 1.0
"""Largest |kappa| of the nominal condition [-]."""
NOMINAL_ALPHA = 0.35
"""Largest |alpha| of the nominal condition [rad] (20 degrees)."""


@dataclass(frozen=True)
class _Grid:
    """The check grid and the model quantities evaluated on it."""

    inputs: dict[str, np.ndarray]
    values: dict[str, np.ndarray | float]
    nominal: np.ndarray


@dataclass(frozen=True)
class _Check:
    """One coefficient check: ``value`` must be > 0 (``positive``) or <= 1."""

    name: str
    equation: str
    parameter: str
    positive: bool
    value: Callable[[_Grid], np.ndarray | float]
    needs: tuple[str, ...] = ()
    #: a combined-slip weighting curvature (Exa, Eyk) above 1 bends the weighting
    #: function G (normalised to 1 at zero slip) at large slip but leaves forces
    #: bounded: a warning even at the nominal condition
    soft: bool = False


def _range(lo: float, hi: float) -> np.ndarray:
    return np.linspace(lo, hi, GRID_POINTS)


def shape_factors(P: SimpleNamespace, version: str, fz: np.ndarray, kappa: np.ndarray,
                  alpha: np.ndarray, gamma: np.ndarray, p: np.ndarray,
                  factors: Collection[str] | None = None) -> dict[str, np.ndarray]:
    """The Magic Formula shape factors and slip stiffnesses the checks test, at the
    points ``fz`` [N], ``kappa`` [-], ``alpha`` [rad], ``gamma`` [rad], ``p`` [Pa] (equal
    1-D arrays; speed LONGVL, no turn slip), with the limit checks off and E not capped.

    ``P`` is :func:`tyrefit.models.mf.model.coefficients` of the parameter set. Keys, by
    group: Cx Dx Ex Kxk [N] (pure Fx), Cy Ey Kya [N/rad] (pure Fy), Bt Ct Et (pneumatic
    trail), Bxa Exa Gxa (combined Fx weighting), Byk Eyk Gyk (combined Fy weighting).
    ``factors``: compute only the groups of these keys (default: every group).
    """
    wanted = set(_FACTOR_GROUPS) if factors is None else {
        group for group, keys in _FACTOR_GROUPS.items() if set(keys) & set(factors)}
    zero = np.zeros_like(fz)
    c = prepare(fz, kappa, alpha, gamma, zero, np.full_like(fz, P.LONGVL), p, P,
                limits=False)
    t = shared_terms(c, P, alpha_star=False)
    out: dict[str, np.ndarray] = {}
    if "pure_fx" in wanted:
        lon = longitudinal_pure(c.fz, c.kappa, c.direction, t, P, cap_e=False)
        out.update(Cx=lon.cx, Dx=lon.dx, Ex=lon.ex, Kxk=lon.kxk)
    if wanted & {"pure_fy", "trail", "combined_fy"}:
        lat = lateral_pure(lateral_base(c.fz, t, P, version), t, P, version, cap_e=False)
        if "pure_fy" in wanted:
            out.update(Cy=lat.cy, Ey=lat.ey, Kya=lat.kya)
        if "trail" in wanted:
            af = aligning_factors(c.fz, c.gamma, t, lat, P, cap_e=False)
            out.update(Bt=af.bt, Ct=af.ct, Et=af.et)
        if "combined_fy" in wanted:
            wy = lateral_weight(c.kappa, c.fz, lat.muy, t, P, cap_e=False)
            out.update(Byk=wy.byk, Eyk=wy.eyk, Gyk=wy.gyk)
    if "combined_fx" in wanted:
        lw = longitudinal_weight(c.kappa, t, P, cap_e=False)
        out.update(Bxa=lw.bxa, Exa=lw.exa, Gxa=lw.gxa)
    return out


#: the groups of :func:`shape_factors` (computed together)
_FACTOR_GROUPS = {"pure_fx": ("Cx", "Dx", "Ex", "Kxk"), "pure_fy": ("Cy", "Ey", "Kya"),
                  "trail": ("Bt", "Ct", "Et"), "combined_fx": ("Bxa", "Exa", "Gxa"),
                  "combined_fy": ("Byk", "Eyk", "Gyk")}

def _grid(P: SimpleNamespace, version: str) -> _Grid:
    """All combinations of load, camber, pressure, slip and slip angle in the ranges,
    followed by the slips at the nominal condition (marked in ``nominal``)."""
    fzmin = P.FZMIN if P.FZMIN > 0.0 else 1.0
    slips = (_range(P.KPUMIN, P.KPUMAX), _range(P.ALPMIN, P.ALPMAX))
    axes = np.meshgrid(_range(fzmin, P.FZMAX), _range(P.CAMMIN, P.CAMMAX),
                       _range(P.PRESMIN, P.PRESMAX), *slips, indexing="ij")
    nominal_slips = (_range(max(P.KPUMIN, -NOMINAL_KAPPA), min(P.KPUMAX, NOMINAL_KAPPA)),
                     _range(max(P.ALPMIN, -NOMINAL_ALPHA), min(P.ALPMAX, NOMINAL_ALPHA)))
    nominal_axes = np.meshgrid([P.FNOMIN], [0.0], [P.NOMPRES], *nominal_slips,
                               indexing="ij")
    fz, gamma, p, kappa, alpha = (np.concatenate((a.ravel(), b.ravel()))
                                  for a, b in zip(axes, nominal_axes, strict=True))
    nominal = np.zeros(fz.shape, dtype=bool)
    nominal[axes[0].size:] = True
    values = shape_factors(P, version, fz, kappa, alpha, gamma, p)
    inputs = {"fz": fz, "gamma": gamma, "p": p, "kappa": kappa, "alpha": alpha}
    return _Grid(inputs, values, nominal)


_CHECKS = (
    _Check("Cx", "4.E11", "PCX1", True, lambda g: g.values["Cx"]),
    _Check("Dx", "4.E12", "PDX1", True, lambda g: g.values["Dx"]),
    _Check("Ex", "4.E14", "PEX1", False, lambda g: g.values["Ex"]),
    _Check("Cy", "4.E21", "PCY1", True, lambda g: g.values["Cy"]),
    _Check("Ey", "4.E24", "PEY1", False, lambda g: g.values["Ey"]),
    _Check("Bt", "A58", "QBZ1", True, lambda g: g.values["Bt"]),
    _Check("Ct", "4.E41", "QCZ1", True, lambda g: g.values["Ct"]),
    _Check("Et", "4.E44", "QEZ1", False, lambda g: g.values["Et"]),
    _Check("Bxa", "4.E54", "RBX1", True, lambda g: g.values["Bxa"], ("RBX1", "RBX3")),
    _Check("Exa", "4.E56", "REX1", False, lambda g: g.values["Exa"], ("RBX1", "RBX3"),
           soft=True),
    _Check("Gxa", "4.E51", "RCX1", True, lambda g: g.values["Gxa"], ("RBX1", "RBX3")),
    _Check("Byk", "4.E62", "RBY1", True, lambda g: g.values["Byk"], ("RBY1", "RBY3")),
    _Check("Eyk", "4.E64", "REY1", False, lambda g: g.values["Eyk"], ("RBY1", "RBY3"),
           soft=True),
    _Check("Gyk", "4.E59", "RCY1", True, lambda g: g.values["Gyk"], ("RBY1", "RBY3")),
)

def _worst(grid: _Grid, values: np.ndarray, bad: np.ndarray,
           positive: bool) -> tuple[float, dict[str, float]]:
    """The worst value of the failing points (NaN if undefined) and where it is."""
    failing = values[bad]
    defined = np.isfinite(failing)
    if not defined.any():
        i = int(np.flatnonzero(bad)[0])
        worst = math.nan
    else:
        j = np.argmin(failing[defined]) if positive else np.argmax(failing[defined])
        i = int(np.flatnonzero(bad)[np.flatnonzero(defined)[j]])
        worst = float(values[i])
    return worst, {name: float(axis[i]) for name, axis in grid.inputs.items()}


def _shape_findings(grid: _Grid, P: SimpleNamespace) -> list[Finding]:
    findings = []
    for check in _CHECKS:
        if check.needs and all(getattr(P, name) == 0.0 for name in check.needs):
            continue
        values = np.broadcast_to(np.asarray(check.value(grid), dtype=float),
                                 grid.inputs["fz"].shape)
        bad = ~(values > 0.0) if check.positive else ~(values <= 1.0)
        if not bad.any():
            continue
        condition = "> 0" if check.positive else "<= 1"
        worst, at = _worst(grid, values, bad, check.positive)
        at_nominal = bool(bad[grid.nominal].any())
        where = ("including the nominal condition" if at_nominal
                 else "away from the nominal condition")
        note = "" if check.positive or at_nominal else "; the limit checks cap it at 1"
        if check.soft and at_nominal:
            note = ("; a weighting function, so the forces stay bounded, but its shape at "
                    "large slip is not the one intended")
        findings.append(Finding(
            "error" if at_nominal and not check.soft else "warning",
            f"{check.name} must be {condition} (eq. {check.equation}) but is {worst:.6g} at "
            f"{int(bad.sum())} of {bad.size} points of the declared ranges, {where}{note}",
            parameter=check.parameter,
            details={"check": check.name, "condition": condition, "worst": worst, "at": at,
                     "failing_points": int(bad.sum()), "at_nominal": at_nominal}))
    return findings


def _stiffness_findings(grid: _Grid) -> list[Finding]:
    findings = []
    for name, parameter, equation in (("Kxk", "PKX1", "4.E15"), ("Kya", "PKY1", "4.E25")):
        values = grid.values[name]
        defined = values[np.isfinite(values)]
        details = {"check": name,
                   "min": float(defined.min()) if defined.size else math.nan,
                   "max": float(defined.max()) if defined.size else math.nan}
        zero = (values == 0.0) | ~np.isfinite(values)
        negative = values < 0.0 if name == "Kxk" else np.zeros_like(zero)
        for bad, what in ((zero, "zero or undefined"),
                          (negative, "negative (Fx would oppose the slip)")):
            if bad.any():
                at_nominal = bool(bad[grid.nominal].any())
                findings.append(Finding(
                    "error" if at_nominal else "warning",
                    f"slip stiffness {name} (eq. {equation}) is {what} at {int(bad.sum())} of "
                    f"{bad.size} points of the declared ranges"
                    + (", including the nominal condition" if at_nominal else
                       f", from {grid.inputs['fz'][bad & ~grid.nominal].min():.6g} N"),
                    parameter=parameter, details={**details, "at_nominal": at_nominal}))
    return findings


def _setting_findings(P: SimpleNamespace) -> list[Finding]:
    """Vertical-model settings that leave outputs undefined and that the file-level
    sign and range checks (:mod:`tyrefit.io.tir_mf_lint`) do not cover."""
    if not (P.FNOMIN > 0.0 and math.isfinite(P.FNOMIN)):
        return [Finding(
            "error", f"FNOMIN = {P.FNOMIN:g}: the nominal load must be positive and finite; "
            "every load term (dfz = (Fz - Fz0') / Fz0') is undefined", parameter="FNOMIN")]
    findings = []
    if P.VERTICAL_STIFFNESS > 0.0 and math.isnan(linear_load_term(P)):
        findings.append(Finding(
            "warning", "(VERTICAL_STIFFNESS R0 / FNOMIN)^2 < 4 Q_FZ2: the linear "
            "load-deflection term Q_FZ1 is undefined, and so are the deflection, the loaded "
            "radius and the vertical stiffness (NaN; forces and moments are not affected)",
            parameter="Q_FZ2"))
    if P.Q_RE0 <= 0.0:
        findings.append(Finding(
            "error", "Q_RE0 <= 0: the free radius is not positive, so the effective rolling "
            "radius and the estimated wheel spin are undefined", parameter="Q_RE0"))
    return findings


def check_coefficients(params: ParameterSet, version: str) -> list[Finding]:
    """Check a Magic Formula parameter set of ``version`` (``"52"``, ``"61"``, ``"62"``).

    Returns the findings, errors first; an empty list means every check passed.
    """
    if version not in SPECS:
        raise ValueError(f"unknown Magic Formula version {version!r}")
    P = coefficients(params, SPECS[version])
    findings = _setting_findings(P)
    if any(f.parameter == "FNOMIN" for f in findings):
        return findings  # nothing else can be evaluated
    with np.errstate(all="ignore"):  # degenerate sets give NaN/inf: reported as failures
        grid = _grid(P, version)
    findings += _shape_findings(grid, P) + _stiffness_findings(grid)
    order = {"error": 0, "warning": 1, "info": 2}
    return sorted(findings, key=lambda f: order[f.severity])
