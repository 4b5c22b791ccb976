"""Symmetry of identical subsystems: synchronisation groups, the I/II swap (or the cyclic shift of
n subsystems), in-phase and transverse bases, equivariance, and the paper model's normal forces.

``system.groups`` lists groups of equivalent states, one member per subsystem (X_I1 ~ X_II1 ~ ...).
The synchronous manifold is x_I = x_II = ... (all members of every group equal).  The
permutation P of :func:`swap_permutation` has it as its fixed points: for two subsystems the swap,
for n the cyclic shift of the members; the projection on the manifold is the average over P's
orbit (:func:`orbit_average`).  The in-phase subspace (P v = v) and the transverse one (its
orthogonal complement; P v = -v for two) split the Jacobian on the manifold.  Normal forces
n_j = f_g - (e_j1 Y_j1 - e_j2 phi_j) (eqs. 32-33; contact while n_j > 0).
"""
from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from .errors import StateError


def check_groups(names: Sequence[str], groups) -> list[tuple[int, ...]]:
    """Index tuples of the synchronisation groups; every group must hold the same number (>= 2)
    of known states, each state in one group only."""
    if groups is None:
        raise StateError("no synchronisation groups: this system has none (system.groups is None); "
                         "pass groups=[[state_I, state_II], ...]")
    names = list(names)
    out, seen = [], set()
    for g in groups:
        g = list(g)
        if len(g) < 2 or (out and len(g) != len(out[0])):
            raise StateError(f"synchronisation group {g!r} is invalid; allowed: one state per subsystem, "
                             f"the same number (>= 2) in every group ([state_I, state_II, ...])")
        idx = []
        for s in g:
            if s not in names:
                raise StateError(f"unknown state {s!r} in synchronisation groups; allowed: {names}")
            i = names.index(s)
            if i in seen:
                raise StateError(f"state {s!r} appears in two synchronisation groups")
            seen.add(i)
            idx.append(i)
        out.append(tuple(idx))
    return out


def group_order(names: Sequence[str], groups) -> int:
    """The number of subsystems in the groups (the order of :func:`swap_permutation`'s P)."""
    checked = check_groups(names, groups)
    return len(checked[0]) if checked else 1


def swap_permutation(names: Sequence[str], groups) -> np.ndarray:
    """perm with (P x)[i] = x[perm[i]] whose fixed points are the synchronous manifold: the
    exchange of the two members of every group, or for more the cyclic shift (I <- II <- ... <- I)."""
    perm = np.arange(len(names))
    for g in check_groups(names, groups):
        for k, i in enumerate(g):
            perm[i] = g[(k + 1) % len(g)]
    return perm


def orbit_average(v: np.ndarray, perm: np.ndarray, order: int) -> np.ndarray:
    """(v + P v + ... + P^(order-1) v) / order along axis 0: the projection on the synchronous
    manifold (for two subsystems (v + P v) / 2).  Every member gets the value of its group's
    first (lowest-index) member, so the members are exactly equal (sums in another order round
    differently); states in no group are returned unchanged."""
    total, shifted = v.copy(), v
    first, cur = np.arange(len(perm)), np.arange(len(perm))
    for _ in range(order - 1):
        shifted = shifted[perm]
        total = total + shifted
        cur = perm[cur]
        first = np.minimum(first, cur)
    out = (total / order)[first]
    alone = perm == np.arange(len(perm))  # ungrouped states: kept exactly (3 v / 3 may round)
    out[alone] = v[alone]
    return out


def mode_pattern(names: Sequence[str], groups, v: np.ndarray) -> np.ndarray:
    """The pattern across the subsystems of a transverse vector ``v`` (n_states,, real or complex):
    the leading left singular vector of its (subsystem x group) matrix, made real (phase of its
    largest entry removed), unit length, largest entry positive.  A mode of a chain of identical
    subsystems, v = phi (x) psi, gives phi: (1, -1) / sqrt 2 for two, (1, 0, -1) / sqrt 2 or
    (-1, 2, -1) / sqrt 6 for a chain of three."""
    idx = np.array(check_groups(names, groups))  # (n_groups, members)
    u = np.linalg.svd(np.asarray(v)[idx].T)[0][:, 0]
    k = int(np.argmax(np.abs(u)))
    u = (u * np.exp(-1j * np.angle(u[k]))).real
    return u / np.linalg.norm(u)


def synchronise(X: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """States ``X`` (..., n) projected on the synchronous manifold along the last axis: for a swap
    (two subsystems) (X + X P) / 2, for the cyclic shift of more the orbit average (:func:`orbit_average`)."""
    order, cur = 1, perm.copy()
    while not np.array_equal(cur, np.arange(len(perm))):
        cur, order = cur[perm], order + 1
    if order <= 2:
        return 0.5 * (X + X[..., perm])
    flat = X.reshape(-1, X.shape[-1])
    return np.stack([orbit_average(row, perm, order) for row in flat]).reshape(X.shape)


def orbit_deviation(v: np.ndarray, perm: np.ndarray, order: int) -> np.ndarray:
    """v minus its orbit average, written ((order-1) v - P v - ... ) / order (for two subsystems
    (v - P v) / 2): the projection on the transverse subspace."""
    total, shifted = (order - 1) * v, v
    for _ in range(order - 1):
        shifted = shifted[perm]
        total = total - shifted
    return total / order


def symmetry_bases(names: Sequence[str], groups) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal bases (B_s, B_a) of the in-phase subspace (all members of each group equal;
    also every ungrouped state) and of the transverse subspace (the members' deviations: per group
    of r members the r - 1 Helmert contrasts (1, .., 1, -k, 0, ..) / sqrt(k (k + 1)); for two
    subsystems (1, -1) / sqrt 2, P v = -v); together they span the whole state space."""
    n = len(names)
    groups = check_groups(names, groups)
    grouped = {i for g in groups for i in g}
    bs, ba = [], []
    for g in groups:
        v = np.zeros(n); v[list(g)] = 1 / np.sqrt(float(len(g))); bs.append(v)
        for k in range(1, len(g)):
            w = np.zeros(n)
            w[list(g[:k])] = 1 / np.sqrt(float(k * (k + 1)))
            w[g[k]] = -k / np.sqrt(float(k * (k + 1)))
            ba.append(w)
    for i in range(n):
        if i not in grouped:
            v = np.zeros(n); v[i] = 1.0; bs.append(v)
    return np.array(bs).T.reshape(n, len(bs)), np.array(ba).T.reshape(n, len(ba))


def is_equivariant(system, p, groups=None, tol: float = 1e-9, samples: int = 4) -> bool:
    """Whether the subsystems are identical at ``p``, at a few deterministic random states.

    Two subsystems: f(P x) = P f(x) for the swap P.  More (a chain, whose ends have one
    neighbour: no permutation of all of them commutes with f): the synchronous manifold is
    invariant, f(x) = Π f(x) for x = Π x (Π the orbit average), and so is its transverse
    subspace under the Jacobian there, B_s^T J B_a = 0: J block-diagonal in (B_s, B_a), as the
    swap's equivariance makes it for two (symmetric couplings; invariance alone would already
    define transverse exponents, this keeps the check as strict as "identical subsystems")."""
    groups = system.groups if groups is None else groups
    perm = swap_permutation(system.state_names, groups)
    order = group_order(system.state_names, groups)
    rng = np.random.default_rng(12345)
    if order > 2:
        Bs, Ba = symmetry_bases(system.state_names, groups)
    for _ in range(samples):
        x = rng.normal(scale=0.01, size=system.n_states)
        if order == 2:
            f, fp = system.rhs(x, p), system.rhs(x[perm], p)
            if np.max(np.abs(fp - f[perm])) > tol * (1 + np.max(np.abs(f))):
                return False
            continue
        x = orbit_average(x, perm, order)
        f, J = system.rhs(x, p), system.jacobian(x, p)
        scale = 1 + np.max(np.abs(f)) + np.max(np.abs(J))
        if max(np.max(np.abs(orbit_deviation(f, perm, order))), np.max(np.abs(Bs.T @ J @ Ba))) > tol * scale:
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
    """Distance from synchrony per sample of x (samples, states): sqrt of the sum over groups and
    members j >= II of (x_j - x_I)^2 (for two subsystems |x_I - x_II|, Euclidean over all groups)."""
    groups = check_groups(names, groups)
    first = [g[0] for g in groups for _ in g[1:]]
    others = [i for g in groups for i in g[1:]]
    return np.sqrt(np.sum((x[:, others] - x[:, first]) ** 2, axis=1))


def partner_positions(names: Sequence[str], groups, n_positions: int) -> list[int]:
    """For each of the first ``n_positions`` states the index of its swap partner (itself when ungrouped)."""
    perm = swap_permutation(names, groups) if groups else np.arange(len(names))
    return [int(i) for i in perm[:n_positions]]
