"""Run a tyre through a rig and a programme: ``simulate(tyre, rig, programme)``.

The steps, all vectorised over the whole programme:

1. the rig prepares the tyre for its surface (friction scale; drum correction for
   models without a contact length, :mod:`tyrefit.rig.drum`);
2. the programme is expanded into set points on one time base
   (:mod:`tyrefit.rig.schedule`), optionally made to drift (``drift``: a load that
   wanders within a sweep, a pressure that rises as the tyre warms, as on a real rig)
   and checked against the machine limits and the tyre's valid range
   (:mod:`tyrefit.rig.ranges`);
3. under spindle-height control the height of every step is set where the programme's
   load is reached at zero slip;
4. the free-rolling calibration: the samples of the free-rolling steps are solved at
   zero drive torque (:mod:`tyrefit.rig.control`) and give each condition's effective
   rolling radius ``R_e = ΣV_x/ΣΩ`` (a condition without a free-rolling step is
   calibrated the same way at an unrecorded free-rolling point, and a note says so);
5. every sample is then solved in one pass: speed-controlled samples get the slip the
   calibrated wheel-speed command gives (:func:`tyrefit.rig.kinematics.commanded_slip`),
   torque-controlled ones (free rolling is torque 0) and height-controlled ones are
   iterated, one model call per iteration on the points not yet converged (the
   calibration samples are solved again there, so nothing has to be merged);
6. ``mode="transient"``: the slips are lagged through the relaxation lengths the model
   reports (:func:`tyrefit.models.transient.relax_slips`) and the model is called once
   more at the lagged slips — finite-rate sweeps then show hysteresis, and as the rate
   goes to zero the result tends to the steady state. The carcass state runs on from
   step to step within a condition (so step inputs show their relaxation) and starts
   from the steady state at the first sample of each condition (the rig settles while
   it changes load, pressure, camber or speed, unrecorded);
7. forces and moments are moved to the rig's moment reference
   (:mod:`tyrefit.rig.transfer`), the measurement chain is applied
   (:mod:`tyrefit.rig.measurement`), and the slips are computed from the *measured*
   kinematics: ``kappa`` with the calibrated ``R_e``, ``sr`` with the loaded radius.

With lab realism on (``[measurement] realism``, :mod:`tyrefit.rig.realism`) the load
control lags and drifts, the tread heats (one model call at the set points gives its
heating), and the tyre runs at the actual load and the pressure the heat gives (step 2);
its friction follows the tread temperature (the model is called once more per friction
level at the solved, or lagged, slips); the forces carry once-per-revolution ripple and
an Fx offset before the measurement chain (step 7); then temperatures are added, time
gaps cut and time stamps repeated, and the truth gains the phase of every sample.

Steady and transient runs share the time base; "steady" means every sample is the
tyre's steady state at its set points.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tyrefit._version import __version__
from tyrefit.conventions import FRAME
from tyrefit.core import TyreInputs
from tyrefit.errors import ConfigError
from tyrefit.models.transient import relax_slips
from tyrefit.rig.base import Rig
from tyrefit.rig.control import Solution, solve_operating_points
from tyrefit.rig.kinematics import (
    calibrated_radius,
    commanded_slip,
    contact_velocity,
    slip_from_spin,
    spin_speed,
)
from tyrefit.rig.measurement import measure, segment_bounds
from tyrefit.rig.programme import Programme
from tyrefit.rig.ranges import apply_valid_ranges, check_limits, valid_ranges
from tyrefit.rig.realism import (
    SET_POINT_COLUMNS,
    TEMPERATURE_UNITS,
    LabRun,
    finish,
    frictional_power,
    plan,
)
from tyrefit.rig.schedule import Schedule, build_schedule, nominal_values
from tyrefit.rig.surface import SurfaceContact, friction_models, scale_friction
from tyrefit.rig.transfer import reported_loads
from tyrefit.tyre import Tyre

MODES = ("steady", "transient")
#: the model outputs the rig uses (the others are not carried through the run)
RIG_OUTPUTS = ("fx", "fy", "fz", "mx", "my", "mz", "rl", "re", "omega", "sigma_x",
               "sigma_y", "kxk", "cz")
#: points per model call (memory bound, not a speed trade-off)
CHUNK = 1 << 20

Progress = Callable[[float, str], None]
#: set-point drift: (sample times [s], set-point channels) -> channels to replace
Drift = Callable[[np.ndarray, dict[str, np.ndarray]], Mapping[str, np.ndarray]]

SLIP_DEFINITION = (
    "kappa = (omega*re - vx)/|vx| with re the effective rolling radius from the rig's "
    "free-rolling calibration (re = sum(vx)/sum(omega) at zero drive torque; ISO 8855 / "
    "TYDEX LONGSLIP, positive when driving); sr = (omega*rl - vx)/|vx| with the "
    "measured loaded radius; vx = vs*cos(alpha); alpha is the set slip angle as measured")


@dataclass(frozen=True)
class RigRun:
    """What a simulated test delivers.

    ``data``: the reported channels, one row per sample (what a lab file holds, native
    names, ISO-W, SI); ``truth``: the noise-free model inputs and contact-centre outputs
    at the same samples (``kappa`` there is the tyre's own slip); ``metadata``: model,
    parameters and their sha256, rig, programme, mode, seed, convention, units, version,
    ``moment_reference``, ``slip_definition``, the step table; ``notes``: warnings and
    what the rig did.
    """

    data: pd.DataFrame
    truth: pd.DataFrame
    metadata: dict[str, Any]
    notes: tuple[str, ...] = ()

    def with_set_points(self) -> pd.DataFrame:
        """``data`` with the step and set points of every row (from ``truth`` where a
        lab-like file leaves them out), for plots."""
        missing = [c for c in SET_POINT_COLUMNS if c not in self.data and c in self.truth]
        if not missing:
            return self.data
        return self.data.assign(**{c: self.truth[c].to_numpy() for c in missing})

    def to_measurement(self):
        """The run as a :class:`tyrefit.io.measurements.Measurement`."""
        from tyrefit.io.measurement import Measurement

        return Measurement(data=self.data, metadata=dict(self.metadata), source=None,
                           format="native", notes=list(self.notes))


@dataclass
class _Evaluator:
    """The tyre on the rig surface as a function of inputs, in memory-sized chunks."""

    contact: SurfaceContact
    options: Mapping[str, Any]
    clipped: dict[str, int] = field(default_factory=dict)
    calls: int = 0
    points: int = 0

    def __call__(self, inputs: TyreInputs) -> dict[str, np.ndarray]:
        n = len(inputs)
        if n <= CHUNK:
            return self._one(inputs)
        parts = [self._one(inputs.take(slice(i, i + CHUNK))) for i in range(0, n, CHUNK)]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}

    def with_friction(self, inputs: TyreInputs, scale: np.ndarray) -> dict[str, np.ndarray]:
        """The tyre at ``inputs`` with its friction multiplied by ``scale`` [-] per point
        (one model call per distinct scale)."""
        levels, inverse = np.unique(scale, return_inverse=True)
        out: dict[str, np.ndarray] = {}
        for k, level in enumerate(levels):
            idx = np.flatnonzero(inverse == k)
            part = self._one(inputs.take(idx), scale_friction(self.contact.tyre,
                                                              float(level)))
            for name, values in part.items():
                out.setdefault(name, np.empty(len(inputs)))[idx] = values
        return out

    def _one(self, inputs: TyreInputs, tyre: Tyre | None = None) -> dict[str, np.ndarray]:
        out = (tyre or self.contact.tyre).evaluate_inputs(inputs, **self.options)
        self.calls += 1
        self.points += len(inputs)
        for name, mask in out.diagnostics.get("clipped", {}).items():
            count = int(np.count_nonzero(mask))
            if count:
                self.clipped[name] = self.clipped.get(name, 0) + count
        data = {k: np.asarray(out[k], dtype=np.float64) for k in RIG_OUTPUTS if k in out}
        data["my"] = data["my"] * self.contact.my_factor(data["rl"])
        return data


def simulate(
    tyre: Tyre,
    rig: Rig,
    programme: Programme,
    *,
    mode: str | None = None,
    seed: int | None = None,
    progress: Progress | None = None,
    clip: bool = False,
    model_options: Mapping[str, Any] | None = None,
    ideal: bool = False,
    drift: Drift | None = None,
) -> RigRun:
    """Run ``tyre`` on ``rig`` through ``programme`` (module docstring for the steps).

    ``mode``: ``"steady"`` or ``"transient"`` (default: the programme's). ``seed``:
    overrides the rig's noise seed. ``progress(fraction, label)`` is called as the run
    advances. ``clip``: clip set points to the tyre's valid range instead of only
    warning. ``model_options``: evaluation options of the model. ``ideal``: perfect
    sensors (the measurement chain off, sampling kept). ``drift(t, channels)``: called
    with the sample times [s] and the set-point channels (``fz gamma p vs``, SI; NaN
    where a channel is not controlled), returns the channels to replace: the tyre then
    runs at the drifted set points, and the measured channels show them.
    """
    mode = mode or programme.mode
    if mode not in MODES:
        raise ConfigError(f"mode must be 'steady' or 'transient', not '{mode}'")
    report = progress or (lambda fraction, label: None)
    settings = rig.measurement.ideal() if ideal else rig.measurement
    contact = rig.prepare(tyre)
    nominal = nominal_values(tyre)
    schedule = build_schedule(programme, settings.sample_rate, nominal)
    if drift is not None:
        changed = {k: np.asarray(v, dtype=float)
                   for k, v in drift(schedule.t, dict(schedule.channels)).items()}
        schedule = replace(schedule, channels={**schedule.channels, **changed})
    evaluate = _Evaluator(contact, dict(model_options or {}))
    lab = None
    if settings.realism is not None:
        lab = _lab_plan(evaluate, contact, schedule, nominal, settings, seed)
        schedule = replace(schedule, channels={**schedule.channels, **lab.set_points})
    check_limits(schedule, vars(rig.limits), rig.name)
    notes = list(contact.notes)
    notes += apply_valid_ranges(schedule, valid_ranges(tyre), clip)
    report(0.05, "schedule")
    steady, calibration = _steady_state(evaluate, schedule, rig, contact, nominal, report,
                                        notes)
    friction = lab.friction if lab is not None else None
    model_inputs, outputs = steady.inputs, steady.outputs
    if mode == "transient":
        model_inputs, outputs = _transient(evaluate, schedule, steady, friction)
        report(0.85, "transient")
    elif friction is not None:
        outputs = evaluate.with_friction(model_inputs, friction)
    run = _report(schedule, settings, steady, outputs, calibration, contact, seed, lab)
    report(0.95, "measurement")
    if evaluate.clipped:
        notes.append("note: the model clipped inputs to its valid range at "
                     + ", ".join(f"{k}: {v} points" for k, v in evaluate.clipped.items()))
    truth = _truth(schedule, model_inputs, outputs,
                   (steady.inputs.kappa, steady.inputs.alpha))
    metadata = _metadata(tyre, rig, programme, schedule, mode, settings, seed, calibration,
                         evaluate)
    if lab is not None:
        run, truth, metadata["realism"] = finish(lab, run, truth, steady.inputs.gamma,
                                                 settings.sample_rate)
        if lab.tread is not None:
            metadata["channel_units"] = dict(TEMPERATURE_UNITS)
    report(1.0, "done")
    return RigRun(data=run, truth=truth, metadata=metadata, notes=tuple(notes))


def _lab_plan(evaluate: _Evaluator, contact: SurfaceContact, schedule: Schedule, nominal,
              settings, seed: int | None) -> LabRun:
    """The lab-realism set points: the tread's heating from one model call at the set
    points (at the loads the rig reaches, zero slip where the wheel runs free)."""
    realism = settings.realism
    model = contact.tyre.model.name
    if realism.heats and realism.grip and not contact.tyre.model.traits.friction:
        raise ConfigError(
            f"measurement.realism.grip: tyrefit does not know which parameters of model "
            f"'{model}' hold its friction",
            hint="--set measurement.realism.grip=false (models with a friction entry: "
            + ", ".join(friction_models()) + ")")
    ch = schedule.channels

    def heating(fz: np.ndarray) -> np.ndarray:
        kappa = np.where(np.isfinite(ch["kappa"]), ch["kappa"], 0.0)
        inputs = _inputs(contact, np.where(np.isfinite(fz), fz, nominal["fz"]), kappa,
                         ch["alpha"], ch["gamma"], ch["p"], ch["vs"])
        out = evaluate(inputs)
        return frictional_power(out["fx"], out["fy"], out["my"], kappa, inputs.alpha,
                                inputs.vx, _spin(inputs, out))

    return plan(realism, schedule, heating, settings.seed if seed is None else seed)


# --------------------------------------------------------------------------------------
# steady state and calibration
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Calibration:
    re: np.ndarray  # calibrated effective rolling radius per block [m]
    re_ratio: np.ndarray  # model R_e / calibrated R_e per block [-]
    implicit: tuple[int, ...]  # blocks calibrated at an unrecorded point


def _inputs(contact: SurfaceContact, fz, kappa, alpha, gamma, p, vs) -> TyreInputs:
    vx, _ = contact_velocity(vs, alpha)
    return contact.tyre.inputs(fz=fz, kappa=kappa, alpha=alpha, gamma=gamma, p=p, vx=vx,
                               curvature=contact.curvature)


def _steady_state(evaluate, schedule: Schedule, rig: Rig, contact: SurfaceContact,
                  nominal, report, notes) -> tuple[Solution, _Calibration]:
    """Calibrate on the free-rolling samples, then solve every sample in one pass."""
    ch = schedule.channels
    fz_max = rig.limits.max_fz if np.isfinite(rig.limits.max_fz) else 10.0 * nominal["fz"]
    height = ch["h"].copy()
    fz_start = np.where(np.isfinite(ch["fz"]), ch["fz"], nominal["fz"])
    if rig.vertical_control == "height":
        loaded = np.isfinite(ch["fz"])
        height[loaded] = _height_at_load(evaluate, contact, schedule, loaded)
    speed = np.isfinite(ch["kappa"])
    base = _inputs(contact, fz_start, 0.0, ch["alpha"], ch["gamma"], ch["p"], ch["vs"])
    implicit = _implicit_blocks(schedule)
    extra = _calibration_points(evaluate, contact, schedule, implicit, nominal, rig)
    cal_idx = np.flatnonzero(schedule.calibrating)
    free = solve_operating_points(
        evaluate, _concat(base.take(cal_idx), extra.inputs),
        torque=np.zeros(cal_idx.size + len(implicit)),
        height=np.concatenate([height[cal_idx], extra.height]),
        curvature=contact.curvature, fz_max=fz_max)
    calibration = _calibrate(schedule, free, cal_idx, implicit)
    if implicit:
        runs = sorted({schedule.block_runs[b] for b in implicit})
        notes.append("note: no free-rolling step in run(s) " + ", ".join(runs) + ": R_e "
                     "calibrated at an unrecorded free-rolling point of each condition")
    report(0.25, "calibration")
    kappa = np.zeros(len(schedule))
    kappa[speed] = commanded_slip(ch["kappa"][speed],
                                  calibration.re_ratio[schedule.block[speed]])
    solution = solve_operating_points(
        evaluate, base.replace(kappa=kappa), torque=np.where(speed, np.nan, ch["torque"]),
        height=height, curvature=contact.curvature, fz_max=fz_max)
    report(0.75, "torque and height loops")
    _note_failures(solution, schedule, notes)
    return solution, calibration


@dataclass(frozen=True)
class _Extra:
    inputs: TyreInputs
    height: np.ndarray


def _implicit_blocks(schedule: Schedule) -> tuple[int, ...]:
    counted = np.bincount(schedule.block[schedule.calibrating],
                          minlength=len(schedule.blocks))
    return tuple(int(b) for b in np.flatnonzero(counted == 0))


def _calibration_points(evaluate, contact, schedule: Schedule, blocks: tuple[int, ...],
                        nominal, rig: Rig) -> _Extra:
    """One free-rolling point at zero slip angle per block without a calibration step."""
    def column(name: str, default: float) -> np.ndarray:
        return np.array([schedule.blocks[b].get(name, default) for b in blocks], dtype=float)

    fz, height = column("fz", np.nan), column("h", np.nan)
    gamma, p, vs = column("gamma", 0.0), column("p", nominal["p"]), column("vs", nominal["vs"])
    inputs = _inputs(contact, np.where(np.isfinite(fz), fz, nominal["fz"]), 0.0, 0.0,
                     gamma, p, vs)
    if rig.vertical_control == "height" and np.isfinite(fz).any():
        loaded = np.flatnonzero(np.isfinite(fz))
        height[loaded] = evaluate(inputs.take(loaded))["rl"]
    return _Extra(inputs, height)


def _height_at_load(evaluate, contact, schedule: Schedule, mask: np.ndarray) -> np.ndarray:
    """Spindle heights where the set load is reached at zero slip (one call per distinct
    set-up, not per sample)."""
    ch = schedule.channels
    rows = np.column_stack([ch["fz"][mask], ch["gamma"][mask], ch["p"][mask],
                            ch["vs"][mask]])
    unique, inverse = np.unique(rows, axis=0, return_inverse=True)
    setup = _inputs(contact, unique[:, 0], 0.0, 0.0, unique[:, 1], unique[:, 2],
                    unique[:, 3])
    return evaluate(setup)["rl"][inverse.ravel()]


def _calibrate(schedule: Schedule, free: Solution, cal_idx: np.ndarray,
               implicit: tuple[int, ...]) -> _Calibration:
    """``R_e = ΣV_x/ΣΩ`` per block over its free-rolling samples (and implicit points)."""
    n_blocks = len(schedule.blocks)
    group = np.concatenate([schedule.block[cal_idx], np.array(implicit, dtype=int)])
    omega = _spin(free.inputs, free.outputs)
    re = calibrated_radius(free.inputs.vx, omega, group, n_blocks)
    model_re = np.bincount(group, weights=free.outputs["re"], minlength=n_blocks)
    count = np.bincount(group, minlength=n_blocks)
    ratio = np.divide(model_re, count * re, out=np.ones(n_blocks), where=count > 0)
    return _Calibration(re=re, re_ratio=ratio, implicit=implicit)


def _spin(inputs: TyreInputs, outputs: Mapping[str, np.ndarray]) -> np.ndarray:
    """Wheel spin [rad/s]: the model's ``omega`` output, else ``V_x(1 + κ)/R_e``."""
    if "omega" in outputs:
        return outputs["omega"]
    return spin_speed(inputs.vx, inputs.kappa, outputs["re"])


def _concat(a: TyreInputs, b: TyreInputs) -> TyreInputs:
    return TyreInputs(**{k: np.concatenate([v, getattr(b, k)]) for k, v in a.as_dict().items()})


def _note_failures(solution: Solution, schedule: Schedule, notes: list[str]) -> None:
    for what, mask in (
            ("the wheel torque set point could not be reached (beyond the tyre's grip?)",
             solution.torque_failed),
            ("the spindle height could not be held (the tyre lifts off?)",
             solution.height_failed)):
        if mask.any():
            steps = sorted({schedule.steps[int(s)].label()
                            for s in np.unique(schedule.step[mask])})
            notes.append(f"warning: {what} at {int(mask.sum())} samples, in "
                         + "; ".join(steps[:3]) + (" ..." if len(steps) > 3 else ""))


# --------------------------------------------------------------------------------------
# transient, reporting, metadata
# --------------------------------------------------------------------------------------
def _transient(evaluate, schedule: Schedule, steady: Solution,
               friction: np.ndarray | None = None
               ) -> tuple[TyreInputs, dict[str, np.ndarray]]:
    """Slip lag through the model's relaxation lengths, then the model at the lagged slips
    (with the per-sample ``friction`` scale when given)."""
    out = steady.outputs
    for name in ("sigma_x", "sigma_y"):
        if name not in out:
            raise ConfigError(f"the model does not report the relaxation length '{name}'",
                              hint="run this model with --steady")
    inputs = steady.inputs
    kappa_lag = np.empty(len(inputs))
    alpha_lag = np.empty(len(inputs))
    for start, length in zip(*segment_bounds(schedule.block), strict=True):
        part = slice(int(start), int(start + length))
        kappa_lag[part], alpha_lag[part] = relax_slips(
            schedule.t[part], inputs.vx[part], inputs.kappa[part], inputs.alpha[part],
            out["sigma_x"][part], out["sigma_y"][part])
    lagged = inputs.replace(kappa=kappa_lag, alpha=alpha_lag, omega=_spin(inputs, out))
    if friction is not None:
        return lagged, evaluate.with_friction(lagged, friction)
    return lagged, evaluate(lagged)


def _report(schedule: Schedule, settings, steady: Solution,
            outputs: Mapping[str, np.ndarray], calibration: _Calibration,
            contact: SurfaceContact, seed: int | None,
            lab: LabRun | None = None) -> pd.DataFrame:
    """The channels a lab file holds: set points, measured values, slips from the measured
    kinematics. ``fz_set`` under a programme that sets the spindle height is the load the
    rig reached there. ``lab``: ripple and Fx offset added before the measurement chain."""
    ch = schedule.channels
    inputs = steady.inputs
    loads = reported_loads(outputs["fx"], outputs["fy"], outputs["fz"], outputs["mx"],
                           outputs["my"], outputs["mz"], outputs["rl"], inputs.gamma,
                           contact.curvature, settings.moment_reference)
    true = {**loads, "rl": outputs["rl"], "omega": _spin(inputs, steady.outputs),
            "vs": ch["vs"], "alpha": inputs.alpha, "gamma": inputs.gamma, "p": inputs.p}
    if lab is not None:
        true = lab.loads(true, schedule.t, true["omega"])
    measured = measure(true, settings, schedule.step, seed=seed)
    vx = measured["vs"] * np.cos(measured["alpha"])
    re = calibration.re[schedule.block]
    fz_set = np.where(np.isfinite(ch["fz"]), ch["fz"], steady.outputs["fz"])
    columns = {
        "t": schedule.t, "step": schedule.step.astype(np.float64),
        "fz_set": fz_set, "alpha_set": ch["alpha"], "gamma_set": ch["gamma"],
        "p_set": ch["p"], "vs_set": ch["vs"],
        "fz": measured["fz"], "kappa": slip_from_spin(measured["omega"], vx, re),
        "sr": slip_from_spin(measured["omega"], vx, measured["rl"]),
        "alpha": measured["alpha"], "gamma": measured["gamma"], "p": measured["p"],
        "vx": vx, "vs": measured["vs"], "omega": measured["omega"],
        "fx": measured["fx"], "fy": measured["fy"], "mx": measured["mx"],
        "my": measured["my"], "mz": measured["mz"], "rl": measured["rl"], "re": re,
    }
    return pd.DataFrame(columns, copy=False)


def _truth(schedule: Schedule, inputs: TyreInputs, outputs, kinematic) -> pd.DataFrame:
    """Noise-free model inputs and contact-centre outputs (``kappa``, ``alpha``: the
    kinematic slips; in transient mode ``kappa_lag``, ``alpha_lag`` are the lagged ones)."""
    data = {"t": schedule.t, "step": schedule.step.astype(np.float64),
            "kappa": kinematic[0], "alpha": kinematic[1]}
    if inputs.kappa is not kinematic[0]:
        data["kappa_lag"], data["alpha_lag"] = inputs.kappa, inputs.alpha
    for name in ("gamma", "p", "vx"):
        data[name] = getattr(inputs, name)
    for name in ("fz", "fx", "fy", "mx", "my", "mz", "rl", "re", "omega", "sigma_x",
                 "sigma_y"):
        if name in outputs:
            data[name] = outputs[name]
    return pd.DataFrame(data, copy=False)


def parameters_hash(tyre: Tyre) -> tuple[str | None, str]:
    """``(file, sha256)`` of the tyre's property file, or of its parameter values when
    it did not come from a file."""
    source = tyre.params.meta.get("source") or tyre.source
    path = Path(str(source)) if source else None
    if path is not None and path.is_file():
        return str(path), hashlib.sha256(path.read_bytes()).hexdigest()
    text = repr(sorted(tyre.params.to_dict().items()))
    return None, hashlib.sha256(text.encode()).hexdigest()


def _metadata(tyre, rig: Rig, programme: Programme, schedule: Schedule, mode, settings,
              seed, calibration: _Calibration, evaluate: _Evaluator) -> dict[str, Any]:
    file, digest = parameters_hash(tyre)
    steps = []
    for seg in schedule.steps:
        steps.append({"step": seg.index, "run": seg.run, "index": seg.step,
                      "kind": seg.kind, "text": seg.text, "condition": dict(seg.values),
                      "block": seg.block,
                      "channel": seg.channel,
                      "start": seg.start, "samples": seg.length})
    return {
        "source": "tyrefit virtual rig", "frame": FRAME, "convention": FRAME, "units": "SI",
        "tyrefit_version": __version__, "model": tyre.model.name,
        "parameters_file": file, "parameters_sha256": digest,
        "rig": rig.name, "rig_settings": rig.describe(),
        "programme": programme.name, "programme_title": programme.title,
        "programme_file": programme.source, "mode": mode,
        "seed": settings.seed if seed is None else seed,
        "sample_rate": settings.sample_rate,
        "moment_reference": settings.moment_reference,
        "slip_definition": SLIP_DEFINITION,
        "calibration": {"re_per_block": calibration.re.tolist(),
                        "implicit_blocks": list(calibration.implicit)},
        "steps": steps,
        "model_calls": evaluate.calls, "model_points": evaluate.points,
    }
