"""A raw consortium-style run of a known tyre, as rude as ``../shared/docs/REAL_RUNS.md``.

The bundled FSAE tyre (``mf61_fsae_defaults.tir``: vertical stiffness 200 kN/m, free
radius 0.26 m) evaluated steadily along a hand-made programme at 100 Hz (or 50 Hz), in
the native
frame (ISO-W, SI), with what a real rig adds:

* fast ±12° warm-up sweeps first (2 s each), and a short burst of them before the
  drive/brake part (after a level change);
* spring-rate ramps 120 → 1700 N at zero slip, with the loaded radius RL;
* a cold first measurement sweep (tread 38–50 °C; the others 60–92 °C), with a
  ``temp_surface`` channel and a lower Fy there;
* load drift inside every sweep (±3 % and 2 % more at 12°), an Fx offset of −420 N;
* once-per-revolution ripple (1st and 2nd harmonic of the wheel spin, amplitude wandering
  ±20 %) on fz, fx, fy, mz and an Mx ripple as big as Mx itself at light load;
* p and my carrying noise only; κ plateaus of the slip-ratio sweeps that jitter (several
  small reversals within 10 s); a dozen real glitches on fx, fy and mz.

:func:`raw_run` returns the measurement and a ``truth`` label per row (``warm_up``,
``spring_rate``, ``cold``, ``alpha_sweep``, ``kappa_sweep``, ``combined``, ``free``,
``change``) and the glitch rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

import tyrefit
from tyrefit.io.measurements import Measurement
from tyrefit.resources import tyres_dir

DEG = math.pi / 180.0
TYRE = "mf61_fsae_defaults.tir"
STIFFNESS = 200_000.0        # N/m, VERTICAL_STIFFNESS of the tyre file
FREE_RADIUS = 0.26           # m, UNLOADED_RADIUS
VX = 40.0 / 3.6              # m/s
P = 85_000.0                 # Pa
FX_OFFSET = -420.0           # N
LOADS = (220.0, 676.0, 893.0, 1118.0)
NOISE = {"fz": 5.0, "fx": 8.0, "fy": 8.0, "mz": 0.4, "mx": 0.4, "my": 1.0,
         "alpha": 0.02 * DEG, "kappa": 4e-4, "p": 300.0, "vx": 0.02, "rl": 5e-5,
         "temp_surface": 0.5}
#: ripple amplitudes (1st, 2nd harmonic) [N, N*m]
RIPPLE = {"fz": (10.0, 4.0), "fx": (15.0, 6.0), "fy": (25.0, 10.0), "mz": (2.0, 1.0),
          "mx": (4.0, 2.0)}


@dataclass(frozen=True)
class RawRun:
    """The raw-like measurement, the true label of every row and the glitch rows."""

    measurement: Measurement
    truth: np.ndarray
    glitches: np.ndarray


class _Timeline:
    """Pieces of programme appended in order (set points per sample)."""

    def __init__(self, rate: float) -> None:
        self.rate = rate
        self.parts: list[dict[str, np.ndarray]] = []
        self.fz = LOADS[2]

    def piece(self, label: str, seconds: float, *, fz=None, alpha=None, kappa=None,
              temp=None) -> None:
        n = round(seconds * self.rate)
        u = np.arange(n) / self.rate

        def value(spec, default):
            if spec is None:
                return np.full(n, default)
            return spec(u) if callable(spec) else np.full(n, float(spec))

        part = {"fz": value(fz, self.fz), "alpha": value(alpha, 0.0),
                "kappa": value(kappa, 0.0), "temp": value(temp, np.nan),
                "label": np.full(n, label, dtype=object)}
        self.fz = float(part["fz"][-1])
        self.parts.append(part)

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame({k: np.concatenate([p[k] for p in self.parts])
                             for k in self.parts[0]})


def _triangle(u: np.ndarray, period: float, amplitude: float) -> np.ndarray:
    """0 → +A → 0 → −A → 0 once per ``period``."""
    phase = (u / period) % 1.0
    return amplitude * np.where(phase < 0.25, 4 * phase, np.where(
        phase < 0.75, 2 - 4 * phase, 4 * phase - 4))


def _alpha_sweep(u: np.ndarray, rate: float = 6.0 * DEG) -> np.ndarray:
    """0 → −12° → +12° → 0 at ``rate``."""
    return -_triangle(u, 48.0 * DEG / rate, 12.0 * DEG)


def _kappa_sweep(u: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Plateaus at 0, −0.2, +0.2, 0 joined by ramps at 0.1 /s; each plateau jitters."""
    knots_t = np.array([0, 2, 4, 6, 10, 12, 14, 16.0])
    knots_k = np.array([0, 0, -0.2, -0.2, 0.2, 0.2, 0, 0])
    base = np.interp(u, knots_t, knots_k)
    jitter = 0.004 * np.sin(2 * np.pi * 1.3 * u + rng.uniform(0, 6)) + 0.0015 * np.sin(
        2 * np.pi * 3.1 * u)
    return base + jitter


def _programme(rng: np.random.Generator, rate: float) -> pd.DataFrame:
    tl = _Timeline(rate)
    tl.piece("free", 3.0, temp=30.0)
    tl.piece("warm_up", 20.0, alpha=lambda u: _triangle(u, 2.0, 12.0 * DEG),
             temp=lambda u: 30.0 + 45.0 * u / 20.0)
    tl.piece("free", 2.0, temp=75.0)
    # spring-rate ramps at zero slip: 893 → 120, twice 120 → 1700 → 120, → 893 N
    rate = 250.0
    down = (LOADS[2] - 120.0) / rate
    one = 1580.0 / rate
    knots_t = np.cumsum([0, down, one, one, one, one, (LOADS[2] - 120.0) / rate])
    knots_f = [LOADS[2], 120.0, 1700.0, 120.0, 1700.0, 120.0, LOADS[2]]
    tl.piece("spring_rate", float(knots_t[-1]), fz=lambda u: np.interp(u, knots_t, knots_f),
             temp=lambda u: 38.0 + 37.0 * np.exp(-u / 8.0))
    tl.piece("free", 2.0, temp=38.0)
    tl.piece("cold", 8.0, alpha=_alpha_sweep, temp=lambda u: 38.0 + 12.0 * u / 8.0)
    temp = 60.0
    for load in LOADS:
        tl.piece("change", 1.0, fz=lambda u, a=tl.fz, b=load: a + (b - a) * u, temp=temp)
        tl.piece("free", 2.0, temp=temp)
        tl.piece("alpha_sweep", 8.0, alpha=_alpha_sweep,
                 temp=lambda u, t0=temp: t0 + 3.0 * u / 8.0)
        temp += 4.0
    # conditioning before the drive/brake part, after a level change
    tl.piece("change", 1.0, fz=lambda u, a=tl.fz: a + (LOADS[1] - a) * u, temp=temp)
    tl.piece("free", 3.0, temp=temp)
    tl.piece("warm_up", 12.0, alpha=lambda u: _triangle(u, 2.0, 12.0 * DEG),
             temp=lambda u, t0=temp: t0 + 4.0 * u / 12.0)
    temp += 4.0
    for load, alpha, label in ((LOADS[1], 0.0, "kappa_sweep"),
                               (LOADS[3], 0.0, "kappa_sweep"),
                               (LOADS[1], -3.0 * DEG, "combined")):
        if load != tl.fz:
            tl.piece("change", 1.0, fz=lambda u, a=tl.fz, b=load: a + (b - a) * u,
                     temp=temp)
        tl.piece("free", 2.0, alpha=alpha, temp=temp)
        tl.piece(label, 16.0, alpha=alpha, kappa=lambda u: _kappa_sweep(u, rng),
                 temp=lambda u, t0=temp: t0 + 4.0 * u / 16.0)
        temp += 4.0
    tl.piece("free", 2.0, alpha=0.0, temp=temp)
    return tl.frame()


def raw_run(seed: int = 7, rate: float = 100.0) -> RawRun:
    """The raw-like run (186 s: 18 600 rows at 100 Hz, or at ``rate`` [Hz]) with its
    truth."""
    rng = np.random.default_rng(seed)
    prog = _programme(rng, rate)
    n = prog.shape[0]
    t = np.arange(n) / rate
    alpha, kappa = prog["alpha"].to_numpy(), prog["kappa"].to_numpy()
    label = prog["label"].to_numpy()
    sweeping = np.isin(label, ["alpha_sweep", "cold", "warm_up", "kappa_sweep", "combined"])
    drift = np.where(sweeping, 0.03 * np.sin(2 * np.pi * t / 5.3)
                     + 0.02 * np.abs(alpha) / (12 * DEG), 0.0)
    fz = prog["fz"].to_numpy() * (1.0 + drift)
    tyre = tyrefit.load(tyres_dir() / TYRE)
    out = tyre.evaluate(fz=fz, kappa=kappa, alpha=alpha, gamma=np.zeros(n),
                        vx=np.full(n, VX), p=np.full(n, P))
    grip = np.where(label == "cold", 0.88, 1.0)
    # the tyre file's Mx is zero: an Mx of a 12 mm lateral shift of the load
    clean = {"fx": out["fx"] * grip, "fy": out["fy"] * grip, "mz": out["mz"] * grip,
             "mx": -0.012 * out["fy"] * grip, "fz": fz}
    omega = VX * (1.0 + kappa) / out["re"]
    phase = np.cumsum(omega) / rate + rng.uniform(0, 2 * np.pi)
    wander = 1.0 + 0.2 * np.sin(2 * np.pi * t / 17.0)
    data = {"t": t}
    for name, value in clean.items():
        a1, a2 = RIPPLE[name]
        ripple = wander * (a1 * np.cos(phase + 0.4) + a2 * np.sin(2 * phase + 1.1))
        data[name] = value + ripple + rng.normal(0, NOISE[name], n)
    data["fx"] += FX_OFFSET
    data["my"] = rng.normal(0, NOISE["my"], n)
    data["p"] = P + rng.normal(0, NOISE["p"], n)
    data["vx"] = VX + rng.normal(0, NOISE["vx"], n)
    data["omega"] = omega
    data["alpha"] = alpha + rng.normal(0, NOISE["alpha"], n)
    data["kappa"] = kappa + rng.normal(0, NOISE["kappa"], n)
    data["gamma"] = np.zeros(n)
    data["rl"] = out["rl"] + rng.normal(0, NOISE["rl"], n)
    data["temp_surface"] = prog["temp"].to_numpy() + rng.normal(0, NOISE["temp_surface"], n)
    glitches = np.sort(rng.choice(np.flatnonzero(~np.isin(label, ["change"])), 12,
                                  replace=False))
    for i, row in enumerate(glitches):
        name = ("fx", "fy", "mz")[i % 3]
        data[name][row] += (600.0 if name != "mz" else 40.0) * (1 if i % 2 else -1)
    frame = pd.DataFrame(data)
    meta = {"nominal": {"FNOMIN": 1000.0, "NOMPRES": P, "LONGVL": VX}, "tyre": TYRE}
    measurement = Measurement(data=frame, metadata=meta, format="native")
    return RawRun(measurement, label, glitches)
