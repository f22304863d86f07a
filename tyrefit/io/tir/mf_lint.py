"""Magic Formula checks of a ``.tir`` parameter set (used by ``tyrefit check``).

Sign and range checks of the ISO-W (TYDEX W-axis) Magic Formula, then the coefficient
checks of :func:`tyrefit.models.mf.checks.check_coefficients` (C > 0, D > 0, E <= 1 over
the load range, zero stiffnesses). Severity ``error``: the equations give NaN, inf or an
empty input range; ``warning``: suspicious but evaluable.

File settings other tools act on are explained, not acted on: ``TYRESIDE`` (tyrefit, like
MFeval, evaluates the coefficients as written in ISO-W; ADAMS mirrors a tyre mounted on
the other side), ``USE_MODE`` (ADAMS's slip-force digit and its sign; coefficient errors
in a channel that USE_MODE leaves out, such as the zero Fx data of a ``USE_MODE = 2``
file, become warnings), and dimensional items far outside any tyre's range, which point
at a wrong ``[UNITS]`` entry.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

from tyrefit.core import Finding
from tyrefit.params import ParameterSet

#: (minimum, maximum) pairs of the validity ranges
RANGES = (("FZMIN", "FZMAX"), ("KPUMIN", "KPUMAX"), ("ALPMIN", "ALPMAX"),
          ("CAMMIN", "CAMMAX"), ("PRESMIN", "PRESMAX"))
#: must be > 0: divisors of the equations
POSITIVE = {
    "FNOMIN": "the nominal load Fz0 divides every load term (dfz = (Fz - Fz0')/Fz0')",
    "UNLOADED_RADIUS": "the free radius R0 scales every moment and radius",
    "NOMPRES": "the nominal pressure p0 divides the pressure term dpi = (p - p0)/p0",
    "LFZO": "Fz0' = FNOMIN·LFZO divides every load term",
}
#: must not be negative; zero vertical stiffness leaves deflection and radii undefined
STIFFNESSES = ("VERTICAL_STIFFNESS", "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS",
               "YAW_STIFFNESS", "BOTTOM_STIFF")
#: items of other dialects (MF 5.x / PAC2002) that the tyrefit MF equations do not use,
#: with their neutral value: a file that sets them otherwise behaves differently elsewhere
UNUSED_ITEMS = {"LGAX": 1.0, "LGAY": 1.0, "LGAZ": 1.0, "LGYR": 1.0, "LCZ": 1.0, "LIP": 1.0,
                "LKG": 1.0, "QPX1": 0.0, "QPZ1": 0.0, "QPZ2": 0.0}


#: plausible SI ranges of dimensional items: outside them the [UNITS] are likely wrong
PLAUSIBLE = {
    "UNLOADED_RADIUS": (0.05, 2.5, "length"),
    "FNOMIN": (20.0, 3.0e5, "force"),
    "VERTICAL_STIFFNESS": (1.0e3, 1.0e8, "force/length"),
    "NOMPRES": (1.0e4, 5.0e6, "pressure"),
    "INFLPRES": (1.0e4, 5.0e6, "pressure"),
    "LONGVL": (0.1, 150.0, "length/time"),
}
#: USE_MODE slip-force digit → (what ADAMS computes, spec groups it leaves out)
_FX = frozenset({"fx0", "fx_combined", "my"})
_FY = frozenset({"fy0", "fy_combined", "mz0", "mz_combined", "mx"})
_COMBINED = frozenset({"fx_combined", "fy_combined", "mz_combined"})
USE_MODES = {
    0: ("Fz only, no Magic Formula forces", _FX | _FY),
    1: ("Fx and My only", _FY),
    2: ("Fy, Mx and Mz only", _FX),
    3: ("uncombined forces and moments", _COMBINED),
    4: ("combined forces and moments", frozenset()),
}
TYRESIDES = ("LEFT", "RIGHT", "UNKNOWN", "SYMMETRIC", "")


def lint(params: ParameterSet, model_name: str) -> list[Finding]:
    """All Magic Formula findings for ``params`` of model ``model_name`` (mf52/61/62)."""
    version = model_name.lower().removeprefix("mf")
    lines = params.meta.get("lines", {})
    findings = [*_signs(params, version), *_ranges(params, version), *_unused(params),
                *_tables(params), *_tyre_side(params), *_plausible_units(params)]
    notes, unused_groups = _use_mode(params)
    findings = [_at(f, lines) for f in findings + notes]
    checks = [_unused_channel(f, params, unused_groups)
              for f in coefficient_checks(params, version)]
    return findings + [_at(f, lines) for f in checks]


def _extra(params: ParameterSet, key: str) -> object:
    """The extra item ``key`` (any spelling of it in the file), or None."""
    return next((v for k, v in params.extras.items() if k.upper() == key), None)


def _tyre_side(params: ParameterSet) -> Iterator[Finding]:
    """TYRESIDE names the side the tyre was measured on. ADAMS mirrors a tyre mounted on
    the other side; MFeval and tyrefit evaluate the coefficients as written (ISO-W)."""
    side = _extra(params, "TYRESIDE")
    if side is None:
        return
    text = str(side).strip().upper()
    if text == "RIGHT":
        yield Finding("info", "TYRESIDE = 'RIGHT': the coefficients are evaluated as "
                      "written, in ISO-W, as MFeval does (ADAMS mirrors the tyre when it is "
                      "mounted on the other side; tyrefit.conventions.mirror does that for "
                      "outputs)", "TYRESIDE")
    elif text not in TYRESIDES:
        yield Finding("warning", f"TYRESIDE = {side!r} is not LEFT or RIGHT; the "
                      "coefficients are evaluated as written (ISO-W)", "TYRESIDE")


def _use_mode(params: ParameterSet) -> tuple[list[Finding], frozenset[str]]:
    """Notes on the ADAMS USE_MODE switch (last digit: the slip forces computed; negative:
    mirrored characteristics) and the parameter groups ADAMS would not use."""
    if "USE_MODE" in params.defaulted:
        return [], frozenset()
    mode = params["USE_MODE"]
    if not math.isfinite(mode) or not float(mode).is_integer():
        return [Finding("warning", f"USE_MODE = {mode:g} is not a whole number",
                        "USE_MODE")], frozenset()
    digit = abs(int(mode)) % 10
    out = []
    if mode < 0:
        out.append(Finding("warning", f"USE_MODE = {mode:g} < 0: ADAMS mirrors the tyre "
                           "characteristics; tyrefit evaluates the coefficients as written "
                           "(ISO-W) and does not mirror", "USE_MODE"))
    what, groups = USE_MODES.get(digit, (None, frozenset()))
    if what is None:
        out.append(Finding("warning", f"USE_MODE = {mode:g}: last digit {digit} names no "
                           "ADAMS slip-force mode (0-4)", "USE_MODE"))
    elif groups:
        out.append(Finding("info", f"USE_MODE = {mode:g}: ADAMS computes {what} from this "
                           "file; tyrefit evaluates every channel (the coefficients ADAMS "
                           "leaves out may be placeholders)", "USE_MODE"))
    return out, groups


def _unused_channel(finding: Finding, params: ParameterSet,
                    unused_groups: frozenset[str]) -> Finding:
    """A coefficient error in a group USE_MODE leaves out becomes a warning."""
    if finding.severity != "error" or finding.parameter not in params.spec:
        return finding
    if params.spec[finding.parameter].group not in unused_groups:
        return finding
    mode = params["USE_MODE"]
    return Finding("warning", f"{finding.message} (USE_MODE = {mode:g}: ADAMS does not "
                   "compute this channel from the file; tyrefit's output for it is not "
                   "meaningful)", finding.parameter, finding.line, finding.details)


def _plausible_units(params: ParameterSet) -> Iterator[Finding]:
    """Dimensional items far outside any tyre's range: a [UNITS] entry is likely wrong."""
    declared = params.meta.get("units", {})
    for name, (low, high, dimension) in PLAUSIBLE.items():
        value = params.get(name)
        if value is None or name in params.defaulted or low <= value <= high:
            continue
        units = ", ".join(f"{k} = '{v}'" for k, v in declared.items()) or "none, so SI"
        unit = params.spec[name].unit
        yield Finding("warning", f"{name} = {value:g} {unit} is outside the plausible "
                      f"range [{low:g}, {high:g}] {unit}: check the {dimension} unit of "
                      f"[UNITS] (declared: {units})", name)


def coefficient_checks(params: ParameterSet, version: str) -> list[Finding]:
    """:func:`tyrefit.models.mf.checks.check_coefficients`, or a note if not installed."""
    try:
        from tyrefit.models.mf.checks import check_coefficients
    except ModuleNotFoundError as exc:
        if exc.name != "tyrefit.models.mf.checks":
            raise
        return [Finding("info", "Magic Formula coefficient checks (C > 0, D > 0, E <= 1 over "
                        "the load range) are not available in this tyrefit build")]
    return list(check_coefficients(params, version))


def _at(finding: Finding, lines: dict[str, int]) -> Finding:
    if finding.line is None and finding.parameter in lines:
        return Finding(finding.severity, finding.message, finding.parameter,
                       lines[finding.parameter], finding.details)
    return finding


def _signs(params: ParameterSet, version: str) -> Iterator[Finding]:
    for name, why in POSITIVE.items():
        value = params.get(name)
        if value is not None and not value > 0:
            yield Finding("error", f"{name} = {value:g} must be positive: {why}", name)
    for name in STIFFNESSES:
        value = params.get(name)
        if value is not None and value < 0:
            yield Finding("error", f"{name} = {value:g} is negative", name)
    if params.get("VERTICAL_STIFFNESS") == 0.0:
        yield Finding("error", "VERTICAL_STIFFNESS = 0: vertical deflection, loaded and "
                      "effective rolling radius are undefined (division by Cz)",
                      "VERTICAL_STIFFNESS")
    width = params.get("WIDTH")
    if width is not None and width < 0:
        yield Finding("error", f"WIDTH = {width:g} is negative", "WIDTH")
    elif width == 0.0:
        yield Finding("warning", "WIDTH = 0: the contact-patch width is zero", "WIDTH")
    yield from _cornering_sign(params, version)
    pdy1 = params.get("PDY1")
    if pdy1 is not None and pdy1 < 0:
        yield Finding("warning", f"PDY1 = {pdy1:g} < 0 (negative lateral friction): pure-slip "
                      "Fy is unchanged under (Dy, By) → (-Dy, -By), but MFeval's limit mode "
                      "forces muy positive", "PDY1")


def _tables(params: ParameterSet) -> Iterator[Finding]:
    """MFeval's readTIR skips rows only in [SHAPE]; any other table stops it."""
    others = [k for k in params.extras if k.startswith("[") and k != "[SHAPE]"]
    if others:
        yield Finding("warning", ", ".join(others) + ": MFeval 4.0's readTIR accepts rows "
                      "without '=' only in [SHAPE] and fails on these tables (Chrono reads "
                      "them; tyrefit keeps them)")


def _unused(params: ParameterSet) -> Iterator[Finding]:
    upper = {key.upper(): value for key, value in params.extras.items()}
    for name, neutral in UNUSED_ITEMS.items():
        value = upper.get(name)
        if isinstance(value, float) and value != neutral:
            yield Finding("warning", f"{name} = {value:g} is kept but not used by the Magic "
                          f"Formula equations here (neutral value {neutral:g})", name)


def _cornering_sign(params: ParameterSet, version: str) -> Iterator[Finding]:
    """ISO-W: Kya = PKY1·Fz0·sin(PKY4·atan(Fz/(PKY2·Fz0))) < 0 at the nominal load
    (Pacejka 2012, eq. 4.E25; MF 5.2 has the constant PKY4 = 2)."""
    pky1, pky2 = params.get("PKY1"), params.get("PKY2")
    if pky1 is None or pky2 is None:
        return
    pky4 = params.get("PKY4", 2.0) if version != "52" else 2.0
    ratio = math.atan(1.0 / pky2) if pky2 != 0 else math.pi / 2
    kya_sign = pky1 * math.sin(pky4 * ratio)
    shape = f"PKY1 = {pky1:g}" + (f", PKY4 = {pky4:g}" if version != "52" else "")
    if kya_sign > 0:
        yield Finding("warning", f"positive cornering stiffness at FNOMIN ({shape}, PKY2 = "
                      f"{pky2:g}): ISO-W (TYDEX W-axis) files give Fy < 0 for alpha > 0, "
                      "so Kya < 0; is the file in an SAE or adapted convention?", "PKY1")
    elif kya_sign == 0:
        yield Finding("warning", f"zero cornering stiffness at FNOMIN ({shape}, PKY2 = "
                      f"{pky2:g})", "PKY1")


def _ranges(params: ParameterSet, version: str) -> Iterator[Finding]:
    for low_name, high_name in RANGES:
        low, high = params.get(low_name), params.get(high_name)
        if low is None or high is None:
            continue
        if low > high:
            yield Finding("error", f"inverted range: {low_name} = {low:g} > {high_name} = "
                          f"{high:g} (limit mode clamps to an empty range)", low_name)
        elif low == high:
            yield Finding("warning", f"empty range: {low_name} = {high_name} = {low:g} "
                          "(limit mode clamps every input to it)", low_name)
    fnomin, fzmin, fzmax = params.get("FNOMIN"), params.get("FZMIN"), params.get("FZMAX")
    if None not in (fnomin, fzmin, fzmax) and fzmin <= fzmax and not fzmin <= fnomin <= fzmax:
        yield Finding("warning", f"FNOMIN = {fnomin:g} N is outside [FZMIN, FZMAX] = "
                      f"[{fzmin:g}, {fzmax:g}]", "FNOMIN")
    kpumin, kpumax = params.get("KPUMIN"), params.get("KPUMAX")
    if kpumax is not None and kpumax <= 0 and kpumin is not None and kpumin < kpumax:
        yield Finding("warning", f"KPUMAX = {kpumax:g}: driving slip (kappa > 0) is clamped "
                      f"to {kpumax:g} in limit mode (braking-only data?)", "KPUMAX")
    if kpumin is not None and kpumin >= 0 and kpumax is not None and kpumin < kpumax:
        yield Finding("warning", f"KPUMIN = {kpumin:g}: braking slip (kappa < 0) is clamped "
                      f"to {kpumin:g} in limit mode (driving-only data?)", "KPUMIN")
    if version == "52":
        return
    p, pmin, pmax = params.get("INFLPRES"), params.get("PRESMIN"), params.get("PRESMAX")
    if None not in (p, pmin, pmax) and pmin <= pmax and not pmin <= p <= pmax:
        yield Finding("warning", f"INFLPRES = {p:g} Pa is outside [PRESMIN, PRESMAX] = "
                      f"[{pmin:g}, {pmax:g}]", "INFLPRES")
