"""Symmetry of identical subsystems: synchronisation groups, the I/II swap, in-phase and
transverse bases, equivariance, and the paper model's normal forces.

``system.groups`` lists pairs of equivalent states (X_I1 ~ X_II1, ...).  The swap P exchanges the
members of each pair; the in-phase subspace (P v = v) and the transverse one (P v = -v) split the
Jacobian on the synchronisation manifold x_I = x_II.  Normal forces n_j = f_g - (e_j1 Y_j1 -
e_j2 phi_j) (eqs. 32-33; contact while n_j > 0).
"""
from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from .errors import StateError

def check_groups(names: Sequence[str], groups) -> list[tuple[int, int]]:
    """Index pairs of the synchronisation groups; every group must be a pair of known states."""
    if groups is None:
        raise StateError("no synchronisation groups: this system has none (system.groups is None); "
                         "pass groups=[[state_I, state_II], ...]")
    names = list(names)
    pairs, seen = [], set()
    for g in groups:
        g = list(g)
        if len(g) != 2:
            raise StateError(f"synchronisation group {g!r} is invalid; allowed: pairs [state_I, state_II]")
        idx = []
        for s in g:
            if s not in names:
                raise StateError(f"unknown state {s!r} in synchronisation groups; allowed: {names}")
            i = names.index(s)
            if i in seen:
                raise StateError(f"state {s!r} appears in two synchronisation groups")
            seen.add(i)
            idx.append(i)
        pairs.append((idx[0], idx[1]))
    return pairs


def swap_permutation(names: Sequence[str], groups) -> np.ndarray:
    """perm with (P x)[i] = x[perm[i]]: exchanges the two members of every group."""
    perm = np.arange(len(names))
    for i, j in check_groups(names, groups):
        perm[i], perm[j] = j, i
    return perm


def symmetry_bases(names: Sequence[str], groups) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal bases (B_s, B_a) of the in-phase subspace (P v = v; also every ungrouped state)
    and of the transverse subspace (P v = -v); together they span the whole state space."""
    n = len(names)
    pairs = check_groups(names, groups)
    grouped = {i for pr in pairs for i in pr}
    r = 1 / np.sqrt(2.0)
    bs, ba = [], []
    for i, j in pairs:
        v = np.zeros(n); v[i] = v[j] = r; bs.append(v)
        w = np.zeros(n); w[i], w[j] = r, -r; ba.append(w)
    for i in range(n):
        if i not in grouped:
            v = np.zeros(n); v[i] = 1.0; bs.append(v)
    return np.array(bs).T.reshape(n, len(bs)), np.array(ba).T.reshape(n, len(ba))


def is_equivariant(system, p, groups=None, tol: float = 1e-9, samples: int = 4) -> bool:
    """Whether f(P x) = P f(x) (identical subsystems) at a few deterministic random states."""
    groups = system.groups if groups is None else groups
    perm = swap_permutation(system.state_names, groups)
    rng = np.random.default_rng(12345)
    for _ in range(samples):
        x = rng.normal(scale=0.01, size=system.n_states)
        f, fp = system.rhs(x, p), system.rhs(x[perm], p)
        if np.max(np.abs(fp - f[perm])) > tol * (1 + np.max(np.abs(f))):
            return False
    return True


_LABEL = re.compile(r"^dX_([IVX]+)2$")


def subsystem_labels(state_names: Sequence[str], parameter_names: Sequence[str]) -> list[str]:
    """Labels j (``I``, ``II``) of subsystems that have the paper's contact structure:
    states dX_j2, Y_j1, phi_j and parameters e_j1, e_j2, f_g, V_j0."""
    labels = []
    for s in state_names:
        m = _LABEL.match(s)
        if not m:
            continue
        j = m.group(1)
        if ({f"Y_{j}1", f"phi_{j}", f"X_{j}2"} <= set(state_names)
                and {f"e_{j}1", f"e_{j}2", "f_g", f"V_{j}0"} <= set(parameter_names)):
            labels.append(j)
    return labels


def normal_forces(state_names: Sequence[str], x: np.ndarray, params: dict[str, float]) -> dict | None:
    """n_j = f_g - (e_j1 Y_j1 - e_j2 phi_j) per subsystem j, for one state (floats) or a sample
    array (samples, states) (arrays); None when the system has no such structure."""
    labels = subsystem_labels(state_names, list(params))
    if not labels:
        return None
    names = list(state_names)
    x = np.asarray(x, float)
    out = {}
    for j in labels:
        y, phi = x[..., names.index(f"Y_{j}1")], x[..., names.index(f"phi_{j}")]
        nj = params["f_g"] - (params[f"e_{j}1"] * y - params[f"e_{j}2"] * phi)
        out[f"n_{j}"] = float(nj) if np.ndim(nj) == 0 else nj
    return out



def sync_error(names: Sequence[str], groups, x: np.ndarray) -> np.ndarray:
    """|x_I - x_II| (Euclidean over all groups) per sample of x (samples, states)."""
    pairs = check_groups(names, groups)
    a, b = [i for i, _ in pairs], [j for _, j in pairs]
    return np.sqrt(np.sum((x[:, a] - x[:, b]) ** 2, axis=1))


def partner_positions(names: Sequence[str], groups, n_positions: int) -> list[int]:
    """For each of the first ``n_positions`` states the index of its swap partner (itself when ungrouped)."""
    perm = swap_permutation(names, groups) if groups else np.arange(len(names))
    return [int(i) for i in perm[:n_positions]]
