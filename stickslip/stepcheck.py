"""Step-size check: repeat a run at h/2 and compare, pointwise or by attractor statistics."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .runs import simulate
from .system import System
from .trajectory import Trajectory

POINTWISE_TOL = 1e-6  # max |x_h - x_h/2| relative to each state's range
BLOCKS = 10  # block averages for the standard errors of the window statistics
Z = 3.0  # agreement within Z combined standard errors


@dataclass
class StepCheck:
    agree: bool
    mode: str  # "pointwise" or "statistics"
    max_pointwise: float
    max_z: float  # largest |difference| / combined standard error of mean and std

    def to_dict(self) -> dict:
        return {"agree": self.agree, "mode": self.mode, "max_pointwise_difference": self.max_pointwise,
                "max_statistics_z": self.max_z,
                "tolerances": {"pointwise": POINTWISE_TOL, "statistics_z": Z, "blocks": BLOCKS}}


def _block_stats(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-state (mean, std) of the window and their standard errors from BLOCKS block values."""
    blocks = np.array_split(x, BLOCKS)
    values = np.array([[b.mean(0), b.std(0)] for b in blocks])  # (BLOCKS, 2, states)
    return values.mean(0), values.std(0, ddof=1) / np.sqrt(BLOCKS)


def check_step(system: System, params, traj: Trajectory) -> StepCheck:
    """Rerun ``traj``'s run at h/2 (same sample times).  Regular motion must agree pointwise
    (relative to each state's range).  Chaotic motion, whose pointwise difference grows at the
    Lyapunov rate, must agree in each state's mean and standard deviation within Z combined
    standard errors (estimated from block averages of the recorded window)."""
    m = traj.meta
    half = simulate(system, params, t_end=m["t_end"], h=m["h"] / 2, x0=np.array(m["x0"]),
                    t_transient=m["t_transient"], record_every=2 * m["record_every"], quiet=True)
    n = min(len(half.t), len(traj.t))
    a, b = traj.x[:n], half.x[:n]
    scale = np.maximum(np.ptp(a, axis=0), 1e-12)
    pointwise = float(np.max(np.abs(a - b) / scale))
    (va, sa), (vb, sb) = _block_stats(a), _block_stats(b)
    z = float(np.max(np.abs(va - vb) / np.maximum(np.hypot(sa, sb), 1e-15)))
    if pointwise <= POINTWISE_TOL:
        return StepCheck(True, "pointwise", pointwise, z)
    return StepCheck(z <= Z, "statistics", pointwise, z)
