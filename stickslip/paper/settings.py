"""The spans and choices of a reproduction run (dimensionless time tau, paper section 5)."""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..support import check_choice

#: the file formats of reproduce's figures (Matplotlib's writers; pdf and svg are vector)
FIGURE_FORMATS = ("png", "pdf", "svg")


@dataclass(frozen=True)
class Settings:
    """Spans and choices of a reproduction run.

    Each run goes from tau = 0 to ``t_end``; samples in [t_transient, t_end] are analysed (the
    paper's: [10,000, 12,000], h = 0.001, zero start).  Lyapunov exponents are averaged over
    ``lyapunov_span`` from the state at t_transient (``lyapunov_span_scan`` for the k scan and
    the probes).  The labels the verdicts read come from :func:`stickslip.regime` (an ensemble of
    ``decide_members`` starts run until decided, within ``decide_budget`` tau each).  Which motions
    coexist: :func:`stickslip.attractors` from ``atlas_n`` starts within ``atlas_size`` of the zero
    state (symmetric and generic), within ``atlas_budget`` tau each; along V0 at ``k``, the attractor
    continuation (:func:`stickslip.continue_attractors`) over ``along`` = (first, last, count)
    values, from ``along_n`` generic starts within ``atlas_size`` of the zero state.  Figures are written as
    ``figure_format`` (one of :data:`FIGURE_FORMATS`)."""

    cases: tuple[float, ...] = (0.002, 0.05)
    k: float = 0.1
    k_values: tuple[float, ...] = (0.01, 0.1, 1.0)
    t_transient: float = 10000.0
    t_end: float = 12000.0
    h: float = 1e-3
    record_every: int = 10
    lyapunov_span: float = 2000.0
    lyapunov_span_scan: float = 1000.0
    perturbation: float = 1e-6
    perturb_state: str = "X_II1"
    probes: tuple[float, ...] = (0.02, 0.075)
    continuation: tuple[float, float, int] = (0.001, 0.08, 80)
    section: tuple[str, float, int] = ("dX_I2", 0.0, -1)
    decide_budget: float = 1e5
    decide_members: int = 8
    atlas_n: int = 16
    atlas_budget: float = 2e4
    atlas_size: float = 1e-3
    along: tuple[float, float, int] = (0.002, 0.08, 14)  # V0 values of the attractor continuation (linspace)
    along_n: int = 8
    chart: tuple[float, float, float, float] = (0.001, 0.08, 0.01, 10.0)  # V0 range, k range
    chart_grid: tuple[int, int] = (41, 31)
    quick: bool = False
    figure_format: str = "png"

    def __post_init__(self) -> None:
        check_choice("figure_format", self.figure_format, FIGURE_FORMATS)

    def to_dict(self) -> dict:
        return asdict(self)

    def along_values(self) -> list[float]:
        """The V0 values of the attractor continuation along V0."""
        a, b, n = self.along
        return [round(float(v), 12) for v in np.linspace(a, b, int(n))]

    def figure_name(self, stem: str) -> str:
        """The file name of a figure: ``stem`` with the settings' ``figure_format`` as suffix."""
        return f"{stem}.{self.figure_format}"


FULL = Settings()
QUICK = Settings(t_transient=1000.0, t_end=1500.0, lyapunov_span=800.0, lyapunov_span_scan=200.0,
                 probes=(0.075,), continuation=(0.001, 0.08, 40), decide_budget=4e3, decide_members=4, atlas_n=8,
                 atlas_budget=2e3, along=(0.002, 0.08, 4), along_n=4, chart_grid=(13, 9), quick=True)


#: the paper's figure numbers (phase, Poincare map, spectra) of each case (section 5)
FIGURE_NUMBERS = {0: (2, 3, 4), 1: (5, 6, 7)}
#: span (tau) over which zero-start runs with different k are compared
K_CHECK_SPAN = 100.0
