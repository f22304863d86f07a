"""The implicit carcass feedback of the Guo–Xu model (guo_xu.md §5, §7, §8 step 6).

Carcass deflections follow from the forces they produce: lateral translation
``y0 = Fy/K_cy``, longitudinal translation ``x_c = Fx/K_cx``, twist ``θ = Mz/K_cθ``, in-plane
bending ``(Fy/K_cb)(1 − u²)`` and effective camber ``sin γ_c = sin γ + cos γ Fy/K_cγ``.

``y0`` and ``x_c`` only move lever arms, so they enter ``Mz`` explicitly
(``Mz = Mz_core − Fx·Fy/K_cy + Fx·Fy/K_cx``) and are never iterated. The implicit state is the
twist moment ``Mz`` (if ``K_cθ`` is finite) and the lateral force ``Fy`` (if ``K_cb`` or
``K_cγ`` is finite): one or two unknowns per point, solved with a vectorised quasi-Newton
iteration with a bounded number of patch evaluations:

* start from the full-adhesion closed form of §7, saturated like a parabolic brush, with
  the matching Jacobian;
* secant (one unknown) or Broyden (two unknowns) updates;
* safeguards in the spirit of the relaxed iterations of Liu et al. 2022 (sources.md C17):
  a step that does not lower the residual is halved; with one unknown the residual is
  bracketed once it changes sign (steps leaving the bracket become bisection) and a
  growing search looks for the sign change when halving stalls; with two unknowns
  repeated rejections restart Broyden from an under-relaxed fixed-point step.

Converged points leave the working set; the others are reported (``converged`` False) with
the forces of their last accepted state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tyrefit.models.guo_xu_patch import PatchPoints, PatchSettings, patch_forces

#: step halvings before a step is accepted anyway
_MAX_HALVINGS = 6
#: under-relaxation of the fixed-point step that restarts a failed Broyden iteration
_RELAX = 0.5
#: consecutive rejections after which a two-unknown Broyden iteration restarts
_RESTART_AFTER = 4
#: largest quasi-Newton step of a scaled state (|ΔFy|/Fz, |ΔMz|/(Fz a))
_MAX_STEP = 0.5
#: scaled bracket width below which a scalar iteration stops (no fixed point inside)
_BRACKET_TOL = 1e-13


@dataclass(frozen=True)
class Carcass:
    """Carcass compliances (0 = rigid): ``kcy_inv`` [m/N], ``kcth_inv`` [rad/(N·m)],
    ``kcx_inv`` [m/N] (0 also when ``xc_moment`` is off), ``kcb_inv`` [m/N],
    ``kcg_inv`` [rad/N]."""

    kcy_inv: float
    kcth_inv: float
    kcx_inv: float
    kcb_inv: float
    kcg_inv: float

    @property
    def unknowns(self) -> tuple[str, ...]:
        """The implicit state: ``"fy"`` (bending/camber feedback), ``"mz"`` (twist)."""
        out = ()
        if self.kcb_inv or self.kcg_inv:
            out += ("fy",)
        if self.kcth_inv:
            out += ("mz",)
        return out


@dataclass(frozen=True)
class CarcassSolution:
    """Converged (or last) resultants per point and the solver's report.

    ``fx, fy`` [N], ``mz`` [N·m]; ``uc`` transition points ``(rows, points)``;
    ``converged`` bool; ``iterations`` patch evaluations; ``residual`` the scaled residual
    ``max(|ΔFy|/Fz, |ΔMz|/(Fz a))`` of the last evaluation.
    """

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    uc: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray


def _adhesion_matrix(a, b, cx, cy, fx, cg, st: PatchSettings, cc: Carcass):
    """The §7 matrix ``[[m11, m12], [m21, m22]]`` acting on (Fy, Mz) in full adhesion."""
    width = cx * b * b * (1.0 - st.eps_gamma) / (3.0 * st.re)
    m11 = 1.0 + (2.0 / 3.0) * (cy / a) * (cc.kcb_inv + a * a * cg * cc.kcg_inv / (2.0 * st.re))
    m12 = -cy * cc.kcth_inv
    m21 = (fx * (cc.kcy_inv - cc.kcx_inv - a * a * cg * cc.kcg_inv / (3.0 * st.re))
           + width * cg * cc.kcg_inv)
    m22 = 1.0 + cy * a * cc.kcth_inv / 3.0 + fx * a * cc.kcth_inv
    return m11, m12, m21, m22


def adhesion_solution(pts: PatchPoints, st: PatchSettings, cc: Carcass
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Full-adhesion closed form of guo_xu.md §7 → (Fx, Fy, Mz) [N, N, N·m].

    Solves the 2×2 linear system for (Fy, Mz) with ``C = 4a²b·k``, exact when no row
    slides and the width-effect hook is off.
    """
    a, b = pts.a, pts.b
    cx = 4.0 * a * a * b * pts.kx
    cy = 4.0 * a * a * b * pts.ky
    sy, sg, re = pts.sy, pts.sin_g, st.re
    fx = cx * pts.sx
    m11, m12, m21, m22 = _adhesion_matrix(a, b, cx, cy, fx, pts.cos_g, st, cc)
    width = cx * b * b * (1.0 - st.eps_gamma) / (3.0 * re)
    r1 = cy * sy - cy * a * sg / (3.0 * re)
    r2 = (-(cy * a / 3.0) * sy - fx * ((4.0 / 3.0) * a * sy - a * a * sg / (3.0 * re))
          - width * sg)
    det = m11 * m22 - m12 * m21
    det = np.where(np.abs(det) > 1e-12, det, 1e-12)
    return fx, (r1 * m22 - m12 * r2) / det, (m11 * r2 - m21 * r1) / det


def small_slip_stiffness(a: np.ndarray, b: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                         st: PatchSettings, cc: Carcass) -> tuple[np.ndarray, np.ndarray]:
    """Effective cornering stiffness ``C_y,eff`` [N] and pneumatic trail [m] at zero slip.

    The §7 system at ``γ = 0``, ``Fx = 0``: ``C_y,eff = C_y/det`` and
    ``trail = M11·a/3 + M21`` (``a/3`` without bending and camber compliance; twist
    alone does not change the trail). ``cx, cy`` [N] are the rigid-carcass stiffnesses.
    """
    m11, m12, m21, m22 = _adhesion_matrix(a, b, cx, cy, 0.0, 1.0, st, cc)
    return cy / (m11 * m22 - m12 * m21), m11 * a / 3.0 + m21


def _start(pts: PatchPoints, st: PatchSettings, cc: Carcass, peak_mu: float):
    """Start state and Jacobian: the §7 closed form, saturated like a parabolic brush.

    With ``λ = min(1, |F_lin|/(3 μ Fz))`` the brush gives ``F = F_lin (1 − (1 − λ)³)/(3λ)``
    and ``Mz = Mz_lin (1 − λ)³``; the slopes scale with ``(1 − λ)²`` and
    ``(1 − λ)²(1 − 4λ)``. Exact (λ → 0) in full adhesion, a good guess beyond.
    Returns ``(fx, fy, mz, derivative)`` where ``derivative[(i, j)] = ∂G_i/∂z_j``.
    """
    fx0, fy0, mz0 = adhesion_solution(pts, st, cc)
    lam_lin = np.sqrt(fx0 * fx0 + fy0 * fy0) / (3.0 * peak_mu * pts.fz)
    lam = np.minimum(lam_lin, 1.0)
    rest = 1.0 - lam
    # F/F_lin = (1 − (1 − λ)³)/(3λ) up to full sliding, μFz/|F_lin| beyond
    force_scale = np.where(lam_lin > 1e-12,
                           (1.0 - rest**3) / (3.0 * np.maximum(lam_lin, 1e-12)), 1.0)
    lever = cc.kcx_inv - cc.kcy_inv
    fx, fy = fx0 * force_scale, fy0 * force_scale
    mz = (mz0 - fx0 * fy0 * lever) * rest**3 + fx * fy * lever
    slope_f = rest**2
    slope_m = rest**2 * (1.0 - 4.0 * lam)
    a, b = pts.a, pts.b
    cx = 4.0 * a * a * b * pts.kx
    cy = 4.0 * a * a * b * pts.ky
    re, cg = st.re, pts.cos_g
    m11, m12, _, _ = _adhesion_matrix(a, b, cx, cy, fx, cg, st, cc)
    # derivatives of G = (Fy, Mz) with Mz's lever term written with the output Fy
    dfy_dfy = (1.0 - m11) * slope_f
    dfy_dmz = -m12 * slope_f
    dmz_dfy = ((fx * a * a / (3.0 * re) - cx * b * b * (1.0 - st.eps_gamma) / (3.0 * re))
               * cg * cc.kcg_inv * slope_m + fx * lever * dfy_dfy)
    dmz_dmz = -(cy * a / 3.0 * slope_m + fx * a) * cc.kcth_inv + fx * lever * dfy_dmz
    derivative = {("fy", "fy"): dfy_dfy, ("fy", "mz"): dfy_dmz,
                  ("mz", "fy"): dmz_dfy, ("mz", "mz"): dmz_dmz}
    return fx, fy, mz, derivative


def solve_carcass(pts: PatchPoints, st: PatchSettings, cc: Carcass, *, peak_mu: float,
                  tol: float = 1e-9, max_iter: int = 50) -> CarcassSolution:
    """Solve the carcass fixed point at every point (guo_xu.md §8 step 6).

    ``peak_mu`` scales the start values; ``tol`` is the scaled residual tolerance
    (``|ΔFy| < tol·Fz``, ``|ΔMz| < tol·Fz·a``); ``max_iter`` bounds the patch evaluations
    per point.

    Quasi-Newton (secant / Broyden) steps from the §7 start. With one unknown the residual
    ``r(z) = z − G(z)`` is also bracketed as soon as it changes sign, and a step that leaves
    the bracket is replaced by bisection, so the iteration cannot wander off; a bracket that
    shrinks to nothing without a small residual (a jump in ``G``: no fixed point) ends the
    iteration for that point as not converged. Without a bracket, a step that does not
    lower the residual is halved.
    """
    n = len(pts)
    names = cc.unknowns
    rows = st.w.shape[0]
    out = {k: np.zeros(n) for k in ("fx", "fy", "mz", "residual")}
    out_uc = np.zeros((rows, n))
    converged = np.zeros(n, dtype=bool)
    iterations = np.zeros(n, dtype=np.int64)

    def evaluate(sel: np.ndarray, z: np.ndarray, guess: np.ndarray | None):
        sub = pts.take(sel)
        fy_state = z[:, names.index("fy")] if "fy" in names else np.zeros(sel.size)
        theta = z[:, names.index("mz")] * cc.kcth_inv if "mz" in names else np.zeros(sel.size)
        res = patch_forces(sub, st, fy_state, theta, guess)
        mz = res.mz_core + res.fx * res.fy * (cc.kcx_inv - cc.kcy_inv)
        values = {"fy": res.fy, "mz": mz}
        g = np.stack([values[k] for k in names], axis=1) if names else np.zeros((sel.size, 0))
        return res, mz, g

    if not names:
        res, mz, _ = evaluate(np.arange(n), np.zeros((n, 0)), None)
        return CarcassSolution(res.fx, res.fy, mz, res.uc, np.ones(n, dtype=bool),
                               np.ones(n, dtype=np.int64), np.zeros(n))

    d = len(names)
    scale = np.stack([pts.fz if k == "fy" else pts.fz * pts.a for k in names], axis=1)
    _, fy0, mz0, derivative = _start(pts, st, cc, peak_mu)
    start = {"fy": fy0, "mz": mz0}
    jac = np.empty((n, d, d))
    for i, ni in enumerate(names):
        for j, nj in enumerate(names):
            jac[:, i, j] = ((1.0 if i == j else 0.0) - derivative[(ni, nj)]
                            * scale[:, j] / scale[:, i])
    # per-point solver state in scaled units, indexed by point number
    z_acc = np.zeros((n, d))
    r_acc = np.full((n, d), np.inf)
    halvings = np.zeros(n, dtype=np.int64)
    # scalar bracket: latest states with negative / positive residual (NaN: none yet)
    z_neg = np.full(n, np.nan)
    z_pos = np.full(n, np.nan)
    live = np.arange(n)
    z = np.stack([start[k] for k in names], axis=1) / scale   # trial states of `live`
    for it in range(max_iter):
        res, mz, g = evaluate(live, z * scale[live], out_uc[:, live] if it else None)
        r = z - g / scale[live]
        iterations[live] += 1
        norm = _max_abs(r)
        bracketed = np.zeros(live.size, dtype=bool)
        if d == 1:
            z_neg[live] = np.where(r[:, 0] < 0, z[:, 0], z_neg[live])
            z_pos[live] = np.where(r[:, 0] > 0, z[:, 0], z_pos[live])
            bracketed = ~(np.isnan(z_neg[live]) | np.isnan(z_pos[live]))
        accept = bracketed | (norm < _max_abs(r_acc[live]))
        if d > 1:
            accept |= halvings[live] >= _MAX_HALVINGS
        # integer indices: boolean-mask gathers are slow on random masks
        k = np.flatnonzero(accept)
        acc = live[k]
        if it:
            jac[acc] = _broyden(jac[acc], z[k] - z_acc[acc], r[k] - r_acc[acc])
        z_acc[acc] = z[k]
        r_acc[acc] = r[k]
        halvings[live] += 1
        halvings[acc] = 0
        out["fx"][acc] = res.fx[k]
        out["fy"][acc] = res.fy[k]
        out["mz"][acc] = mz[k]
        out["residual"][acc] = norm[k]
        out_uc[:, acc] = res.uc[:, k]
        ok = accept & (norm < tol)
        converged[live[ok]] = True
        # next trial: quasi-Newton step from the accepted state, or halve a rejected step
        base = z_acc[live]
        step = -_solve_small(jac[live], r_acc[live])
        step = np.clip(step, -_MAX_STEP, _MAX_STEP)
        trial = base + np.where(accept[:, None], step, 0.5 * (z - base))
        if d == 1:
            stuck = _guard_scalar(trial, base, r_acc[live], accept, bracketed, halvings[live],
                                  z_neg[live], z_pos[live])
        else:
            stuck = np.zeros(live.size, dtype=bool)
            # repeated rejections: restart Broyden from a relaxed fixed-point step
            restart = np.flatnonzero(~accept & (halvings[live] == _RESTART_AFTER))
            jac[live[restart]] = np.eye(d)
            trial[restart] = base[restart] - _RELAX * r_acc[live[restart]]
        keep = np.flatnonzero(~(ok | stuck))
        live = live[keep]
        z = trial[keep]
        if live.size == 0:
            break
    return CarcassSolution(out["fx"], out["fy"], out["mz"], out_uc, converged, iterations,
                           out["residual"])


def _guard_scalar(trial: np.ndarray, base: np.ndarray, r_base: np.ndarray,
                  accept: np.ndarray, bracketed: np.ndarray, halvings: np.ndarray,
                  z_neg: np.ndarray, z_pos: np.ndarray) -> np.ndarray:
    """Safeguard the scalar trial states in place; return the points with a dead bracket.

    Without a bracket, repeated rejections switch to a search for a sign change: steps
    against the residual that grow 4× each time (``r = z − G(z)`` grows with ``z`` when
    the carcass is stiffer than the tread's moment feedback). With a bracket, a trial
    outside it is replaced by the bisection point; a bracket narrower than
    ``_BRACKET_TOL`` with a residual still too large means ``G`` jumps (no fixed point).
    """
    search = ~accept & ~bracketed & (halvings >= 2)
    r0 = r_base[:, 0]
    probe = base[:, 0] - np.sign(r0) * np.maximum(np.abs(r0), 1e-4) * 4.0 ** (halvings - 1)
    trial[:, 0] = np.where(search, probe, trial[:, 0])
    lo = np.fmin(z_neg, z_pos)
    hi = np.fmax(z_neg, z_pos)
    outside = bracketed & ~((trial[:, 0] > lo) & (trial[:, 0] < hi))
    trial[:, 0] = np.where(outside, 0.5 * (lo + hi), trial[:, 0])
    return bracketed & (hi - lo < _BRACKET_TOL)


def _max_abs(x: np.ndarray) -> np.ndarray:
    """Row-wise max |x| of an (n, d) array, d = 1 or 2."""
    if x.shape[1] == 1:
        return np.abs(x[:, 0])
    return np.maximum(np.abs(x[:, 0]), np.abs(x[:, 1]))


def _broyden(jac: np.ndarray, dz: np.ndarray, dr: np.ndarray) -> np.ndarray:
    """Broyden's ("good") rank-one update of stacked Jacobians; the secant for d = 1."""
    if jac.shape[1] == 1:
        dz1 = dz[:, 0]
        ok = dz1 != 0
        slope = dr[:, 0] / np.where(ok, dz1, 1.0)
        return np.where(ok, slope, jac[:, 0, 0])[:, None, None]
    dzz = np.sum(dz * dz, axis=1)
    ok = dzz > 0
    corr = dr - np.einsum("nij,nj->ni", jac, dz)
    delta = corr[:, :, None] * dz[:, None, :] / np.where(ok, dzz, 1.0)[:, None, None]
    return jac + np.where(ok[:, None, None], delta, 0.0)


def _solve_small(jac: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve ``jac @ x = rhs`` for stacks of 1×1 or 2×2 systems (singular → identity)."""
    d = rhs.shape[1]
    if d == 1:
        j = jac[:, 0, 0]
        return rhs / np.where(np.abs(j) > 1e-12, j, 1.0)[:, None]
    a, b, c, e = jac[:, 0, 0], jac[:, 0, 1], jac[:, 1, 0], jac[:, 1, 1]
    det = a * e - b * c
    good = np.abs(det) > 1e-12
    det = np.where(good, det, 1.0)
    x0 = np.where(good, (e * rhs[:, 0] - b * rhs[:, 1]) / det, rhs[:, 0])
    x1 = np.where(good, (a * rhs[:, 1] - c * rhs[:, 0]) / det, rhs[:, 1])
    return np.stack([x0, x1], axis=1)


#: points per chunk in :func:`solve_in_chunks` (keeps the working arrays in cache)
CHUNK = 8192


def solve_in_chunks(pts: PatchPoints, st: PatchSettings, cc: Carcass, *, peak_mu: float,
                    tol: float = 1e-9, max_iter: int = 50, chunk: int | None = None
                    ) -> CarcassSolution:
    """:func:`solve_carcass` over chunks of ``chunk`` (default :data:`CHUNK`) points.

    Only cache chunking: the result is the same as one call on all points.
    """
    n = len(pts)
    chunk = chunk or CHUNK
    if n <= chunk:
        return solve_carcass(pts, st, cc, peak_mu=peak_mu, tol=tol, max_iter=max_iter)
    parts = [solve_carcass(pts.take(slice(i, i + chunk)), st, cc, peak_mu=peak_mu, tol=tol,
                           max_iter=max_iter) for i in range(0, n, chunk)]
    return CarcassSolution(
        *(np.concatenate([getattr(p, name) for p in parts], axis=-1)
          for name in ("fx", "fy", "mz", "uc", "converged", "iterations", "residual")))
