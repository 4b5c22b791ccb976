"""The output grid and tolerances every run is checked against, whatever integrates it: fixed-step
RK4 (:mod:`stickslip.runs`), CVODES (:mod:`stickslip.stiff`) and the event-driven runs
(:mod:`stickslip.nonsmooth`) record at tau_k = (first + k record_every) h up to t_end, the last
sample being the end state."""
from __future__ import annotations

import math

from .errors import ParameterError
from .support import check_integer, check_number

MAX_RECORD_BYTES = 8 * 2**30  # a run's recorded samples stay well inside memory
#: Largest rtol / atol of the adaptive integrators (looser ones gave errors of the size of the states).
MAX_TOLERANCE = 1e-2


def plan(t_end: float, h: float, t_transient: float, record_every: int, n_states: int) -> tuple[int, int, int]:
    """(total steps, first recorded step, number of records) of a run to ``t_end`` in steps of ``h``
    recording every ``record_every`` steps from ``t_transient``, or ParameterError: ``t_end`` a
    whole number of steps, ``record_every`` dividing the recorded steps (the last sample is the
    end state), the record within :data:`MAX_RECORD_BYTES`."""
    h = check_number("step h", h, low=0, low_open=True)
    t_end = check_number("t_end", t_end, low=0, low_open=True)
    t_transient = check_number("t_transient", t_transient, low=0)
    record_every = check_integer("record_every", record_every, low=1)
    if not t_transient < t_end:
        raise ParameterError(f"t_transient={t_transient!r} is invalid; allowed: 0 <= t_transient < t_end={t_end:g}")
    nsteps = int(round(t_end / h))
    if nsteps < 1:
        raise ParameterError(f"h={h:g} is longer than the run (t_end={t_end:g}); allowed: h <= t_end")
    if abs(nsteps * h - t_end) > 1e-6 * h:
        raise ParameterError(f"t_end={t_end:g} is not a whole number of steps h={h:g}; "
                             f"allowed: t_end = N h, e.g. {nsteps * h:g}")
    first = int(math.ceil(t_transient / h - 1e-9))
    if (nsteps - first) % record_every:
        raise ParameterError(f"record_every={record_every} does not divide the {nsteps - first} recorded steps "
                             f"(t_transient={t_transient:g} to t_end={t_end:g}, h={h:g}), so the last record "
                             f"would not be the end state; allowed: a divisor, e.g. "
                             f"{math.gcd(nsteps - first, record_every) or 1}")
    nrec = (nsteps - first) // record_every + 1
    size = nrec * n_states * 8  # bytes per recorded trajectory
    if size > MAX_RECORD_BYTES:
        raise ParameterError(f"recording {nrec:,} samples (t_end={t_end:g}, t_transient={t_transient:g}, "
                             f"record_every={record_every}) needs ~{size / 2**30:.1f} GiB; allowed: at most "
                             f"{MAX_RECORD_BYTES / 2**30:.0f} GiB: record later or less often")
    return nsteps, first, nrec


def sample_grid(t_end: float, h: float, t_transient: float, record_every: int,
                n_states: int) -> tuple[float, float, int]:
    """(first sample time, sample spacing, number of samples) of :func:`plan`'s grid, in tau."""
    _, first, nrec = plan(t_end, h, t_transient, record_every, n_states)
    return first * h, record_every * h, nrec


def check_tolerances(rtol: float, atol: float) -> tuple[float, float]:
    """Both tolerances finite, > 0 and <= :data:`MAX_TOLERANCE`, else ParameterError naming the bad one."""
    return (check_number("tolerance rtol", rtol, low=0, low_open=True, high=MAX_TOLERANCE),
            check_number("tolerance atol", atol, low=0, low_open=True, high=MAX_TOLERANCE))
