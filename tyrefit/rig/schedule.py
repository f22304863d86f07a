"""A programme expanded into set points on one time base (vectorised).

Every run's condition matrix is crossed with its steps: each step becomes a template of
samples at the rig's sample rate (sweeps include both end values), the condition values
fill whatever a step does not set, and all conditions of a run are built in one
``numpy.where`` over a (conditions × samples) array. Time is continuous over the whole
programme, ``t = k / sample_rate``.

Longitudinal control per sample: ``kappa_set`` (wheel-speed control) or ``torque_set``
(wheel-torque control; free rolling is torque 0) — exactly one of them is finite.
Vertical control: ``fz_set`` (load) or ``h_set`` (spindle height).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tyrefit.errors import ConfigError
from tyrefit.rig.programme import (
    FreeRoll,
    Oscillate,
    Programme,
    Run,
    Step,
    StepTo,
    Sweep,
)
from tyrefit.tyre import Tyre

#: fallbacks of the nominal values for models that do not define them
FALLBACK_PRESSURE = 2.2e5  # [Pa] a passenger-car inflation pressure
FALLBACK_SPEED = 16.7  # [m/s] 60 km/h

SET_CHANNELS = ("fz", "h", "alpha", "kappa", "torque", "gamma", "p", "vs")


@dataclass(frozen=True)
class ScheduledStep:
    """One step at one condition: where it sits in the time base and what it is."""

    index: int
    run: str
    condition: int
    block: int
    step: int
    kind: str
    text: str
    start: int
    length: int
    channel: str | None = None
    values: Mapping[str, float] = field(default_factory=dict)

    def label(self) -> str:
        """``"run/step: text"``."""
        return f"{self.run}/{self.step}: {self.text}"


@dataclass(frozen=True)
class Schedule:
    """Set points per sample (SI) plus the bookkeeping of steps and condition blocks.

    ``channels`` holds ``fz h alpha kappa torque gamma p vs`` (NaN where a channel is
    not the controlled one); ``step`` and ``block`` are integer labels per sample (the
    scheduled step, :class:`ScheduledStep`, and the condition block);
    ``calibrating`` marks the free-rolling calibration samples.
    """

    t: np.ndarray
    channels: dict[str, np.ndarray]
    step: np.ndarray
    block: np.ndarray
    calibrating: np.ndarray
    steps: tuple[ScheduledStep, ...]
    blocks: tuple[Mapping[str, float], ...]
    block_runs: tuple[str, ...]
    sample_rate: float

    def __len__(self) -> int:
        return int(self.t.shape[0])


def nominal_values(tyre: Tyre) -> dict[str, float]:
    """The tyre's nominal load, pressure and speed (``Fz0``, ``p0``, ``v0``) [N, Pa, m/s]."""
    neutral = tyre.neutral_inputs()
    params = tyre.params
    fz = neutral.get("fz", params.get("FNOMIN"))
    if fz is None:
        raise ConfigError(f"model '{tyre.model.name}' gives no nominal load",
                          hint="write loads in newtons rather than as multiples of Fz0")
    p = neutral.get("p", params.get("INFLPRES", params.get("NOMPRES", FALLBACK_PRESSURE)))
    v = neutral.get("vx", params.get("LONGVL", FALLBACK_SPEED))
    return {"fz": float(fz), "p": float(p), "vs": float(v)}


def build_schedule(programme: Programme, sample_rate: float,
                   nominal: Mapping[str, float]) -> Schedule:
    """Expand ``programme`` at ``sample_rate`` [Hz] with the tyre's ``nominal`` values.

    Refuses, before allocating anything, a run of more than :data:`MAX_SAMPLES` samples."""
    _check_size(programme, sample_rate, nominal)
    parts: list[dict[str, np.ndarray]] = []
    segments: list[ScheduledStep] = []
    blocks: list[Mapping[str, float]] = []
    block_runs: list[str] = []
    start = 0
    for run in programme.runs:
        built, run_segments, run_blocks = _expand_run(run, sample_rate, nominal, start,
                                                      len(segments), len(blocks))
        parts.append(built)
        segments.extend(run_segments)
        blocks.extend(run_blocks)
        block_runs.extend([run.name] * len(run_blocks))
        start += built["segment"].size
    joined = parts[0] if len(parts) == 1 else {
        k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    channels = {ch: joined[ch] for ch in SET_CHANNELS}
    return Schedule(
        t=np.arange(start, dtype=np.float64) / sample_rate, channels=channels,
        step=joined["segment"].astype(np.int64), block=joined["block"].astype(np.int64),
        calibrating=joined["calibrating"].astype(bool), steps=tuple(segments),
        blocks=tuple(blocks), block_runs=tuple(block_runs), sample_rate=sample_rate)


#: the most samples a rig run may have (about 5 GB of channels in memory)
MAX_SAMPLES = 50_000_000


def _check_size(programme: Programme, sample_rate: float,
                nominal: Mapping[str, float]) -> None:
    seconds = sum(len(run.matrix()) * sum(step.duration(nominal) for step in run.steps)
                  for run in programme.runs)
    samples = seconds * sample_rate
    if not samples <= MAX_SAMPLES:
        raise ConfigError(
            f"the programme '{programme.name}' runs {seconds:.4g} s, {samples:.3g} samples "
            f"at {sample_rate:.4g} Hz: more than the {MAX_SAMPLES:.0e} a rig run may have",
            hint="lower measurement.sample_rate (labs record at 50-1000 Hz) or split the "
            "programme")


def _expand_run(run: Run, fs: float, nominal: Mapping[str, float], start: int,
                first_segment: int, first_block: int):
    matrix = run.matrix()
    n_cond = len(matrix)
    cond = {ch: np.array([c[ch].resolve(nominal) if ch in c else np.nan for c in matrix])
            for ch in SET_CHANNELS}
    cond_long = "kappa" if "kappa" in matrix[0] else ("torque" if "torque" in matrix[0]
                                                      else None)
    cond_vert = "h" if "h" in matrix[0] else "fz"
    templates = [_template(step, fs, nominal, cond_long, cond_vert) for step in run.steps]
    lengths = [tp["n"] for tp in templates]
    per_condition = sum(lengths)
    out: dict[str, np.ndarray] = {}
    for ch in SET_CHANNELS:
        absolute = np.concatenate([tp["abs"][ch] for tp in templates])
        offset = np.concatenate([tp["off"][ch] for tp in templates])
        on = np.concatenate([tp["on"][ch] for tp in templates])
        if not on.any():
            out[ch] = np.full(n_cond * per_condition, np.nan)
            continue
        value = np.where(np.isnan(absolute)[None, :], cond[ch][:, None], absolute[None, :])
        missing = on & np.isnan(value).any(axis=0)
        if missing.any():
            k = int(np.flatnonzero(missing)[0])
            step = run.steps[int(np.searchsorted(np.cumsum(lengths), k, side="right"))]
            raise ConfigError(f"run '{run.name}', step '{step}': no value for '{ch}'",
                              hint=f"hold it in the step ('with {ch} ...') or give it in "
                              "the conditions")
        if offset.any():
            value += offset[None, :]
        if not on.all():
            value[:, ~on] = np.nan
        out[ch] = value.ravel()
    out["calibrating"] = np.tile(np.concatenate(
        [np.full(n, isinstance(s, FreeRoll)) for s, n in zip(run.steps, lengths,
                                                             strict=True)]), n_cond)
    step_of_sample = np.concatenate([np.full(n, i) for i, n in enumerate(lengths)])
    cond_of_sample = np.repeat(np.arange(n_cond), per_condition)
    out["segment"] = first_segment + cond_of_sample * len(run.steps) + np.tile(
        step_of_sample, n_cond)
    out["block"] = first_block + cond_of_sample
    offsets = np.concatenate(([0], np.cumsum(lengths)[:-1]))
    segments = []
    blocks = []
    for c in range(n_cond):
        values = {ch: float(cond[ch][c]) for ch in SET_CHANNELS if np.isfinite(cond[ch][c])}
        blocks.append(values)
        for i, step in enumerate(run.steps):
            segments.append(ScheduledStep(
                index=first_segment + c * len(run.steps) + i, run=run.name, condition=c,
                block=first_block + c, step=i, kind=step.kind, text=str(step),
                start=start + c * per_condition + int(offsets[i]), length=lengths[i],
                channel=getattr(step, "channel", None), values=values))
    _check(run, out, segments, start)
    return out, segments, blocks


def _template(step: Step, fs: float, nominal: Mapping[str, float], cond_long: str | None,
              cond_vert: str) -> dict[str, Any]:
    """Per-sample arrays of one step: absolute values (NaN: from the condition), offsets
    and which channels are the controlled ones."""
    duration = step.duration(nominal)
    if isinstance(step, Sweep):  # both end values (and the turning value) are sampled
        n = 2 * max(1, round(duration * fs / 2)) + 1 if step.back else max(
            2, round(duration * fs) + 1)
    else:
        n = max(1, round(duration * fs))
    nan = np.full(n, np.nan)
    absolute = {ch: nan.copy() for ch in SET_CHANNELS}
    offset = {ch: np.zeros(n) for ch in SET_CHANNELS}
    for ch, q in step.holding:
        absolute[ch][:] = q.resolve(nominal)
    driven = getattr(step, "channel", None)
    if isinstance(step, Sweep):
        a, b = step.start.resolve(nominal), step.stop.resolve(nominal)
        phase = np.linspace(0.0, 1.0, n)
        if step.back:
            phase = 1.0 - np.abs(2.0 * phase - 1.0)
        absolute[step.channel] = a + (b - a) * phase
    elif isinstance(step, StepTo):
        absolute[step.channel][:] = step.value.resolve(nominal)
    elif isinstance(step, Oscillate):
        tau = np.arange(n) / fs
        offset[step.channel] = step.amplitude.si * np.sin(2.0 * np.pi * step.frequency.si * tau)
    names = {ch for ch, _ in step.holding} | ({driven} if driven else set())
    if isinstance(step, FreeRoll):
        long_ch = "torque"
        absolute["torque"][:] = 0.0
    elif "kappa" in names or "torque" in names:
        long_ch = "kappa" if "kappa" in names else "torque"
    elif cond_long is not None:
        long_ch = cond_long
    else:
        long_ch = "torque"
        absolute["torque"][:] = 0.0
    vert_ch = "h" if "h" in names else ("fz" if "fz" in names else cond_vert)
    if isinstance(step, FreeRoll) and "alpha" not in names:
        absolute["alpha"][:] = 0.0  # calibrate at zero slip angle unless told otherwise
    if isinstance(step, Oscillate) and driven in ("kappa", "torque") and \
            step.holding_value(driven) is None and cond_long != driven:
        absolute[driven][:] = 0.0  # oscillate about zero slip / torque
    on = {ch: np.full(n, True) for ch in SET_CHANNELS}
    for ch, active in (("kappa", long_ch == "kappa"), ("torque", long_ch == "torque"),
                       ("fz", vert_ch == "fz"), ("h", vert_ch == "h")):
        on[ch][:] = active
    return {"n": n, "abs": absolute, "off": offset, "on": on}


def _check(run: Run, out: Mapping[str, np.ndarray], segments: list[ScheduledStep],
           start: int) -> None:
    """Impossible set points are errors naming the run and step."""
    checks = (  # (channel, lowest allowed value, inclusive, message, hint)
        ("vs", 0.0, False, "the surface speed must be positive: the slips are "
         "defined by speed", "give vs (or speed) > 0, e.g. '40 km/h'"),
        ("fz", 0.0, True, "a negative load is impossible", "loads are >= 0"),
        ("h", 0.0, False, "the spindle height must be positive", "e.g. h = '0.3 m'"),
        ("p", 0.0, False, "the inflation pressure must be positive", "e.g. '2.2 bar'"),
        ("kappa", -1.0, False, "a slip set point of -1 or less would stop or reverse "
         "the wheel", "keep kappa > -1"),
    )
    for ch, lowest, inclusive, message, hint in checks:
        values = out[ch]
        bad = values < lowest if inclusive else values <= lowest  # NaN compares False
        if bad.any():
            k = int(np.flatnonzero(bad)[0]) + start
            seg = next(s for s in segments if s.start <= k < s.start + s.length)
            raise ConfigError(f"{message} (run '{run.name}', step {seg.step}: "
                              f"'{seg.text}', {ch} = {values[k - start]:g})", hint=hint)
