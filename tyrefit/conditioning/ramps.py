"""Vertical stiffness and free radius from the spring-rate ramps.

A spring-rate test ramps the load at zero slip (``spring_rate`` segments of
:mod:`~tyrefit.conditioning.segments`) while the rig records the loaded radius RL. Over
those rows the loaded radius is fitted by least squares against the load,
``rl = r0 + b·Fz`` (``+ c·Fz²`` when the quadratic term is significant: more than three
standard errors and a residual at least 5 % smaller), so that

* the free radius is ``r0``, the loaded radius extrapolated to Fz = 0 [m], and
* the vertical stiffness is ``-1 / b``, the slope dFz/d(deflection) at zero deflection
  [N/m] (the ``VERTICAL_STIFFNESS`` of a Magic Formula file, whose ``Q_FZ2`` is the
  quadratic term).

Uncertainties are the least-squares standard errors (the stiffness's by the delta
method). The load is the regressor because the rig controls it and its relative noise is
the smaller of the two.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from tyrefit.conditioning import ConditionedData

#: fewest rows a spring-rate fit needs
MIN_ROWS = 20


@dataclass(frozen=True)
class SpringRate:
    """The vertical behaviour fitted on the spring-rate ramps (SI units).

    ``stiffness`` [N/m] (dFz/dρ at ρ = 0) and ``free_radius`` [m] (RL at Fz = 0), each
    with its standard error (``*_se``); ``n`` rows; ``fz_range`` [N]; ``residual``: RMS
    of the RL residual [m]; ``model``: ``linear`` or ``quadratic``; ``segments``: ids.
    """

    stiffness: float
    stiffness_se: float
    free_radius: float
    free_radius_se: float
    n: int
    fz_range: tuple[float, float]
    residual: float
    model: str
    segments: tuple[int, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        """Plain values for JSON."""
        return {"stiffness": self.stiffness, "stiffness_se": self.stiffness_se,
                "free_radius": self.free_radius, "free_radius_se": self.free_radius_se,
                "n": self.n, "fz_range": list(self.fz_range), "residual": self.residual,
                "model": self.model, "segments": list(self.segments)}

    def describe(self) -> str:
        """One line: stiffness, free radius, and what they come from."""
        return (f"vertical stiffness {self.stiffness / 1e3:.1f} ± "
                f"{self.stiffness_se / 1e3:.1f} kN/m, free radius "
                f"{self.free_radius * 1e3:.2f} ± {self.free_radius_se * 1e3:.2f} mm "
                f"(spring-rate ramps: {self.n} rows, fz {self.fz_range[0]:.0f}.."
                f"{self.fz_range[1]:.0f} N, {self.model} fit, RL residual "
                f"{self.residual * 1e3:.3f} mm RMS)")


def fit_spring_rate(fz: np.ndarray, rl: np.ndarray,
                    segments: tuple[int, ...] = ()) -> SpringRate | None:
    """Fit ``rl`` [m] against ``fz`` [N] (see the module doc); None with fewer than
    :data:`MIN_ROWS` finite rows, a load range under 10 % of the largest load, or a
    radius that does not fall with the load."""
    fz, rl = np.asarray(fz, dtype=np.float64), np.asarray(rl, dtype=np.float64)
    ok = np.isfinite(fz) & np.isfinite(rl)
    fz, rl = fz[ok], rl[ok]
    if fz.size < MIN_ROWS or np.ptp(fz) < 0.1 * np.max(np.abs(fz)):
        return None
    scale = float(np.max(np.abs(fz)))
    f = fz / scale
    linear = _lstsq(np.column_stack([np.ones_like(f), f]), rl)
    quadratic = _lstsq(np.column_stack([np.ones_like(f), f, f * f]), rl)
    use_quadratic = (abs(quadratic[0][2]) > 3.0 * quadratic[1][2]
                     and quadratic[2] < 0.95 * linear[2])
    coef, se, rms = quadratic if use_quadratic else linear
    slope, slope_se = coef[1] / scale, se[1] / scale
    if not slope < 0.0:
        return None
    return SpringRate(stiffness=-1.0 / slope, stiffness_se=slope_se / slope ** 2,
                      free_radius=float(coef[0]), free_radius_se=float(se[0]),
                      n=int(fz.size), fz_range=(float(fz.min()), float(fz.max())),
                      residual=rms, model="quadratic" if use_quadratic else "linear",
                      segments=tuple(int(s) for s in segments))


def spring_rate(conditioned: ConditionedData) -> SpringRate | None:
    """The :class:`SpringRate` of the ``spring_rate`` rows of ``conditioned`` (None
    without such rows, without an ``rl`` channel, or if the fit is not possible)."""
    data = conditioned.data
    if "rl" not in data.columns or "fz" not in data.columns:
        return None
    rows = data.loc[data["segment_class"] == "spring_rate"]
    if rows.empty:
        return None
    ids = tuple(sorted(int(s) for s in rows["segment"].unique()))
    return fit_spring_rate(rows["fz"].to_numpy(), rows["rl"].to_numpy(), ids)


def _lstsq(design: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Coefficients, their standard errors, and the RMS residual."""
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    residual = y - design @ coef
    dof = max(1, y.size - design.shape[1])
    variance = float(residual @ residual) / dof
    covariance = variance * np.linalg.pinv(design.T @ design)
    return coef, np.sqrt(np.diag(covariance)), float(np.sqrt(np.mean(residual ** 2)))
