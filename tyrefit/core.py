"""The internal currency: :class:`TyreInputs` → ``model.evaluate`` → :class:`TyreOutputs`.

All arrays are 1-D float64, one operating point per element, ISO-W, SI, radians
(see :mod:`tyrefit.conventions`). Broadcasting happens once, in :func:`as_inputs`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from tyrefit.conventions import INPUT_CHANNELS
from tyrefit.errors import InputError, did_you_mean

if TYPE_CHECKING:  # pragma: no cover
    from tyrefit.params import ParameterSet, ParameterSpec


@dataclass(frozen=True)
class TyreInputs:
    """Operating points: equal-length 1-D float64 arrays.

    ``fz`` [N], ``kappa`` [-], ``alpha`` [rad], ``gamma`` [rad], ``phit`` [1/m],
    ``vx`` [m/s], ``p`` [Pa], ``omega`` [rad/s] (NaN where not given: the model
    estimates it), ``curvature`` [1/m] of the surface (0 flat, > 0 outside a drum,
    < 0 inside a drum).
    """

    fz: np.ndarray
    kappa: np.ndarray
    alpha: np.ndarray
    gamma: np.ndarray
    phit: np.ndarray
    vx: np.ndarray
    p: np.ndarray
    omega: np.ndarray
    curvature: np.ndarray

    def __len__(self) -> int:
        return int(self.fz.shape[0])

    @property
    def omega_given(self) -> np.ndarray:
        """Boolean mask: where ``omega`` was given (not NaN)."""
        return ~np.isnan(self.omega)

    def as_dict(self) -> dict[str, np.ndarray]:
        """The inputs by channel name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def replace(self, **changes: Any) -> TyreInputs:
        """A copy with some channels replaced (broadcast to this length)."""
        values = self.as_dict()
        n = len(self)
        for key, value in changes.items():
            if key not in values:
                raise InputError(f"unknown input '{key}'", hint=did_you_mean(key, values))
            values[key] = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
        return TyreInputs(**values)

    def take(self, index: np.ndarray) -> TyreInputs:
        """The operating points selected by ``index`` (mask or integer array)."""
        return TyreInputs(**{k: v[index] for k, v in self.as_dict().items()})


def as_inputs(
    neutral: Mapping[str, float] | None = None, **values: Any
) -> TyreInputs:
    """Broadcast keyword arrays into :class:`TyreInputs`.

    Omitted channels take ``neutral[name]`` if given, else 0 (``omega``: NaN, i.e.
    "estimate it"). ``None`` counts as omitted. Non-finite values are an error, except
    NaN in ``omega``.
    """
    neutral = dict(neutral or {})
    unknown = set(values) - set(INPUT_CHANNELS)
    if unknown:
        name = sorted(unknown)[0]
        raise InputError(f"unknown input '{name}'", hint=did_you_mean(name, INPUT_CHANNELS))
    arrays = {}
    for name in INPUT_CHANNELS:
        value = values.get(name)
        if value is None:
            value = neutral.get(name, np.nan if name == "omega" else 0.0)
        try:
            arrays[name] = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"input '{name}' is not numeric: {value!r}") from None
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays.values()))
    except ValueError:
        shapes = ", ".join(f"{k}{v.shape}" for k, v in arrays.items() if v.ndim)
        raise InputError(f"inputs do not broadcast together: {shapes}") from None
    n = int(np.prod(shape)) if shape else 1
    out = {}
    for name, a in arrays.items():
        flat = np.broadcast_to(a, shape).reshape(n).astype(np.float64, copy=True)
        bad = ~np.isfinite(flat) if name != "omega" else np.isinf(flat)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"input '{name}' has a non-finite value ({flat[i]}) at point {i}",
                hint="remove or fill NaN/inf operating points before evaluating",
            )
        out[name] = flat
    return TyreInputs(**out)


class TyreOutputs(Mapping[str, np.ndarray]):
    """Model outputs by glossary name: ``out["fy"]`` or ``out.fy``.

    ``diagnostics`` holds per-point flags and notes that are not channels (for example
    ``clipped`` masks per input or ``converged`` for iterative models).
    """

    __slots__ = ("_data", "diagnostics")

    def __init__(
        self,
        data: Mapping[str, np.ndarray],
        diagnostics: Mapping[str, Any] | None = None,
    ) -> None:
        self._data = {k: np.asarray(v, dtype=np.float64) for k, v in data.items()}
        self.diagnostics = dict(diagnostics or {})

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            return self._data[key]
        except KeyError:
            raise KeyError(
                f"no output '{key}'" + (f"; {h}" if (h := did_you_mean(key, self._data)) else "")
            ) from None

    def __getattr__(self, key: str) -> np.ndarray:
        if key.startswith("_") or key == "diagnostics":
            raise AttributeError(key)
        try:
            return self._data[key]
        except KeyError:
            raise AttributeError(f"no output '{key}'") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        n = len(next(iter(self._data.values()))) if self._data else 0
        return f"TyreOutputs({n} points: {', '.join(self._data)})"

    def to_frame(self):  # -> pandas.DataFrame
        """The outputs as a pandas DataFrame (one column per channel)."""
        import pandas as pd

        return pd.DataFrame(self._data)


def select_outputs(out: TyreOutputs, outputs: Sequence[str] | None) -> TyreOutputs:
    """``out`` restricted to the channels ``outputs`` (all of ``out`` when None; an
    unknown name is an :class:`InputError` with a "did you mean" hint)."""
    if outputs is None:
        return out
    if isinstance(outputs, str):
        outputs = (outputs,)
    missing = [name for name in outputs if name not in out]
    if missing:
        raise InputError(f"no output '{missing[0]}'",
                         hint=did_you_mean(missing[0], list(out)) or None)
    return TyreOutputs({name: out[name] for name in outputs}, out.diagnostics)


@dataclass(frozen=True)
class ModelOption:
    """A categorical/boolean evaluation option of a model (not a fitted parameter)."""

    name: str
    default: Any
    choices: tuple[Any, ...] = ()
    doc: str = ""


#: set-point channel → the property-file names of its valid range (the ``.tir`` validity
#: sections); a model declares the ones its spec has (:func:`range_parameters`)
RANGE_PARAMETERS: Mapping[str, tuple[str, str]] = MappingProxyType({
    "fz": ("FZMIN", "FZMAX"), "kappa": ("KPUMIN", "KPUMAX"),
    "alpha": ("ALPMIN", "ALPMAX"), "gamma": ("CAMMIN", "CAMMAX"),
    "p": ("PRESMIN", "PRESMAX"),
})

#: property-file kinds a model reads and writes
FILE_FORMATS = ("tir", "toml")


def range_parameters(names: Iterable[str]) -> dict[str, tuple[str, str]]:
    """The entries of :data:`RANGE_PARAMETERS` whose two names are both in ``names``
    (for example a parameter spec)."""
    have = set(names)
    return {ch: pair for ch, pair in RANGE_PARAMETERS.items() if set(pair) <= have}


@dataclass(frozen=True, eq=False)
class ModelTraits:
    """What a tyre model is, as plain data (every consumer reads these; no probing).

    ``family``: models sharing equations and a fit plan (``"mf"``, ``"analytical"``,
    ``"brush"``; a plan's ``model = "mf"`` names every member). ``file_format``: the
    property-file kind read and written (``"tir"`` or ``"toml"``); ``tir_formats``: the
    ``.tir`` dialects or ``PROPERTY_FILE_FORMAT`` spellings it reads, the first the one
    it writes. ``default_file``: a bundled property file under ``data/tyres/`` giving its
    default parameters (None: the spec defaults). ``uses_curvature``: the contact follows
    the surface-curvature input (drum rigs). ``free_rolling_reference``: no longitudinal
    shift, so measured slip (zero at free rolling) is offset from its kappa by the rolling
    resistance. ``friction``: the parameters a surface friction scale multiplies.
    ``start``: the fit's start recipe as keyword values of
    :class:`tyrefit.fit.starts.StartRecipe` (empty: its defaults). ``plan``: the built-in
    fit plan, a file name in ``tyrefit/fit/plans/`` or an absolute path (None: none).
    ``valid_ranges``: set-point channel → (low, high) parameter names of its valid range.
    ``checks``: parameter checks → findings (None: none beyond the bounds).
    ``asymmetry``: parameters that break the odd symmetry of ``fy(alpha)`` and
    ``fx(kappa)`` at zero camber.
    """

    name: str
    title: str
    family: str
    spec: ParameterSpec
    references: tuple[str, ...] = ()
    variant: str | None = None
    file_format: str = "toml"
    tir_formats: tuple[str, ...] = ()
    default_file: str | None = None
    uses_curvature: bool = False
    free_rolling_reference: bool = False
    friction: tuple[str, ...] = ()
    start: Mapping[str, Any] = field(default_factory=dict)
    plan: str | None = None
    valid_ranges: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    checks: Callable[[ParameterSet], Sequence[Finding]] | None = None
    asymmetry: tuple[str, ...] = ()

    @property
    def tir_format(self) -> str | None:
        """The ``.tir`` dialect written (the first of ``tir_formats``), or None."""
        return self.tir_formats[0] if self.tir_formats else None


class FromTraits:
    """``name``, ``title``, ``spec``, ``references`` and ``variant`` of a model, read from
    its ``traits`` (a base for models that declare :class:`ModelTraits`)."""

    traits: ModelTraits

    @property
    def name(self) -> str:
        return self.traits.name

    @property
    def title(self) -> str:
        return self.traits.title

    @property
    def spec(self) -> ParameterSpec:
        return self.traits.spec

    @property
    def references(self) -> tuple[str, ...]:
        return self.traits.references

    @property
    def variant(self) -> str | None:
        return self.traits.variant


@runtime_checkable
class TyreModel(Protocol):
    """What every tyre model provides (stateless; parameters come in a ParameterSet).

    ``traits`` says what the model is (:class:`ModelTraits`); ``name``, ``title``,
    ``spec`` and ``references`` equal those of its traits.
    """

    name: str
    title: str
    spec: ParameterSpec
    references: tuple[str, ...]
    options: Mapping[str, ModelOption]
    traits: ModelTraits

    def evaluate(
        self, inputs: TyreInputs, params: ParameterSet,
        outputs: Sequence[str] | None = None, **options: Any
    ) -> TyreOutputs:
        """Steady-state forces and moments at the operating points: every output, or
        at least the channels named in ``outputs`` (computing only what they need, where
        the model can; :func:`select_outputs`)."""
        ...

    def neutral_inputs(self, params: ParameterSet) -> dict[str, float]:
        """Values for omitted inputs (for example vx = LONGVL, p = INFLPRES)."""
        ...


def resolve_options(model: TyreModel, options: Mapping[str, Any]) -> dict[str, Any]:
    """Validate evaluation options against ``model.options`` and fill defaults."""
    out = {name: opt.default for name, opt in model.options.items()}
    for key, value in options.items():
        if key not in model.options:
            raise InputError(
                f"model '{model.name}' has no option '{key}'",
                hint=did_you_mean(key, model.options)
                or "options: " + (", ".join(model.options) or "none"),
            )
        opt = model.options[key]
        if opt.choices and value not in opt.choices:
            raise InputError(
                f"option '{key}' of model '{model.name}' must be one of "
                + ", ".join(repr(c) for c in opt.choices) + f", not {value!r}"
            )
        out[key] = value
    return out


@dataclass(frozen=True)
class Finding:
    """One result of a property-file check: severity ``error``/``warning``/``info``."""

    severity: str
    message: str
    parameter: str | None = None
    line: int | None = None
    details: dict[str, Any] = field(default_factory=dict)
