"""What the paper prints, transcribed once, as data.

Section 4 (identical subsystems, eq. 39): the dimensionless parameter values as printed,
with decimal commas read as points.  The printed text is kept next to each value where the
label is itself a typo (``c_I4 = c_II4 = c_3``).
"""
from __future__ import annotations

#: Section 4 values of eq. (39); key -> (value, printed text).
SECTION4: dict[str, tuple[float, str]] = {
    "a1": (0.07836, "a_{I 1}=a_{I I 1}=a_{1}=0,07836"),
    "a2": (0.03344, "a_{I 2}=a_{I I 2}=a_{2}=0,03344"),
    "a3": (0.04058, "a_{I 3}=a_{I I 3}=a_{3}=0,04058"),
    "b1": (0.09375, "b_{I 1}=b_{I I 1}=b_{1}=0,09375"),
    "b2": (0.03314, "b_{I 2}=b_{I I 2}=b_{2}=0,03314"),
    "c1": (0.02689, "c_{I 1}=c_{I I 1}=c_{1}=0,02689"),
    "c2": (0.02666, "c_{I 2}=c_{I I 2}=c_{2}=0,02666"),
    "c3": (0.06181, "c_{I 3}=c_{I I 3}=c_{3}=0,06181"),
    "c4": (0.03264, "c_{I 4}=c_{I I 4}=c_{3}=0,03264"),
    "d1": (1.0, "d_{I I 1}=d_{I I 2}=1"),
    "d2": (1.0, "d_{I I 1}=d_{I I 2}=1"),
    "f_g": (0.00529, "f_{g}=0,00529"),
    "e1": (1.37931, "e_{I 1}=e_{I I 1}=e_{1}=1,37931"),
    "e2": (0.47237, "e_{I 2}=e_{I I 2}=e_{2}=0,47237"),
    "mu0": (0.8, "\\mu_{0}=0,8"),
    "alpha": (15.59, "\\alpha=15,59"),
    "beta": (4252.12, "\\beta=4252,12"),
    "eps": (0.0001, "\\varepsilon=0,0001"),
}

#: The two belt speeds of section 5 and what the paper claims for each.
CASES = {
    0.002: "chaotic (Figs. 2-4: phase trajectories, Poincare map, power spectrum)",
    0.05: "periodic (Figs. 5-7)",
}


def section4_value(name: str) -> float:
    """Value of a paper-named dimensionless parameter (a_I1, c_II4, d_II2, ...) in section 4."""
    if name in SECTION4:
        return SECTION4[name][0]
    letter, _, rest = name.partition("_")
    index = rest.lstrip("I")
    return SECTION4[f"{letter}{index}"][0]
