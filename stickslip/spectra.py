"""Power spectra of one state of a trajectory (scipy.signal Welch or periodogram).

Frequencies are in cycles per unit of dimensionless time tau (the sampling rate is 1 / the
trajectory's sample spacing); multiply by 2 pi for angular frequencies.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, StateError
from .trajectory import Trajectory

METHODS = ("welch", "periodogram")


@dataclass
class Spectrum:
    """``freq`` (cycles per unit tau), power spectral density ``power``, and ``peaks``: the
    dominant local maxima as (freq, power), strongest first."""

    freq: np.ndarray
    power: np.ndarray
    peaks: list[tuple[float, float]]
    state: str
    method: str
    fs: float

    def __repr__(self) -> str:
        peaks = ", ".join(f"{f:.4g}" for f, _ in self.peaks[:3]) or "none"
        return (f"Spectrum({self.state}, {self.method}, {len(self.freq)} frequencies up to {self.fs / 2:g} "
                f"cycles per unit tau; strongest peaks at f = {peaks})")

    def _repr_html_(self) -> str:
        return f"<b>Spectrum</b>: {self!r}".replace("Spectrum(", "(", 1)

    def to_dict(self) -> dict:
        return {"state": self.state, "method": self.method, "fs": self.fs,
                "peaks": [[f, p] for f, p in self.peaks],
                "freq": self.freq.tolist(), "power": self.power.tolist()}


def power_spectrum(trajectory: Trajectory, state: str, method: str = "welch", t_from: float | None = None,
                   nperseg: int | None = None, window: str = "hann", detrend: str | bool = "constant",
                   n_peaks: int = 5, prominence: float = 1e-3) -> Spectrum:
    """Power spectral density of ``trajectory[state]`` for samples with t >= ``t_from``.

    ``method`` "welch" (segments of ``nperseg`` samples, default min(len, 2^16), half overlap)
    or "periodogram".  ``peaks``: up to ``n_peaks`` local maxima of the PSD whose prominence is
    at least ``prominence`` times the maximum, strongest first; the zero frequency is excluded.
    The samples must be equally spaced."""
    if method not in METHODS:
        raise ParameterError(f"method={method!r} is invalid; allowed: {list(METHODS)}")
    if not isinstance(trajectory, Trajectory):
        raise ParameterError(f"power_spectrum needs a Trajectory, got {type(trajectory).__name__}")
    y = trajectory[state]  # StateError for an unknown name
    t = trajectory.t
    if t_from is not None:
        sel = t >= t_from
        t, y = t[sel], y[sel]
    if len(t) < 8:
        raise StateError(f"power_spectrum needs at least 8 samples; got {len(t)} (t_from={t_from})")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=0):
        raise StateError("power_spectrum needs equally spaced samples")
    if not (isinstance(n_peaks, (int, np.integer)) and n_peaks >= 0):
        raise ParameterError(f"n_peaks={n_peaks!r} is invalid; allowed: an integer >= 0")
    fs = 1.0 / float(dt[0])
    from scipy import signal

    if method == "welch":
        if nperseg is None:
            nperseg = min(len(y), 2 ** 16)
        if not (isinstance(nperseg, (int, np.integer)) and 8 <= nperseg <= len(y)):
            raise ParameterError(f"nperseg={nperseg!r} is invalid; allowed: 8 <= nperseg <= {len(y)}")
        f, pxx = signal.welch(y, fs=fs, window=window, nperseg=nperseg, detrend=detrend)
    else:
        f, pxx = signal.periodogram(y, fs=fs, window=window, detrend=detrend)
    peaks: list[tuple[float, float]] = []
    if n_peaks and pxx.size > 2 and np.max(pxx) > 0:
        idx, _ = signal.find_peaks(pxx, prominence=prominence * float(np.max(pxx)))
        idx = idx[f[idx] > 0]
        idx = idx[np.argsort(-pxx[idx])][:n_peaks]
        peaks = [(float(f[i]), float(pxx[i])) for i in idx]
    return Spectrum(f, pxx, peaks, state, method, fs)
