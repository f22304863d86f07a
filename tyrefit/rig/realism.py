"""Lab realism: what a real rig run carries besides the tyre (``[measurement] realism``).

``realism = "lab"`` in a rig file's ``[measurement]`` table (``--set
measurement.realism=lab`` on ``tyrefit sweep``) switches on every effect below with the
default sizes (from measured consortium-style flat-track runs of FSAE tyres); a table
``[measurement.realism]`` switches effects one by one and changes their sizes
(``ripple = false``, ``fx_offset = "-420 N"``; ``preset = "off"`` starts from no effect).
Every effect is deterministic for a seed (the rig's noise seed, or ``--seed``), each from
its own random stream, so switching one effect off leaves the others as they were.

Physical effects (the tyre sees them: the model runs at the actual load, pressure and
friction):

* ``lag`` — load control follows its set point through a first-order lag
  (``lag_time``, 0.2 s): load steps and the spring-rate ramps lag;
* ``drift`` — the load wanders within sweeps: ``drift_size`` (1.5 %) slow wander of
  period ``drift_period`` (9 s), plus ``drift_slip`` (3 %) at full slip, growing as
  ``(alpha/12 deg)^2 + (kappa/0.2)^2`` (at most 1);
* ``temperature`` — a first-order tread thermal model: heating by the frictional power
  ``|Fx·kappa·Vx| + |Fy·tan(alpha)·Vx| + |My·Omega|`` into ``heat_capacity``
  (1800 J/K), cooling to ``ambient`` (25 °C) with ``cooling_time`` (120 s), from
  ``start_temperature`` (30 °C); the heating is computed once at the set points before
  the run (one model call);
* ``pressure`` — the inflation gas follows the tread (``gas_share`` 0.25 of the tread's
  rise over ambient) and the pressure follows the gas law at the held (cold-set)
  pressure: +8 kPa at 85 kPa for a tread 60 K above ambient;
* ``grip`` — friction scales with tread temperature as
  ``1 - grip_loss·((T - grip_temperature)/50 K)^2`` (``grip_loss`` 5 %,
  ``grip_temperature`` 85 °C), applied to the model's friction parameters
  (the model's ``traits.friction``) per sample, in steps of 0.1 %;
* ``cold_sweep`` — the first measurement condition (the block of the first slip-angle or
  slip-ratio sweep outside the conditioning runs) starts after an unrecorded pause with
  the tread at ``cold_temperature`` (35 °C): its sweeps are run on a cold tyre;
* ``ripple`` — once-per-revolution force and moment variation (non-uniformity) at the
  wheel's spin frequency ``Omega/2pi`` with a 2nd harmonic of ``ripple_harmonic`` (0.25)
  of the first: ``ripple_fx`` 15 N, ``ripple_fy`` 20 N, ``ripple_fz`` 25 N,
  ``ripple_mx`` 3 N·m (the size of Mx itself at light load), ``ripple_my`` 0.3 N·m,
  ``ripple_mz`` 1.5 N·m, ``ripple_rl`` 0.1 mm; added before the measurement chain (the
  rig's low-pass filter acts on it).

Data-system effects:

* ``offset`` — a steady Fx offset ``fx_offset`` (−40 N; −420 N was seen on one run);
* ``gaps`` — ``gap_count`` (45) time gaps of ``gap_min`` to ``gap_max`` (0.1–2 s,
  log-uniform) of missing samples;
* ``repeats`` — ``repeat_count`` (5) samples stamped with the time of the sample before;
* ``lab_columns`` — the written file holds only what a lab file holds (no set points, no
  step index); tread, ambient and road temperatures are added (TSTC, TSTI, TSTO, AMBTMP,
  RST in the TTC-like layout).

The ground truth stays in the Python result: ``RigRun.truth`` (rows matching the data)
gains ``phase`` (``conditioning``, ``spring_rate``, ``free_roll``, ``cold_sweep``,
``measurement``), the set points (``fz_set alpha_set gamma_set p_set vs_set``, the
programme's, before lag and drift), ``vs``, ``tread_temperature`` and ``friction_scale``;
``RigRun.metadata["realism"]`` holds the settings and what was done (gap and repeat
counts, the tyre's vertical stiffness over the spring-rate ramps). A run is in the
conditioning phase when its name starts with ``conditioning`` or ``warm_up`` (or the step
is a warm-up); a load sweep (``Sweep fz ...``) is a spring-rate ramp.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
from scipy import signal

from tyrefit.errors import ConfigError, did_you_mean
from tyrefit.rig.quantity import parse_quantity

PRESETS = ("lab", "off")
#: the effects, each switched by a key of its own name
SWITCHES = ("ripple", "lag", "drift", "temperature", "pressure", "grip", "cold_sweep",
            "offset", "gaps", "repeats", "lab_columns")
#: runs whose name starts with one of these are conditioning (warm-up) runs
CONDITIONING_RUNS = ("conditioning", "warm_up")
PHASES = ("conditioning", "spring_rate", "free_roll", "cold_sweep", "measurement")
#: channels that carry once-per-revolution ripple
RIPPLE_CHANNELS = ("fx", "fy", "fz", "mx", "my", "mz", "rl")
#: slips at which the slip part of the load drift is full [rad, -]
DRIFT_ALPHA = math.radians(12.0)
DRIFT_KAPPA = 0.2
#: temperature distance from the grip optimum at which ``grip_loss`` applies [K]
GRIP_SPAN = 50.0
#: per-sample friction scales are rounded to this step (one model call per level)
FRICTION_STEP = 1e-3
#: atmospheric pressure for the gas law on gauge pressures [Pa]
ATMOSPHERE = 101325.0
KELVIN = 273.15
#: inboard/outboard tread temperature split per radian of inclination [1/rad]
CAMBER_SPLIT = 2.0
#: share of the tread's rise over ambient the road surface (RST) shows [-]
ROAD_SHARE = 0.1
#: sensor noise of the temperature channels [K]
TEMPERATURE_NOISE = 0.3
#: random stream of each effect (the seed sequence is (seed, stream))
_STREAMS = {"drift": 1, "ripple": 2, "temperature": 3, "gaps": 4, "repeats": 5}
#: columns a lab file does not hold (dropped with ``lab_columns``)
SET_POINT_COLUMNS = ("step", "fz_set", "alpha_set", "gamma_set", "p_set", "vs_set", "vs")
#: extra channels written in the TTC layout (the glossary has TSTC and AMBTMP)
TEMPERATURE_UNITS = {"ttc_tsti": "degC", "ttc_tsto": "degC", "ttc_rst": "degC"}


@dataclass(frozen=True)
class Realism:
    """Switches and sizes of the lab-realism effects (SI, temperatures in °C; the module
    docstring says what each does). The defaults are the ``"lab"`` preset."""

    ripple: bool = True
    ripple_fx: float = 15.0
    ripple_fy: float = 20.0
    ripple_fz: float = 25.0
    ripple_mx: float = 3.0
    ripple_my: float = 0.3
    ripple_mz: float = 1.5
    ripple_rl: float = 1e-4
    ripple_harmonic: float = 0.25
    lag: bool = True
    lag_time: float = 0.2
    drift: bool = True
    drift_size: float = 0.015
    drift_slip: float = 0.03
    drift_period: float = 9.0
    temperature: bool = True
    ambient: float = 25.0
    start_temperature: float = 30.0
    heat_capacity: float = 2200.0
    cooling_time: float = 60.0
    pressure: bool = True
    gas_share: float = 0.2
    grip: bool = True
    grip_temperature: float = 85.0
    grip_loss: float = 0.05
    cold_sweep: bool = True
    cold_temperature: float = 35.0
    offset: bool = True
    fx_offset: float = -40.0
    gaps: bool = True
    gap_count: int = 45
    gap_min: float = 0.1
    gap_max: float = 2.0
    repeats: bool = True
    repeat_count: int = 5
    lab_columns: bool = True

    @property
    def any_effect(self) -> bool:
        return any(getattr(self, name) for name in SWITCHES)

    @property
    def heats(self) -> bool:
        """Whether the tread temperature is modelled (pressure, grip and the cold sweep
        act through it)."""
        return self.temperature

    def describe(self) -> dict[str, Any]:
        """The settings for a file's metadata."""
        return asdict(self)


# --------------------------------------------------------------------------------------
# reading the [measurement] realism value
# --------------------------------------------------------------------------------------
def _switch(value: Any) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(f"expected true or false, not {value!r}")
    return value


def _sized(dimension: str, low: float = -math.inf, high: float = math.inf,
           positive: bool = False) -> Callable[[Any], float]:
    def read(value: Any) -> float:
        q = parse_quantity(value, dimension, relative=False)
        if not low <= q.si <= high or (positive and q.si <= 0):
            span = "positive" if positive else f"between {low:g} and {high:g} (SI)"
            raise ConfigError(f"{q} is out of range (it must be {span})")
        return q.si
    return read


def _count(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ConfigError(f"expected a non-negative whole number, not {value!r}")
    return int(value)


def _heat_capacity(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ConfigError(f"expected a positive number of J/K, not {value!r}")
    return float(value)


_KEYS: dict[str, Callable[[Any], Any]] = {
    **{name: _switch for name in SWITCHES},
    **{f"ripple_{ch}": _sized({"rl": "length"}.get(ch, "moment" if ch[0] == "m"
                                                   else "force"), low=0.0)
       for ch in RIPPLE_CHANNELS},
    "ripple_harmonic": _sized("dimensionless", 0.0, 1.0),
    "lag_time": _sized("time", positive=True),
    "drift_size": _sized("dimensionless", 0.0, 0.5),
    "drift_slip": _sized("dimensionless", 0.0, 0.5),
    "drift_period": _sized("time", positive=True),
    "ambient": _sized("temperature", -50.0, 80.0),
    "start_temperature": _sized("temperature", -50.0, 200.0),
    "heat_capacity": _heat_capacity,
    "cooling_time": _sized("time", positive=True),
    "gas_share": _sized("dimensionless", 0.0, 1.0),
    "grip_temperature": _sized("temperature", -50.0, 250.0),
    "grip_loss": _sized("dimensionless", 0.0, 0.5),
    "cold_temperature": _sized("temperature", -50.0, 200.0),
    "fx_offset": _sized("force"),
    "gap_count": _count,
    "gap_min": _sized("time", positive=True),
    "gap_max": _sized("time", positive=True),
    "repeat_count": _count,
}
#: every key a ``[measurement.realism]`` table may hold
KEYS = ("preset", *_KEYS)


def parse_realism(value: Any) -> Realism | None:
    """Read ``realism = "lab" | "off"`` or a ``[measurement.realism]`` table (``preset``,
    switches, sizes; a table without ``preset`` starts from ``"lab"``). None: no effect."""
    if isinstance(value, str):
        table: Mapping[str, Any] = {"preset": value}
    elif isinstance(value, Mapping):
        table = value
    else:
        raise ConfigError(f"expected 'lab', 'off' or a table, not {value!r}",
                          hint="realism = 'lab', or [measurement.realism] ripple = false")
    preset = table.get("preset", "lab")
    if preset not in PRESETS:
        raise ConfigError(f"preset '{preset}' is not one of {', '.join(PRESETS)}",
                          hint=did_you_mean(str(preset), PRESETS))
    base = Realism() if preset == "lab" else Realism(**{name: False for name in SWITCHES})
    changes = {}
    for key, item in table.items():
        if key == "preset":
            continue
        if key not in _KEYS:
            raise ConfigError(f"realism has no key '{key}'",
                              hint=did_you_mean(key, KEYS) or "keys: " + ", ".join(KEYS))
        try:
            changes[key] = _KEYS[key](item)
        except ConfigError as exc:
            exc.message = f"{key}: {exc.message}"
            raise
    realism = replace(base, **changes)
    if realism.gap_min > realism.gap_max:
        raise ConfigError(f"gap_min ({realism.gap_min:g} s) is longer than "
                          f"gap_max ({realism.gap_max:g} s)")
    return realism if realism.any_effect else None


# --------------------------------------------------------------------------------------
# the effects (vectorised; t [s], SI channels)
# --------------------------------------------------------------------------------------
def stream(seed: int, effect: str) -> np.random.Generator:
    """The random stream of one effect for ``seed``."""
    return np.random.default_rng([seed, _STREAMS[effect]])


def first_order(x: np.ndarray, dt: float, tau: float, start: float | None = None
                ) -> np.ndarray:
    """First-order lag of the samples ``x`` [any unit] with time constant ``tau`` [s]
    at step ``dt`` [s], starting from ``start`` (default: ``x[0]``, settled). The input
    is averaged over each step, so a ramp lags by ``tau`` exactly."""
    x = np.asarray(x, dtype=np.float64)
    if x.size == 0:
        return x.copy()
    a = math.exp(-dt / tau)
    y0 = x[0] if start is None else start
    b = 0.5 * (1.0 - a)
    out, _ = signal.lfilter([b, b], [1.0, -a], x, zi=[a * y0 + b * x[0]])
    return out


def load_control(realism: Realism, t: np.ndarray, fz: np.ndarray, alpha: np.ndarray,
                 kappa: np.ndarray, seed: int) -> np.ndarray:
    """The load the rig reaches [N] for the set points ``fz`` (NaN: not load-controlled),
    with the control lag and the drift within sweeps."""
    out = np.array(fz, dtype=np.float64)
    held = np.isfinite(out)
    if not held.any():
        return out
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    if realism.lag:
        out[held] = first_order(out[held], dt, realism.lag_time)
    if realism.drift:
        phase = stream(seed, "drift").uniform(0.0, 2.0 * np.pi, 2)
        w = 2.0 * np.pi * t / realism.drift_period
        slow = realism.drift_size * (0.7 * np.sin(w + phase[0])
                                     + 0.3 * np.sin(2.7 * w + phase[1]))
        k = np.where(np.isfinite(kappa), kappa, 0.0)
        slip = np.minimum(1.0, (alpha / DRIFT_ALPHA) ** 2 + (k / DRIFT_KAPPA) ** 2)
        out *= 1.0 + slow + realism.drift_slip * slip
    return out


def frictional_power(fx: np.ndarray, fy: np.ndarray, my: np.ndarray, kappa: np.ndarray,
                     alpha: np.ndarray, vx: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Power heating the tread [W]: sliding ``|Fx·κ·Vx| + |Fy·tan α·Vx|`` plus rolling
    loss ``|My·Ω|``."""
    return (np.abs(fx * kappa * vx) + np.abs(fy * np.tan(alpha) * vx)
            + np.abs(my * omega))


def tread_temperature(realism: Realism, dt: float, power: np.ndarray,
                      cold_start: int | None) -> np.ndarray:
    """Tread temperature [°C] of the first-order thermal model driven by ``power`` [W];
    at sample ``cold_start`` the tread starts again at ``cold_temperature``."""
    settled = realism.ambient + power * realism.cooling_time / realism.heat_capacity
    if cold_start is None:
        return first_order(settled, dt, realism.cooling_time, realism.start_temperature)
    before = first_order(settled[:cold_start], dt, realism.cooling_time,
                         realism.start_temperature)
    after = first_order(settled[cold_start:], dt, realism.cooling_time,
                        realism.cold_temperature)
    return np.concatenate([before, after])


def inflation_pressure(realism: Realism, p_set: np.ndarray, tread: np.ndarray
                       ) -> np.ndarray:
    """Gauge pressure [Pa]: the held (cold-set) pressure ``p_set`` through the gas law,
    the gas temperature rising by ``gas_share`` of the tread's rise over ambient."""
    gas = realism.ambient + realism.gas_share * (tread - realism.ambient)
    gas_set = realism.ambient + realism.gas_share * (realism.start_temperature
                                                     - realism.ambient)
    return (p_set + ATMOSPHERE) * (gas + KELVIN) / (gas_set + KELVIN) - ATMOSPHERE


def grip_scale(realism: Realism, tread: np.ndarray) -> np.ndarray:
    """Friction scale [-] at the tread temperature [°C], rounded to :data:`FRICTION_STEP`."""
    x = (tread - realism.grip_temperature) / GRIP_SPAN
    scale = np.clip(1.0 - realism.grip_loss * x * x, 0.5, 1.0)
    return np.round(scale / FRICTION_STEP) * FRICTION_STEP


def wheel_angle(t: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Wheel rotation angle [rad]: the trapezoidal integral of ``omega`` [rad/s] over ``t``."""
    steps = 0.5 * (omega[1:] + omega[:-1]) * np.diff(t)
    return np.concatenate(([0.0], np.cumsum(steps)))


def ripple(realism: Realism, t: np.ndarray, omega: np.ndarray, seed: int
           ) -> dict[str, np.ndarray]:
    """Once-per-revolution variation per channel (SI), with its 2nd harmonic; each
    channel has its own random phases."""
    theta = wheel_angle(t, omega)
    phases = stream(seed, "ripple").uniform(0.0, 2.0 * np.pi, (len(RIPPLE_CHANNELS), 2))
    out = {}
    for (ch, (p1, p2)) in zip(RIPPLE_CHANNELS, phases, strict=True):
        amplitude = getattr(realism, f"ripple_{ch}")
        if amplitude:
            out[ch] = amplitude * (np.sin(theta + p1)
                                   + realism.ripple_harmonic * np.sin(2.0 * theta + p2))
    return out


def temperature_channels(realism: Realism, tread: np.ndarray, gamma: np.ndarray,
                         seed: int) -> dict[str, np.ndarray]:
    """Measured tread (centre, inboard, outboard), ambient and road temperatures [°C]
    (inboard hotter for positive ISO-W inclination, by :data:`CAMBER_SPLIT`)."""
    noise = stream(seed, "temperature").standard_normal((5, tread.size)) * TEMPERATURE_NOISE
    rise = tread - realism.ambient
    return {
        "temp_surface": tread + noise[0],
        "ttc_tsti": realism.ambient + rise * (1.0 + CAMBER_SPLIT * gamma) + noise[1],
        "ttc_tsto": realism.ambient + rise * (1.0 - CAMBER_SPLIT * gamma) + noise[2],
        "temp_ambient": realism.ambient + noise[3] / 3.0,
        "ttc_rst": realism.ambient + ROAD_SHARE * rise + noise[4],
    }


def gap_mask(realism: Realism, n: int, sample_rate: float, seed: int) -> np.ndarray:
    """Which of ``n`` samples are kept: ``gap_count`` gaps of ``gap_min``–``gap_max``
    (log-uniform) placed at random, never touching each other or the ends."""
    keep = np.ones(n, dtype=bool)
    count = realism.gap_count if realism.gaps else 0
    if not count:
        return keep
    rng = stream(seed, "gaps")
    seconds = np.exp(rng.uniform(math.log(realism.gap_min), math.log(realism.gap_max),
                                 count))
    lengths = np.maximum(1, np.round(seconds * sample_rate)).astype(np.int64)
    free = n - int(lengths.sum()) - (count + 1)
    if free < 0:
        raise ConfigError(f"realism: {count} gaps of up to {realism.gap_max:g} s do not fit "
                          f"in a run of {n / sample_rate:.0f} s",
                          hint="lower measurement.realism.gap_count or gap_max")
    share = rng.random(count + 1)
    spaces = 1 + np.floor(share / share.sum() * free).astype(np.int64)
    starts = np.cumsum(spaces[:-1]) + np.concatenate(([0], np.cumsum(lengths)[:-1]))
    index = np.repeat(starts, lengths) + (np.arange(int(lengths.sum()))
                                          - np.repeat(np.cumsum(lengths) - lengths, lengths))
    keep[index] = False
    return keep


def repeat_stamps(realism: Realism, t: np.ndarray, seed: int) -> np.ndarray:
    """``t`` [s] with ``repeat_count`` samples (never two in a row, never the first)
    stamped with the time of the sample before."""
    out = np.array(t, dtype=np.float64)
    count = realism.repeat_count if realism.repeats else 0
    if count == 0 or out.size < 2 * count + 2:
        return out
    pairs = stream(seed, "repeats").choice((out.size - 1) // 2, count, replace=False)
    picked = 2 * pairs + 1
    out[picked] = out[picked - 1]
    return out


# --------------------------------------------------------------------------------------
# a lab run: set points before the tyre runs, the data after
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LabRun:
    """The realism of one run: the programme's set points, what the rig made of them,
    the tread temperature and friction per sample, and the phase of every sample."""

    realism: Realism
    seed: int
    phase: np.ndarray
    fz_set: np.ndarray
    p_set: np.ndarray
    set_points: dict[str, np.ndarray]
    tread: np.ndarray | None
    friction: np.ndarray | None

    def loads(self, true: Mapping[str, np.ndarray], t: np.ndarray,
              omega: np.ndarray) -> dict[str, np.ndarray]:
        """The true channels with the ripple and the Fx offset added (SI)."""
        out = dict(true)
        if self.realism.ripple:
            for ch, extra in ripple(self.realism, t, omega, self.seed).items():
                out[ch] = out[ch] + extra
        if self.realism.offset and self.realism.fx_offset:
            out["fx"] = out["fx"] + self.realism.fx_offset
        return out


def sample_phases(segments, segment: np.ndarray, block: np.ndarray,
                  cold_sweep: bool) -> tuple[np.ndarray, int | None]:
    """The phase of every sample, and the first sample of the cold condition (the block
    of the first measurement sweep) when ``cold_sweep``."""
    kinds = []
    for seg in segments:
        if seg.kind == "warm_up" or seg.run.startswith(CONDITIONING_RUNS):
            kinds.append("conditioning")
        elif seg.kind == "sweep" and seg.channel in ("fz", "h"):
            kinds.append("spring_rate")
        elif seg.kind == "free_roll":
            kinds.append("free_roll")
        else:
            kinds.append("measurement")
    per_segment = np.array(kinds, dtype=object)
    cold_start = None
    first = next((s for s, k in zip(segments, kinds, strict=True)
                  if k == "measurement" and s.kind == "sweep"
                  and s.channel in ("alpha", "kappa")), None)
    if cold_sweep and first is not None:
        in_block = [s for s in segments if s.block == first.block]
        cold_start = min(s.start for s in in_block)
        for s in in_block:
            if per_segment[s.index] == "measurement":
                per_segment[s.index] = "cold_sweep"
    return per_segment[segment].astype(str), cold_start


def plan(realism: Realism, schedule, heating: Callable[[np.ndarray], np.ndarray],
         seed: int) -> LabRun:
    """The set points the tyre runs at under ``realism``: ``heating(fz)`` gives the
    tread's heating power [W] per sample at the loads ``fz`` [N] (one model call)."""
    ch = schedule.channels
    phase, cold_start = sample_phases(schedule.steps, schedule.step, schedule.block,
                                      realism.cold_sweep and realism.heats)
    fz = load_control(realism, schedule.t, ch["fz"], ch["alpha"], ch["kappa"], seed)
    set_points = {"fz": fz}
    tread = friction = None
    if realism.heats:
        dt = 1.0 / schedule.sample_rate
        tread = tread_temperature(realism, dt, heating(fz), cold_start)
        if realism.pressure:
            set_points["p"] = inflation_pressure(realism, ch["p"], tread)
        if realism.grip:
            friction = grip_scale(realism, tread)
    return LabRun(realism=realism, seed=seed, phase=phase, fz_set=ch["fz"].copy(),
                  p_set=ch["p"].copy(), set_points=set_points, tread=tread,
                  friction=friction)


def finish(lab: LabRun, data, truth, gamma: np.ndarray, sample_rate: float):
    """The data a lab file holds and the truth beside it (same rows), and what was done:
    temperatures added, gaps cut, time stamps repeated, set-point columns dropped."""
    realism = lab.realism
    data = data.copy()
    truth = truth.copy()
    data["fz_set"] = np.where(np.isfinite(lab.fz_set), lab.fz_set, data["fz_set"])
    data["p_set"] = lab.p_set
    for name in SET_POINT_COLUMNS:
        truth[name] = data[name].to_numpy()
    if realism.lab_columns:
        data = data.drop(columns=list(SET_POINT_COLUMNS))
    if lab.tread is not None:
        for name, values in temperature_channels(realism, lab.tread, gamma,
                                                 lab.seed).items():
            data[name] = values
    truth["phase"] = lab.phase
    truth["tread_temperature"] = lab.tread if lab.tread is not None else np.nan
    truth["friction_scale"] = lab.friction if lab.friction is not None else 1.0
    keep = gap_mask(realism, len(data), sample_rate, lab.seed)
    data = data[keep].reset_index(drop=True)
    truth = truth[keep].reset_index(drop=True)
    data["t"] = repeat_stamps(realism, data["t"].to_numpy(), lab.seed)
    steps = np.diff(data["t"].to_numpy())
    summary = {
        "settings": realism.describe(), "seed": lab.seed,
        "gaps": int(np.count_nonzero(np.diff(np.flatnonzero(keep)) > 1)),
        "missing_samples": int(np.count_nonzero(~keep)),
        "repeated_stamps": int(np.count_nonzero(steps == 0)),
        "phase_samples": {p: int(np.count_nonzero(truth["phase"] == p)) for p in PHASES},
        "vertical_stiffness": vertical_stiffness(truth),
    }
    if lab.tread is not None:
        summary["tread_temperature"] = [float(lab.tread.min()), float(lab.tread.max())]
    if "p" in lab.set_points:
        p = lab.set_points["p"]
        summary["pressure"] = [float(p.min()), float(p.max())]
    return data, truth, summary


def vertical_stiffness(truth) -> float | None:
    """The tyre's own vertical stiffness over the spring-rate ramps [N/m]: the slope of
    a straight line through the true load against the true loaded radius (None without
    ramps)."""
    ramp = (truth["phase"] == "spring_rate").to_numpy()
    if np.count_nonzero(ramp) < 3:
        return None
    slope = np.polyfit(truth["rl"].to_numpy()[ramp], truth["fz"].to_numpy()[ramp], 1)[0]
    return float(-slope)
