"""Step-size check: repeat a run at h/2 and compare, pointwise or by attractor statistics."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .simulate import simulate
from .system import System
from .trajectory import Trajectory

POINTWISE_TOL = 1e-6  # max |x_h - x_h/2| relative to each state's range
STATS_TOL = 0.05  # mean, std, min, max differences relative to each state's std


@dataclass
class StepCheck:
    agree: bool
    mode: str  # "pointwise" or "statistics"
    max_pointwise: float
    max_statistics: float

    def to_dict(self) -> dict:
        return {"agree": self.agree, "mode": self.mode, "max_pointwise_difference": self.max_pointwise,
                "max_statistics_difference": self.max_statistics,
                "tolerances": {"pointwise": POINTWISE_TOL, "statistics": STATS_TOL}}


def _stats(x: np.ndarray) -> np.ndarray:
    return np.stack([x.mean(0), x.std(0), x.min(0), x.max(0)])


def check_step(system: System, params, traj: Trajectory) -> StepCheck:
    """Rerun ``traj``'s run at h/2 (same sample times).  Regular motion must agree pointwise
    (relative to each state's range); chaotic motion, whose pointwise difference grows at the
    Lyapunov rate, must agree in mean, std, min and max (relative to each state's std)."""
    m = traj.meta
    half = simulate(system, params, m["t_end"], m["h"] / 2, np.array(m["x0"]), m["record_from"],
                    2 * m["record_every"], quiet=True)
    n = min(len(half.t), len(traj.t))
    a, b = traj.x[:n], half.x[:n]
    scale = np.maximum(np.ptp(a, axis=0), 1e-12)
    pointwise = float(np.max(np.abs(a - b) / scale))
    spread = np.maximum(a.std(0), 1e-12)
    statistics = float(np.max(np.abs(_stats(a) - _stats(b)) / spread))
    if pointwise <= POINTWISE_TOL:
        return StepCheck(True, "pointwise", pointwise, statistics)
    return StepCheck(statistics <= STATS_TOL, "statistics", pointwise, statistics)
