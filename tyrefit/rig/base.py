"""Rig definitions: the TOML files in ``rigs/`` read into a :class:`Rig`.

A rig file (see ``rigs/flat_track.toml``, ``rigs/drum.toml`` and ``rigs/README.md``)::

    [rig]
    name = "flat_track"
    type = "flat_track"            # or "drum"
    title = "Flat-track (belt) force and moment machine"

    [surface]
    friction_scale = 1.0           # multiplies the tyre's friction (rig/surface.py)

    [drum]                         # drum rigs only
    radius = "0.8534 m"            # 1.707 m SAE drum; ISO 28580 reference: "1.0 m"
    side = "outside"               # or "inside"

    [control]
    vertical = "force"             # load control, or "height" (spindle-height control)

    [limits]
    max_speed = "250 km/h"
    max_alpha = "30 deg"
    max_gamma = "10 deg"
    max_fz = "15 kN"

    [measurement]
    sample_rate = "100 Hz"
    filter_cutoff = "10 Hz"        # zero-phase Butterworth; "0 Hz" switches it off
    filter_order = 4
    moment_reference = "contact"   # or "wheel_centre"
    seed = 1
    noise = { fx = "10 N", fy = "10 N", fz = "15 N" }        # standard deviations
    offset = { fy = "4 N" }
    resolution = { fx = "0.5 N" }                             # quantisation steps
    crosstalk = { fx = { fz = 0.002 } }                       # fx += 0.002 fz
    realism = "lab"                # lab-realism effects (rig/realism.py), or a table

    [output]
    format = "native"              # or "ttc" (SAE, lab units)

Keys are strict: a misspelt key is an error naming the file and line with a "did you
mean" suggestion. :func:`apply_overrides` sets single values from the command line
(``--set drum.radius=0.854``) before the file is checked, so they are checked the same way.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tyrefit.conventions import GLOSSARY
from tyrefit.errors import ConfigError, TyrefitError, did_you_mean
from tyrefit.rig.drum import Drum
from tyrefit.rig.flat_track import FlatTrack
from tyrefit.rig.measurement import MEASURED_CHANNELS, MeasurementSettings
from tyrefit.rig.quantity import parse_quantity
from tyrefit.rig.realism import KEYS as REALISM_KEYS
from tyrefit.rig.realism import Realism, parse_realism
from tyrefit.rig.surface import SurfaceContact, scale_friction
from tyrefit.rig.tomlfile import check_keys, line_of, parse_toml, read_toml
from tyrefit.rig.transfer import REFERENCES
from tyrefit.tyre import Tyre

RIG_TYPES = ("flat_track", "drum")
VERTICAL_CONTROLS = ("force", "height")
OUTPUT_FORMATS = ("native", "ttc")


@dataclass(frozen=True)
class Limits:
    """What the machine can do (SI): exceeding them is an error, not a warning."""

    max_speed: float = math.inf
    max_alpha: float = math.inf
    max_gamma: float = math.inf
    max_fz: float = math.inf


@dataclass(frozen=True)
class Rig:
    """A virtual rig: surface geometry, friction, control, limits and measurement chain."""

    name: str
    kind: str
    geometry: FlatTrack | Drum
    title: str = ""
    description: str = ""
    friction_scale: float = 1.0
    surface: str = ""
    vertical_control: str = "force"
    limits: Limits = field(default_factory=Limits)
    measurement: MeasurementSettings = field(default_factory=MeasurementSettings)
    output_format: str = "native"
    settings: Mapping[str, Any] = field(default_factory=dict)
    source: str | None = None

    @property
    def curvature(self) -> float:
        """Surface curvature under the tyre [1/m] (0 flat, ±1/R_d on a drum)."""
        return self.geometry.curvature

    def prepare(self, tyre: Tyre) -> SurfaceContact:
        """The tyre as this rig's surface presents it (friction scale, drum correction)."""
        contact = self.geometry.prepare(scale_friction(tyre, self.friction_scale))
        if self.friction_scale != 1.0:
            note = f"note: surface friction scale {self.friction_scale:g} applied"
            return SurfaceContact(contact.tyre, contact.curvature, contact.free_radius,
                                  (note, *contact.notes))
        return contact

    def describe(self) -> dict[str, Any]:
        """Everything about the rig for the metadata of a file (SI values)."""
        m = self.measurement
        return {
            "name": self.name, "type": self.kind, "title": self.title,
            "source": self.source, "surface": self.surface,
            "friction_scale": self.friction_scale,
            "vertical_control": self.vertical_control, **self.geometry.describe(),
            "sample_rate": m.sample_rate, "filter_cutoff": m.filter_cutoff,
            "filter_order": m.filter_order, "moment_reference": m.moment_reference,
            "noise": dict(m.noise), "offset": dict(m.offset),
            "resolution": dict(m.resolution),
            "crosstalk": {k: dict(v) for k, v in m.crosstalk.items()},
            "settings": dict(self.settings),
            **({"realism": m.realism.describe()} if m.realism is not None else {}),
        }


# --------------------------------------------------------------------------------------
# schema: table → key → reader(value) → python value
# --------------------------------------------------------------------------------------
Reader = Callable[[Any], Any]


def _text(value: Any) -> str:
    if not isinstance(value, str):
        raise ConfigError(f"expected text, not {value!r}")
    return value


def _choice(*choices: str) -> Reader:
    def read(value: Any) -> str:
        if value not in choices:
            raise ConfigError(f"'{value}' is not one of {', '.join(choices)}",
                              hint=did_you_mean(str(value), choices))
        return value
    return read


def _number(minimum: float = -math.inf, positive: bool = False,
            maximum: float = math.inf) -> Reader:
    def read(value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"expected a number, not {value!r}")
        x = float(value)
        if not math.isfinite(x) or x < minimum or (positive and x <= 0) or abs(x) > maximum:
            why = (" (it must be positive)" if positive and x <= 0 else
                   f" (at most {maximum:g} in size)" if abs(x) > maximum else "")
            raise ConfigError(f"{x:g} is out of range{why}")
        return x
    return read


def _integer(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ConfigError(f"expected a non-negative whole number, not {value!r}")
    return int(value)


#: the largest magnitude [SI] a rig setting of each dimension may have: beyond it the
#: number is a typo (a unit slip or an exponent), and the map it makes is NaN or nonsense
PLAUSIBLE = {"force": 1e6, "moment": 1e5, "length": 100.0, "angle": math.pi,
             "pressure": 1e7, "speed": 200.0, "angular_speed": 1e4, "frequency": 1e5,
             "temperature": 1e3}


def _quantity(dimension: str, positive: bool = False, non_negative: bool = False,
              low: float = 0.0, high: float | None = None) -> Reader:
    def read(value: Any) -> float:
        q = parse_quantity(value, dimension, relative=False)
        if positive and not q.si > 0:
            raise ConfigError(f"{q} must be positive")
        if non_negative and q.si < 0:
            raise ConfigError(f"{q} must not be negative")
        limit = PLAUSIBLE.get(dimension, math.inf) if high is None else high
        if not math.isfinite(q.si) or abs(q.si) > limit or (low and abs(q.si) < low):
            raise ConfigError(f"{q} is not a plausible {dimension.replace('_', ' ')} for "
                              "a rig setting" + (f" (between {low:g} and {limit:g} in SI)"
                                                 if low else f" (at most {limit:g} in SI)"))
        return q.si
    return read


def _channel_table(non_negative: bool) -> Reader:
    def read(value: Any) -> dict[str, float]:
        if not isinstance(value, Mapping):
            raise ConfigError("expected a table of channels, e.g. { fx = '10 N' }")
        out = {}
        for name, item in value.items():
            if name not in MEASURED_CHANNELS:
                raise ConfigError(f"unknown channel '{name}'",
                                  hint=did_you_mean(name, MEASURED_CHANNELS)
                                  or "channels: " + ", ".join(MEASURED_CHANNELS))
            out[name] = _quantity(GLOSSARY[name].dimension, non_negative=non_negative)(item)
        return out
    return read


def _crosstalk(value: Any) -> dict[str, dict[str, float]]:
    if not isinstance(value, Mapping):
        raise ConfigError("expected a table, e.g. crosstalk = { fx = { fz = 0.002 } }")
    out: dict[str, dict[str, float]] = {}
    for target, sources in value.items():
        if target not in MEASURED_CHANNELS or not isinstance(sources, Mapping):
            raise ConfigError(f"crosstalk.{target} must name a channel table",
                              hint=did_you_mean(str(target), MEASURED_CHANNELS)
                              or "e.g. crosstalk = { fx = { fz = 0.002 } }")
        out[target] = {}
        for source, k in sources.items():
            if source not in MEASURED_CHANNELS:
                raise ConfigError(f"unknown channel '{source}' in crosstalk.{target}",
                                  hint=did_you_mean(source, MEASURED_CHANNELS))
            if GLOSSARY[source].dimension != GLOSSARY[target].dimension:
                raise ConfigError(f"crosstalk.{target}.{source} mixes a "
                                  f"{GLOSSARY[source].dimension} into a "
                                  f"{GLOSSARY[target].dimension}",
                                  hint="crosstalk factors couple channels of one kind, "
                                  "e.g. forces into forces")
            out[target][source] = _number(maximum=1.0)(k)
    return out


SCHEMA: dict[str, dict[str, Reader]] = {
    "rig": {"name": _text, "type": _choice(*RIG_TYPES), "title": _text,
            "description": _text},
    "surface": {"friction_scale": _number(positive=True, maximum=5.0),
                "description": _text},
    # any large drum is a drum (1e12 m is the flat-track limit of the validation)
    "drum": {"radius": _quantity("length", low=0.05, high=math.inf),
             "side": _choice("outside", "inside")},
    "control": {"vertical": _choice(*VERTICAL_CONTROLS)},
    "limits": {"max_speed": _quantity("speed", positive=True),
               "max_alpha": _quantity("angle", positive=True),
               "max_gamma": _quantity("angle", positive=True),
               "max_fz": _quantity("force", positive=True)},
    "measurement": {"sample_rate": _quantity("frequency", positive=True),
                    "filter_cutoff": _quantity("frequency", non_negative=True),
                    "filter_order": _integer, "moment_reference": _choice(*REFERENCES),
                    "seed": _integer, "noise": _channel_table(non_negative=True),
                    "offset": _channel_table(non_negative=False),
                    "resolution": _channel_table(non_negative=True),
                    "crosstalk": _crosstalk, "realism": parse_realism},
    "output": {"format": _choice(*OUTPUT_FORMATS)},
}
#: tables of free channel keys, where --set may reach one level (two for crosstalk) deeper
_DEEP = {("measurement", "noise"): 1, ("measurement", "offset"): 1,
         ("measurement", "resolution"): 1, ("measurement", "crosstalk"): 2}
#: keys that take a value or a table (``realism = "lab"``, ``realism.ripple = false``)
_VALUE_OR_TABLE = {("measurement", "realism"): ("preset", REALISM_KEYS)}


# --------------------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------------------
def load_rig(path: str | Path, overrides: Sequence[str] = ()) -> Rig:
    """Read a rig file; ``overrides`` are ``"dotted.key=value"`` settings applied first."""
    doc, text = read_toml(path, "rig")
    return _located(doc, text, Path(path), overrides)


def parse_rig(text: str, *, source: str | Path | None = None,
              overrides: Sequence[str] = ()) -> Rig:
    """Read a rig from TOML text (``source`` names the file in errors)."""
    return _located(parse_toml(text, source), text, source, overrides)


def _located(doc, text, source, overrides) -> Rig:
    apply_overrides(doc, overrides)
    try:
        return _build(doc, text, source)
    except TyrefitError as exc:
        raise exc.located(path=source) from None


def apply_overrides(doc: dict[str, Any], overrides: Sequence[str]) -> None:
    """Set ``"table.key=value"`` items in the raw document (strict dotted keys).

    Values: a number (``0.854``, bare = SI), ``true``/``false``, or text (``"5 N"``,
    ``inside``). Errors say which ``--set`` item is wrong and suggest the key meant.
    """
    for item in overrides:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(f"cannot read --set '{item}'",
                              hint="write KEY=VALUE, e.g. --set drum.radius=0.854")
        parts = key.split(".")
        table = parts[0]
        if table not in SCHEMA:
            raise ConfigError(f"--set {key}: the rig file has no table '{table}'",
                              hint=did_you_mean(table, SCHEMA)
                              or "tables: " + ", ".join(SCHEMA))
        if len(parts) < 2:
            raise ConfigError(f"--set {key}: name a key inside [{table}]",
                              hint="keys: " + ", ".join(f"{table}.{k}" for k in SCHEMA[table]))
        name = parts[1]
        if name not in SCHEMA[table]:
            raise ConfigError(f"--set {key}: [{table}] has no key '{name}'",
                              hint=did_you_mean(name, SCHEMA[table])
                              or "keys: " + ", ".join(SCHEMA[table]))
        if (table, name) in _VALUE_OR_TABLE:
            _set_value_or_table(doc.setdefault(table, {}), key, table, parts[1:],
                                raw.strip())
            continue
        depth = _DEEP.get((table, name), 0)
        if len(parts) != 2 + depth:
            example = {1: f"{table}.{name}.fy", 2: f"{table}.{name}.fx.fz"}.get(depth, key)
            raise ConfigError(f"--set {key}: expected a key like '{example}'")
        node = doc.setdefault(table, {})
        for part in parts[1:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"--set {key}: '{part}' is not a table in the rig file")
        node[parts[-1]] = _typed(raw.strip())


def _set_value_or_table(node: dict[str, Any], key: str, table: str, parts: Sequence[str],
                        raw: str) -> None:
    """``name=value`` sets the table's default key (``preset``) when a table is already
    there; ``name.sub=value`` turns a value already there into ``{preset: value}``."""
    name = parts[0]
    default, keys = _VALUE_OR_TABLE[(table, name)]
    current = node.get(name)
    if len(parts) == 1:
        if isinstance(current, dict):
            current[default] = _typed(raw)
        else:
            node[name] = _typed(raw)
        return
    if len(parts) != 2:
        raise ConfigError(f"--set {key}: expected a key like '{table}.{name}.{keys[1]}'")
    if parts[1] not in keys:
        raise ConfigError(f"--set {key}: {name} has no key '{parts[1]}'",
                          hint=did_you_mean(parts[1], keys) or "keys: " + ", ".join(keys))
    if not isinstance(current, dict):
        current = node[name] = {} if current is None else {default: current}
    current[parts[1]] = _typed(raw)


def _typed(text: str) -> Any:
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text.strip("'\"")


def _build(doc: dict[str, Any], text: str, source) -> Rig:
    check_keys(doc, SCHEMA, "a rig file", text)
    values: dict[str, dict[str, Any]] = {}
    for table, keys in SCHEMA.items():
        raw = doc.get(table, {})
        if not isinstance(raw, dict):
            raise ConfigError(f"'{table}' must be a table", line=line_of(text, table))
        check_keys(raw, keys, f"[{table}]", text)
        values[table] = {}
        for key, value in raw.items():
            try:
                values[table][key] = keys[key](value)
            except TyrefitError as exc:
                exc.message = f"{table}.{key}: {exc.message}"
                raise exc.located(line=line_of(text, key)) from None
    head = values["rig"]
    kind = head.get("type", "flat_track")
    if kind == "drum":
        if "radius" not in values["drum"]:
            raise ConfigError("a drum rig needs [drum] radius",
                              hint="radius = '0.8534 m' (the 1.707 m SAE drum)")
        try:
            geometry: FlatTrack | Drum = Drum(values["drum"]["radius"],
                                              values["drum"].get("side", "outside"))
        except TyrefitError as exc:
            raise exc.located(line=line_of(text, "radius")) from None
    else:
        if doc.get("drum"):
            raise ConfigError("a flat-track rig has no [drum] table",
                              line=line_of(text, "drum"),
                              hint="set [rig] type = 'drum' for a drum rig")
        geometry = FlatTrack()
    m = values["measurement"]
    settings = MeasurementSettings(**m)
    if settings.filter_cutoff and settings.filter_cutoff >= settings.sample_rate / 2:
        raise ConfigError(
            f"the filter cut-off {settings.filter_cutoff:g} Hz must be below half the "
            f"sample rate ({settings.sample_rate / 2:g} Hz)",
            line=line_of(text, "filter_cutoff"))
    if settings.filter_cutoff and not 1 <= settings.filter_order <= 10:
        raise ConfigError("filter_order must be between 1 and 10",
                          line=line_of(text, "filter_order"))
    name = head.get("name") or (Path(source).stem if source else kind)
    return Rig(
        name=name, kind=kind, geometry=geometry, title=head.get("title", ""),
        description=head.get("description", ""),
        friction_scale=values["surface"].get("friction_scale", 1.0),
        surface=values["surface"].get("description", ""),
        vertical_control=values["control"].get("vertical", "force"),
        limits=Limits(**values["limits"]), measurement=settings,
        output_format=values["output"].get("format", "native"),
        settings={t: {k: x.describe() if isinstance(x, Realism) else x
                      for k, x in v.items()} for t, v in values.items() if v},
        source=str(source) if source is not None else None)
