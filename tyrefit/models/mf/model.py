"""The Magic Formula model objects MF52, MF61 and MF62 (the :class:`TyreModel` protocol).

A model binds a version of the shared core (:mod:`tyrefit.models.mf.core`) to its
parameter table. Evaluation runs in chunks of :data:`CHUNK` points so that the many
intermediate arrays of the Magic Formula stay in the processor cache; the chunk loop
is over memory, not over points, and every chunk is one vectorised evaluation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from types import SimpleNamespace
from typing import Any

import numpy as np

from tyrefit.core import (
    FromTraits,
    ModelOption,
    ModelTraits,
    TyreInputs,
    TyreOutputs,
    resolve_options,
)
from tyrefit.errors import InputError, did_you_mean
from tyrefit.models.mf.conditions import (
    CLIPPED_INPUTS,
    Conditions,
    Terms,
    prepare,
    shared_terms,
)
from tyrefit.models.mf.core import OUTPUTS, evaluate_arrays
from tyrefit.models.mf.forces import (
    camber_stiffness,
    lateral_base,
    lateral_pure,
    longitudinal_pure,
)
from tyrefit.params import ParameterSet, ParameterSpec

_FLAGS = ("low_speed", "omega_converged", "rl_converged")
_PASSED = ("gamma", "vx")
"""Outputs that are the inputs unchanged (returned as read-only views)."""
_MAYBE_PASSED = ("fz", "kappa", "alpha", "phit", "p", "omega")
"""Outputs that are the unchanged input where no limit, load sign or low-speed rule
applies, or where omega is given (then returned as read-only views, not copied)."""

CHUNK = 16384
"""Points per evaluation chunk (cache-sized; the result does not depend on it)."""

REFERENCES = (
    "H. B. Pacejka, Tire and Vehicle Dynamics, 3rd ed., Butterworth-Heinemann, 2012, "
    "ch. 4 and appendix 3 (equations 4.E1-4.E78).",
    "I. J. M. Besselink, A. J. C. Schmeitz, H. B. Pacejka, An improved Magic Formula/"
    "Swift tyre model that can handle inflation pressure changes, Vehicle System "
    "Dynamics 48(S1), 2010, 337-352, doi:10.1080/00423111003748088.",
    "M. Furlan Tassara, MFeval 4.0/4.3.1, Magic Formula 5.2/6.1/6.2 evaluator "
    "(BSD-3-Clause), the reference these equations are checked against.",
    "TNO Automotive, MF-Tyre/MF-Swift 6.2 equation manual (MF 6.2 vertical force) and "
    "MF-Tyre 5.2 equation manual (MF 5.2 branches), as implemented by MFeval.",
)

_OPTIONS = {
    "turn_slip": ModelOption(
        "turn_slip", False, (False, True),
        "include turn slip (phit): the zeta factors of Pacejka (2012) 4.3.3"),
    "alpha_star": ModelOption(
        "alpha_star", False, (False, True),
        "use alpha* = tan(alpha) sign(Vx) and gamma* = sin(gamma) (4.E3-4.E4): better "
        "at large slip angles and running backwards; TNO MF-Tyre does not use it"),
    "limits": ModelOption(
        "limits", True, (True, False),
        "clip the inputs to the .tir ranges, cap E factors at 1 and use the low-speed "
        "model below VXLOW (diagnostics['clipped'] tells which points were clipped)"),
}


def _read_only(values: np.ndarray) -> np.ndarray:
    view = values.view()
    view.flags.writeable = False
    return view


class _Collector:
    """Gathers the outputs of the chunks of one evaluation into arrays of all points.

    An output that is the chunk's own input array (an input passed on unchanged) is
    not copied; an output that every chunk passed on is the input itself (read-only).
    """

    def __init__(self, inputs: dict[str, np.ndarray], n: int, wanted: tuple[str, ...]):
        self.inputs = inputs
        self.n = n
        self.wanted = frozenset(wanted)
        # allocated before any chunk runs: the memory of one call's outputs is then
        # reused by the next call instead of being requested anew from the system
        self.arrays: dict[str, np.ndarray] = {name: np.empty(n) for name in wanted
                                              if name not in _PASSED + _MAYBE_PASSED}
        self.part = slice(0, 0)
        self.chunk_inputs: dict[str, np.ndarray] = {}

    def chunk(self, part: slice) -> tuple[np.ndarray, ...]:
        """Start the chunk ``part``; returns its input arrays in ``inputs`` order."""
        self.part = part
        self.chunk_inputs = {name: values[part] for name, values in self.inputs.items()}
        return tuple(self.chunk_inputs.values())

    def put(self, name: str, values: np.ndarray) -> None:
        """Store the chunk's output ``name`` (if it is wanted)."""
        if name in _PASSED or name not in self.wanted:
            return
        target = self.arrays.get(name)
        if name in _MAYBE_PASSED and values is self.chunk_inputs[name]:
            if target is not None:
                target[self.part] = values
            return
        if target is None:  # an input changed: earlier chunks (if any) passed it on
            target = self.arrays[name] = self.inputs[name].copy()
        target[self.part] = values

    def outputs(self) -> dict[str, np.ndarray]:
        """All wanted outputs but the passed-through ones of :data:`_PASSED`."""
        out = dict(self.arrays)
        for name in _MAYBE_PASSED:
            if name not in out and name in self.wanted:
                out[name] = _read_only(self.inputs[name])
        return out


_RECENT_SIZE = 8
"""Parameter sets whose coefficients :func:`coefficients` keeps (the latest ones)."""
_recent: dict[int, tuple[ParameterSet, ParameterSpec, SimpleNamespace]] = {}
_defaults: dict[int, tuple[ParameterSpec, dict[str, float]]] = {}


def _spec_defaults(spec: ParameterSpec) -> dict[str, float]:
    """``spec.defaults()``, built once per spec (specs are not changed after creation)."""
    hit = _defaults.get(id(spec))
    if hit is None or hit[0] is not spec:
        hit = _defaults[id(spec)] = (spec, spec.defaults())
    return hit[1]


def coefficients(params: ParameterSet, spec: ParameterSpec) -> SimpleNamespace:
    """The coefficients by ``.tir`` name as attributes; names ``spec`` has but ``params``
    lacks (a set of another Magic Formula version) take the spec defaults.

    Built once per parameter set (sets are immutable): the namespaces of the latest
    :data:`_RECENT_SIZE` sets are kept and shared, so callers must not change them.
    """
    key = id(params)
    hit = _recent.get(key)
    if hit is not None and hit[0] is params and hit[1] is spec:
        return hit[2]
    values = dict(_spec_defaults(spec))
    values.update(params.to_dict())
    P = SimpleNamespace(**values)
    if len(_recent) >= _RECENT_SIZE:
        _recent.pop(next(iter(_recent)), None)
    _recent[key] = (params, spec, P)  # (the set is held: its id is not reused meanwhile)
    return P


_CONDITION_TERMS = ("VXLOW", "ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX", "FZMIN", "FZMAX",
                    "PRESMIN", "PRESMAX", "KPUMIN", "KPUMAX", "LFZO", "FNOMIN", "NOMPRES")
"""The coefficients :func:`prepare` and :func:`shared_terms` read (scalars always)."""
_prepared: dict[int, tuple[TyreInputs, tuple, tuple[Conditions, Terms]]] = {}


def _frozen(value: Any, inputs: tuple[np.ndarray, ...]) -> None:
    """Make an array of the prepared conditions read-only, unless it is an input."""
    if isinstance(value, np.ndarray) and not any(value is a for a in inputs):
        value.flags.writeable = False


def _prepare_once(inputs: TyreInputs, P: SimpleNamespace, limits: bool,
                  alpha_star: bool) -> tuple[Conditions, Terms]:
    """:func:`prepare` and :func:`shared_terms` of ``inputs``, kept for the latest
    :data:`_RECENT_SIZE` input sets (a fit evaluates the same inputs many times). The
    kept arrays are read-only; the inputs are treated as immutable (as every
    :class:`TyreInputs` made by :func:`~tyrefit.core.as_inputs` is used)."""
    key = (limits, alpha_star, *(getattr(P, name) for name in _CONDITION_TERMS))
    hit = _prepared.get(id(inputs))
    if hit is not None and hit[0] is inputs and hit[1] == key:
        return hit[2]
    c = prepare(inputs.fz, inputs.kappa, inputs.alpha, inputs.gamma, inputs.phit, inputs.vx,
                inputs.p, P, limits=limits)
    t = shared_terms(c, P, alpha_star=alpha_star)
    given = (inputs.fz, inputs.kappa, inputs.alpha, inputs.gamma, inputs.phit, inputs.vx,
             inputs.p, inputs.omega)
    for value in (*(getattr(c, f) for f in c.__slots__), *c.clipped.values(),
                  *(getattr(t, f) for f in t.__slots__)):
        _frozen(value, given)
    if len(_prepared) >= _RECENT_SIZE:
        _prepared.pop(next(iter(_prepared)), None)
    _prepared[id(inputs)] = (inputs, key, (c, t))
    return c, t


@lru_cache(maxsize=64)
def _selection(outputs: tuple[str, ...]) -> tuple[str, ...]:
    """The channels ``outputs`` names, checked and without repeats."""
    for name in outputs:
        if name not in OUTPUTS:
            raise InputError(f"the Magic Formula has no output '{name}'",
                             hint=did_you_mean(name, OUTPUTS) or None)
    return tuple(dict.fromkeys(outputs))


SCALAR_ONLY = frozenset({
    "FNOMIN", "LFZO", "NOMPRES", "UNLOADED_RADIUS", "LONGVL", "VXLOW", "FZMIN", "FZMAX",
    "KPUMIN", "KPUMAX", "ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX", "PRESMIN", "PRESMAX",
    "PHYP4", "QDRP1"})
"""Coefficients that are one value per evaluation (:meth:`MagicFormula.evaluate_varied`):
the nominal conditions and limits, and two turn-slip terms; with MF 5.2 also the
contact-length terms, with MF 6.2 the terms of the loaded-radius root (solved on the
points that have not converged: :data:`_SCALAR_ONLY_BY_VERSION`)."""

_SCALAR_ONLY_BY_VERSION = {
    "52": frozenset({"Q_A1", "Q_A2", "VERTICAL_STIFFNESS"}),
    "61": frozenset(),
    "62": frozenset({"Q_FYS1", "Q_FYS2", "Q_FYS3", "ASPECT_RATIO", "WIDTH", "Q_CAM1",
                     "Q_CAM2", "Q_CAM3", "Q_FCX", "Q_FCY", "Q_FCY2", "Q_V2", "PFZ1", "Q_FZ1",
                     "Q_FZ2", "VERTICAL_STIFFNESS"}),
}


@lru_cache(maxsize=8)
def _per_point(model: MagicFormula) -> frozenset[str]:
    return frozenset(model.spec) - SCALAR_ONLY - _SCALAR_ONLY_BY_VERSION[model.version]


def asymmetry_parameters(version: str) -> tuple[str, ...]:
    """Coefficients of Magic Formula ``version`` that break the odd symmetry of
    Fy(alpha) and Fx(kappa) at zero camber: the shifts, the sign-dependent curvatures and
    the combined-slip shifts (zeroing them makes Fy odd in alpha and Fx odd in kappa)."""
    camber_shift = ("PHY3",) if version == "52" else ()
    return ("PHY1", "PHY2", "PVY1", "PVY2", "PEY3", "RHY1", "RHY2", "RBY3", "RVY1", "RVY2",
            "RVY3", *camber_shift, "PHX1", "PHX2", "PVX1", "PVX2", "PEX4", "RHX1")


@dataclass(frozen=True, eq=False)
class MagicFormula(FromTraits):
    """A steady-state Magic Formula model (version ``"52"``, ``"61"`` or ``"62"``);
    ``name``, ``title``, ``spec`` and ``references`` are those of its ``traits``."""

    traits: ModelTraits = field(repr=False)
    version: str
    options: dict[str, ModelOption] = field(default_factory=lambda: dict(_OPTIONS),
                                            repr=False)

    def neutral_inputs(self, params: ParameterSet) -> dict[str, float]:
        """Values of omitted inputs: the nominal load, speed and inflation pressure."""
        return {"fz": params["FNOMIN"], "vx": params["LONGVL"], "p": params["INFLPRES"]}

    def evaluate(self, inputs: TyreInputs, params: ParameterSet,
                 outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        """Steady-state forces, moments, radii and stiffnesses at ``inputs`` (ISO-W, SI).

        Options: ``turn_slip`` (False), ``alpha_star`` (False), ``limits`` (True).
        The surface ``curvature`` input is not used yet (flat road). Outputs are the
        channels of :data:`tyrefit.models.mf.core.OUTPUTS`, or just those named in
        ``outputs`` (only the equations they need are evaluated: pure Fy needs neither
        Fx nor the radii; the values are those of the full evaluation, to the last bit);
        ``diagnostics`` holds ``clipped`` (input name → mask) and the masks
        ``low_speed`` and, where the radii were evaluated, ``omega_converged`` and
        ``rl_converged``. The limit checks of the same ``inputs`` object are done once
        and kept (inputs are not to be changed in place between calls).
        """
        return self._evaluate(inputs, coefficients(params, self.spec), {}, outputs, options)

    def per_point_parameters(self) -> frozenset[str]:
        """The parameters :meth:`evaluate_varied` accepts per point: every coefficient
        but those of the operating conditions and limits (:data:`SCALAR_ONLY`)."""
        return _per_point(self)

    def evaluate_varied(self, inputs: TyreInputs, params: ParameterSet,
                        varied: Mapping[str, np.ndarray],
                        outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        """:meth:`evaluate` with the parameters ``varied`` given per point (1-D arrays
        of ``len(inputs)`` values; the others from ``params``): many parameter sets in
        one vectorised call, for example the columns of a finite-difference Jacobian on
        the operating points repeated once per set. Equal to evaluating each point with
        its own parameter set to round-off. Only :meth:`per_point_parameters` may vary
        (an :class:`InputError` otherwise); values are not bounds-checked.
        """
        n = len(inputs)
        allowed = _per_point(self)
        arrays = {}
        for key, values in varied.items():
            name = self.spec[key].name
            if name not in allowed:
                raise InputError(f"{self.name}: parameter {name} cannot vary per point",
                                 hint="operating conditions and limits are one per call")
            value = np.array(values, dtype=np.float64)  # (a copy, made read-only)
            if value.shape != (n,):
                raise InputError(f"parameter {name} has {value.size} values for {n} points")
            value.flags.writeable = False
            arrays[name] = value
        P = coefficients(params, self.spec)
        if arrays:
            P = SimpleNamespace(**{**vars(P), **arrays})
        return self._evaluate(inputs, P, arrays, outputs, options)

    def evaluate_sets(self, inputs: TyreInputs, params: ParameterSet,
                      varied: Mapping[str, np.ndarray],
                      outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        """Several parameter sets at the same operating points, in one call: ``varied``
        gives for some parameters one value per set (1-D arrays of equal length ``k``,
        the others from ``params``). Outputs have ``k`` x ``len(inputs)`` points, set
        after set, equal to the last bit to :meth:`evaluate_varied` on the inputs
        repeated ``k`` times; the parts of the evaluation that read none of the varied
        parameters are evaluated once (a finite-difference Jacobian of the aligning
        moment recomputes only the aligning moment). Only :meth:`per_point_parameters`
        may vary."""
        n = len(inputs)
        counts = {np.shape(v) for v in varied.values()}
        if len(counts) > 1 or any(len(c) != 1 for c in counts):
            raise InputError("the varied parameters need 1-D arrays of one length (sets)")
        sets = counts.pop()[0] if counts else 1
        if sets == 1 or n == 0:
            return self.evaluate_varied(inputs.take(np.tile(np.arange(n), sets)), params,
                                        {k: np.repeat(v, n) for k, v in varied.items()},
                                        outputs, **options)
        repeated = {}
        for key, values in varied.items():
            name = self.spec[key].name
            if name not in _per_point(self):
                raise InputError(f"{self.name}: parameter {name} cannot vary per point",
                                 hint="operating conditions and limits are one per call")
            repeated[name] = np.repeat(np.asarray(values, dtype=np.float64), n)
            repeated[name].flags.writeable = False
        opts = resolve_options(self, options)
        names = OUTPUTS if outputs is None else _selection(
            (outputs,) if isinstance(outputs, str) else tuple(outputs))
        base = coefficients(params, self.spec)
        P = SimpleNamespace(**{**vars(base), **repeated})
        prepared = (_prepare_once(inputs, base, bool(opts["limits"]), bool(opts["alpha_star"]))
                    if n <= CHUNK else None)  # (only small inputs are kept)
        out, diag = evaluate_arrays(
            inputs.fz, inputs.kappa, inputs.alpha, inputs.gamma, inputs.phit, inputs.vx,
            inputs.p, inputs.omega, P, self.version, turn_slip_on=bool(opts["turn_slip"]),
            alpha_star=bool(opts["alpha_star"]), limits=bool(opts["limits"]),
            outputs=None if outputs is None else frozenset(names), prepared=prepared,
            sets=sets, base=base)

        def all_sets(values: np.ndarray) -> np.ndarray:
            return np.tile(values, sets) if values.shape[0] == n else values

        diag = {"clipped": {k: all_sets(v) for k, v in diag["clipped"].items()},
                **{k: all_sets(v) for k, v in diag.items() if k != "clipped"}}
        return TyreOutputs({name: all_sets(out[name]) for name in names}, diag)

    def _evaluate(self, inputs: TyreInputs, P: SimpleNamespace,
                  varied: dict[str, np.ndarray], outputs: Sequence[str] | None,
                  options: dict[str, Any]) -> TyreOutputs:
        """The evaluation behind :meth:`evaluate` and :meth:`evaluate_varied` (``varied``:
        the per-point coefficient arrays that ``P`` holds)."""
        opts = resolve_options(self, options)
        if outputs is None:
            names, wanted = OUTPUTS, None
        else:
            names = _selection((outputs,) if isinstance(outputs, str) else tuple(outputs))
            wanted = frozenset(names)
        n = len(inputs)
        arrays = {"fz": inputs.fz, "kappa": inputs.kappa, "alpha": inputs.alpha,
                  "gamma": inputs.gamma, "phit": inputs.phit, "vx": inputs.vx,
                  "p": inputs.p, "omega": inputs.omega}
        flags = {"turn_slip_on": bool(opts["turn_slip"]),
                 "alpha_star": bool(opts["alpha_star"]), "limits": bool(opts["limits"])}
        if n <= CHUNK:
            prepared = _prepare_once(inputs, P, flags["limits"], flags["alpha_star"])
            out, diag = evaluate_arrays(*arrays.values(), P, self.version, outputs=wanted,
                                        prepared=prepared, **flags)
        else:
            out, diag = self._evaluate_chunks(arrays, n, P, varied, flags, names)
        for name in _PASSED:  # the inputs themselves, read-only
            out[name] = _read_only(getattr(inputs, name))
        selected = {name: out[name] for name in names}
        for name in _MAYBE_PASSED:  # unchanged inputs (no clipping or low speed)
            value = selected.get(name)
            if value is not None and value.flags.writeable and np.may_share_memory(
                    value, getattr(inputs, name)):
                selected[name] = _read_only(value)
        return TyreOutputs(selected, diag)

    def _evaluate_chunks(self, arrays: dict[str, np.ndarray], n: int, P: SimpleNamespace,
                         varied: dict[str, np.ndarray], flags: dict[str, bool],
                         names: tuple[str, ...]
                         ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """:func:`evaluate_arrays` of the outputs ``names`` over chunks of :data:`CHUNK`
        points, collected (per-point coefficients ``varied`` cut into the same chunks)."""
        collector = _Collector(arrays, n, names)
        diag: dict[str, Any] = {"clipped": {name: np.empty(n, dtype=bool)
                                            for name in CLIPPED_INPUTS}}
        wanted = None if names is OUTPUTS else frozenset(names)
        for start in range(0, n, CHUNK):
            part = slice(start, min(start + CHUNK, n))
            chunk_P = P if not varied else SimpleNamespace(
                **{**vars(P), **{name: values[part] for name, values in varied.items()}})
            _, chunk_diag = evaluate_arrays(*collector.chunk(part), chunk_P, self.version,
                                            emit=collector.put, outputs=wanted, **flags)
            for name in CLIPPED_INPUTS:
                diag["clipped"][name][part] = chunk_diag["clipped"][name]
            for name in _FLAGS:
                if name in chunk_diag:
                    diag.setdefault(name, np.empty(n, dtype=bool))[part] = chunk_diag[name]
        return collector.outputs(), diag

    def pure_slip_coefficients(self, params: ParameterSet, fz: Any, *, gamma: Any = 0.0,
                               p: Any = None, kappa: Any = 0.0,
                               alpha: Any = 0.0) -> dict[str, np.ndarray]:
        """Pure-slip Magic Formula factors at load ``fz`` [N], camber ``gamma`` [rad] and
        pressure ``p`` [Pa] (default INFLPRES), without limit checks: ``Bx Cx Dx Ex SHx
        SVx mux Kxk`` (Fx0, Ex at slip ``kappa``) and ``By Cy Dy Ey SHy SVy muy Kya Kyg0``
        (Fy0, Ey at slip angle ``alpha`` [rad]); D and SV in N, K in N and N/rad."""
        P = coefficients(params, self.spec)
        fz_a, gamma_a, kappa_a, alpha_a = np.broadcast_arrays(
            *(np.asarray(v, dtype=float).ravel() for v in (fz, gamma, kappa, alpha)))
        p_a = np.broadcast_to(np.asarray(P.INFLPRES if p is None else p, dtype=float).ravel(),
                              fz_a.shape)
        c = prepare(fz_a, kappa_a, alpha_a, gamma_a, np.zeros(fz_a.shape),
                    np.full(fz_a.shape, P.LONGVL), p_a, P, limits=False)
        t = shared_terms(c, P, alpha_star=False)
        lon = longitudinal_pure(c.fz, c.kappa, c.direction, t, P, cap_e=False)
        lat = lateral_pure(lateral_base(c.fz, t, P, self.version), t, P, self.version,
                           cap_e=False)
        kyg0 = camber_stiffness(c.fz, t, P, self.version)
        values = {
            "Bx": lon.bx, "Cx": lon.cx, "Dx": lon.dx, "Ex": lon.ex, "SHx": lon.shx,
            "SVx": lon.svx, "mux": lon.mux, "Kxk": lon.kxk,
            "By": lat.by, "Cy": lat.cy, "Dy": lat.dy, "Ey": lat.ey, "SHy": lat.shy,
            "SVy": lat.svy, "muy": lat.muy, "Kya": lat.kya, "Kyg0": kyg0,
        }  # (factors that are the same at every point may be floats)
        return {name: np.broadcast_to(value, fz_a.shape).astype(float, copy=True)
                for name, value in values.items()}
