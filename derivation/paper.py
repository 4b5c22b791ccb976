"""What the paper prints, transcribed once, as data.

Nothing here is computed: derivation/verify.py compares these items with the derivation.

Section 4 (identical subsystems, eq. 39): the dimensionless parameter values as printed,
with decimal commas read as points.  The printed text is kept next to each value where the
label is itself a typo (``c_I4 = c_II4 = c_3``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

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


# ---------------------------------------------------------------------------------------------
# Printed equations (eqs. 3-9, 10-29, 30-34, 39) as data.
#
# Every printed expression is kept as a SymPy-parsable *template* in the paper's own symbols
# (ASCII: m_I1, k_I4x, l_II7, phi_I, x_I2, dx_I2 = dx_I2/dt, ddx_I1 = d2x_I1/dt2, X_I1, ddX_I1,
# ...; ``One(.)`` is the indicator 1(.) of eq. (4); ``mu_k``, ``mu_Ik``, ``f_Ik`` are the
# friction functions).  Wherever the printed (OCR'd) text is not a clean symbol, the template
# holds a ``$slot`` and ``slots[slot]`` records the printed token, every candidate reading
# of it (a reading is the text put in place of ``$slot``), what kind of discrepancy it is and,
# when *no* reading of the printed token is right, the ``correction`` we believe was meant.
# derivation/verify.py decides, by comparing with the derivation, which readings are right:
# nothing here asserts that a reading is correct.
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Slot:
    """One doubtful token of a printed formula."""

    printed: str  # the token as OCR'd (LaTeX)
    readings: tuple[str, ...]  # what it can be read as (template text)
    kind: str  # "typo" | "error" | "notation"
    note: str = ""
    correction: str | None = None  # what was meant when no reading can be right


@dataclass(frozen=True)
class Printed:
    """A printed expression (or equation ``lhs = rhs``) with its paper location."""

    location: str
    latex: str  # the OCR'd text, as printed
    lhs: str  # template
    rhs: str = "0"  # template (equations); "0" for expressions and homogeneous equations
    slots: dict[str, Slot] = field(default_factory=dict)
    note: str = ""


def _s(printed: str, readings, kind: str = "typo", note: str = "", correction: str | None = None) -> Slot:
    return Slot(printed, tuple(readings) if not isinstance(readings, str) else (readings,), kind, note,
                correction)


# Recurring OCR ambiguities: "1" rendered as "I" in subscripts.
def _K_IIX() -> Slot:
    return _s("k_{I I x}", ("k_I1x", "k_II1x"),
              note="OCR subscript 'I I x': k_I1x ('1' read as 'I') or k_II1x (a dropped '1')")


def _L_II() -> Slot:
    return _s("l_{I I}", ("l_I1", "l_II1"),
              note="OCR subscript 'I I': l_I1 ('1' read as 'I') or l_II1 (a dropped '1')")


# ----------------------------------------------------------------------------- eq. (7), T
EQ7 = Printed(
    "eq. 7",
    r"T=\frac{1}{2} m_{I 1}\left(\dot{x}_{I 1}^{2}+\dot{y}_{I 1}^{2}\right)+\frac{1}{2} I_{I} "
    r"\dot{\varphi}_{I}^{2}+\frac{1}{2} m_{I 2} \dot{x}_{I 2}^{2}+\frac{1}{2} m_{I I 1}\left("
    r"\dot{x}_{I I 1}^{2}+\dot{y}_{I I 1}^{2}\right)+\frac{1}{2} I_{I I} \dot{\varphi}_{I I}^{2}+"
    r"\frac{1}{2} m_{I I 2} \dot{x}_{I I 2}^{2}",
    "1/2*m_I1*(dx_I1**2 + dy_I1**2) + 1/2*I_I*dphi_I**2 + 1/2*m_I2*dx_I2**2"
    " + 1/2*m_II1*(dx_II1**2 + dy_II1**2) + 1/2*I_II*dphi_II**2 + 1/2*m_II2*dx_II2**2",
)

# ----------------------------------------------------------------------------- eq. (8), V
#: Eq. (8) term by term, in printed order.
EQ8: list[Printed] = [
    Printed("eq. 8, term k_I1x", r"\frac{1}{2} k_{I 1 x}\left(x_{I 1}+l_{I 1} \varphi_{I}-x_{I 2}\right)^{2}",
            "1/2*k_I1x*(x_I1 + l_I1*phi_I - x_I2)**2"),
    Printed("eq. 8, term k_I2x", r"\frac{1}{2} k_{I 2 x}\left(x_{I 1}+l_{I 1} \varphi_{I}-x_{I 2}\right)^{2}",
            "1/2*k_I2x*(x_I1 + l_I1*phi_I - x_I2)**2"),
    Printed("eq. 8, term k_I3y", r"\frac{1}{2} k_{I 3 y}\left(y_{I 1}-l_{I 3} \varphi_{I}\right)^{2}",
            "1/2*k_I3y*(y_I1 - l_I3*phi_I)**2"),
    Printed("eq. 8, term k_I4x", r"\frac{1}{2} k_{I 4 x}\left(x_{I 1}-l_{I 2} \varphi_{I}\right)^{2}",
            "1/2*k_I4x*(x_I1 - l_I2*phi_I)**2"),
    Printed("eq. 8, term k_I4y", r"\frac{1}{2} k_{I 4 y}\left(y_{I 1}-l_{I 4} \varphi_{I}\right)^{2}",
            "1/2*k_I4y*(y_I1 - l_I4*phi_I)**2"),
    Printed("eq. 8, term k_I5x", r"\frac{1}{2} k_{I 5 x}\left(x_{I 1}+l_{I 5} \varphi_{I}\right)^{2}",
            "1/2*k_I5x*(x_I1 + l_I5*phi_I)**2"),
    Printed("eq. 8, term k_I5y", r"\frac{1}{2} k_{I 5 y}\left(y_{I 1}-l_{I 6} \varphi_{I}\right)^{2}",
            "1/2*k_I5y*(y_I1 - l_I6*phi_I)**2"),
    Printed("eq. 8, term k_I6x", r"\frac{1}{2} k_{I 6 x}\left(x_{I 1}-l_{I 2} \varphi_{I}\right)^{2}",
            "1/2*k_I6x*(x_I1 - l_I2*phi_I)**2"),
    Printed("eq. 8, term k_I6y", r"\frac{1}{2} k_{I 6 y}\left(y_{I 1}+l_{I 7} \varphi_{I}\right)^{2}",
            "1/2*k_I6y*(y_I1 + l_I7*phi_I)**2"),
    Printed("eq. 8, term m_I1 g", r"m_{I 1} g y_{I 1}", "m_I1*g*y_I1"),
    Printed("eq. 8, term k_II1x",
            r"\frac{1}{2} k_{I I 1 x}\left(x_{I I 1}+l_{I I 1} \varphi_{I}-x_{I I 2}\right)^{2}",
            "1/2*k_II1x*(x_II1 + l_II1*$phi - x_II2)**2",
            slots={"phi": _s(r"\varphi_{I}", "phi_I", "typo",
                             "the k_II1x spring joins m_II1's arm to m_II2; eq. 9 (x_II1, phi_II, x_II2 rows) "
                             "is written with phi_II here. As printed the spring would couple subsystem II "
                             "to phi_I (a second coupling besides k_s).", correction="phi_II")}),
    Printed("eq. 8, term k_II2x",
            r"\frac{1}{2} k_{I I 2 x}\left(x_{I I 1}+l_{I I 1} \varphi_{I I}-x_{I I 2}\right)^{2}",
            "1/2*k_II2x*(x_II1 + l_II1*phi_II - x_II2)**2"),
    Printed("eq. 8, term k_II3y", r"\frac{1}{2} k_{I I 3 y}\left(y_{I I 1}-l_{I I 3} \varphi_{I I}\right)^{2}",
            "1/2*k_II3y*(y_II1 - l_II3*phi_II)**2"),
    Printed("eq. 8, term k_II4x", r"\frac{1}{2} k_{I I 4 x}\left(x_{I I 1}-l_{I I 2} \varphi_{I I}\right)^{2}",
            "1/2*k_II4x*(x_II1 - l_II2*phi_II)**2"),
    Printed("eq. 8, term k_II4y", r"\frac{1}{2} k_{I I 4 y}\left(y_{I I 1}-l_{I I 4} \varphi_{I I}\right)^{2}",
            "1/2*k_II4y*(y_II1 - l_II4*phi_II)**2"),
    Printed("eq. 8, term k_II5x", r"\frac{1}{2} k_{I I 5 x}\left(x_{I I 1}+l_{I I 5} \varphi_{I I}\right)^{2}",
            "1/2*k_II5x*(x_II1 + l_II5*phi_II)**2"),
    Printed("eq. 8, term k_II5y", r"\frac{1}{2} k_{I I 5 y}\left(y_{I I 1}-l_{I I 6} \varphi_{I I}\right)^{2}",
            "1/2*k_II5y*(y_II1 - l_II6*phi_II)**2"),
    Printed("eq. 8, term k_II6x", r"\frac{1}{2} k_{I I 6 x}\left(x_{I I 1}-l_{I I 2} \varphi_{I I}\right)^{2}",
            "1/2*k_II6x*(x_II1 - l_II2*phi_II)**2"),
    Printed("eq. 8, term k_II6y", r"\frac{1}{2} k_{I I 6 y}\left(y_{I I 1}+l_{I I 7} \varphi_{I I}\right)^{2}",
            "1/2*k_II6y*(y_II1 + l_II7*phi_II)**2"),
    Printed("eq. 8, term m_II1 g", r"m_{I I 1} g y_{I I 1}", "m_II1*g*y_II1"),
    Printed("eq. 8, term k_s", r"\frac{1}{2} k_{s}\left(\varphi_{I}-\varphi_{I I}\right)^{2}",
            "1/2*k_s*(phi_I - phi_II)**2"),
]

# ----------------------------------------------------------------------------- eq. (9)
_FRICTION_I = ("$mu(v_I0 - dx_I2)*(m_I2*g - (k_I3y*y_I1 - k_I3y*l_I3*phi_I))"
               "*One(m_I2*g - (k_I3y*y_I1 - k_I3y*l_I3*phi_I))")
_MU_NOTE = ("eq. 9 writes the kinetic friction coefficient as mu_k for both subsystems; eqs. 5-6 "
            "(and eqs. 30-31) write mu_Ik and mu_IIk")

#: Eq. (9), one entry per generalised coordinate (eq. 2 order), lhs = rhs as printed.
EQ9: dict[str, Printed] = {
    "x_I1": Printed(
        "eq. 9, x_I1 equation",
        r"\int m_{I 1} \ddot{x}_{I 1}+\left(k_{I 1 x}+k_{I 2 x}+k_{I 4 x}+k_{I 5 x}+k_{I 6 x}\right) x_{I 1}+ "
        r"+\left(k_{I 1 x} l_{I I}+k_{I 2 x} l_{I 1}-k_{I 4 x} l_{I 2}+k_{I 5 x} l_{I 5}-k_{I 6 x} l_{I 2}\right) "
        r"\varphi_{I}-\left(k_{I 1 x}+k_{I 2 x}\right) x_{I 2}=0",
        "m_I1*ddx_I1 + (k_I1x + k_I2x + k_I4x + k_I5x + k_I6x)*x_I1"
        " + (k_I1x*$l + k_I2x*l_I1 - k_I4x*l_I2 + k_I5x*l_I5 - k_I6x*l_I2)*phi_I - (k_I1x + k_I2x)*x_I2",
        slots={"l": _L_II()},
        note="the system brace '{' is OCR'd as '\\int'"),
    "y_I1": Printed(
        "eq. 9, y_I1 equation",
        r"m_{I 1} \ddot{y}_{I 1}+\left(k_{I 3 y}+k_{I 4 y}+k_{I 5 y}+k_{I 6 y}\right) y_{I 1}+ "
        r"+\left(-k_{I 3 y} l_{I 3}-k_{I 4 y} l_{I 4}-k_{I 5 y} l_{I 6}+k_{I 6 y} l_{I 7}\right) \varphi_{I}+m_{I 1} g=0",
        "m_I1*ddy_I1 + (k_I3y + k_I4y + k_I5y + k_I6y)*y_I1"
        " + (-k_I3y*l_I3 - k_I4y*l_I4 - k_I5y*l_I6 + k_I6y*l_I7)*phi_I + m_I1*g"),
    "phi_I": Printed(
        "eq. 9, phi_I equation",
        r"I_{I} \ddot{\varphi}_{I}+\left(k_{I 1 x} l_{I 1}+k_{I 2 x} l_{I 1}-k_{I 4 x} l_{I 2}+k_{I 5 x} l_{I 5}-"
        r"k_{I 6 x} l_{I 2}\right) x_{I 1}+ +\left(-k_{I 3 y} l_{I 3}-k_{I 4 y} l_{I 4}-k_{I 5 y} l_{I 6}+"
        r"k_{I 6 y} l_{I 7}\right) y_{I 1}+ +\left(k_{I 1 x} l_{I 1}^{2}+k_{I 2 x} l_{I 1}^{2}+k_{I 3 y} "
        r"l_{I 3}^{2}+k_{I 4 x} l_{I 2}^{2}+k_{I 4 y} l_{I 4}^{2}+k_{I 5 x} l_{I 5}^{2}+k_{I 5 y} l_{I 6}^{2}+"
        r"k_{I 6 x} l_{I 2}^{2}+k_{I 6 y} l_{I 7}^{2}\right) \varphi_{I}+ -\left(k_{I 1 x}+k_{I 2 x}\right) "
        r"l_{I 1} x_{I 2}+k_{s}\left(\varphi_{I}-\varphi_{I I}\right)=0",
        "I_I*ddphi_I + (k_I1x*l_I1 + k_I2x*l_I1 - k_I4x*l_I2 + k_I5x*l_I5 - k_I6x*l_I2)*x_I1"
        " + (-k_I3y*l_I3 - k_I4y*l_I4 - k_I5y*l_I6 + k_I6y*l_I7)*y_I1"
        " + (k_I1x*l_I1**2 + k_I2x*l_I1**2 + k_I3y*l_I3**2 + k_I4x*l_I2**2 + k_I4y*l_I4**2"
        " + k_I5x*l_I5**2 + k_I5y*l_I6**2 + k_I6x*l_I2**2 + k_I6y*l_I7**2)*phi_I"
        " + -(k_I1x + k_I2x)*l_I1*x_I2 + k_s*(phi_I - phi_II)"),
    "x_I2": Printed(
        "eq. 9, x_I2 equation",
        r"m_{I 2} \ddot{x}_{I 2}-\left(k_{I 1 x}+k_{I 2 x}\right) x_{I 1}-\left(k_{I 1 x}+k_{I 2 x}\right) "
        r"l_{I I} \varphi_{I}+\left(k_{I 1 x}+k_{I 2 x}\right) x_{I 2}= =\mu_{k}\left(v_{I 0}-\dot{x}_{I 2}\right) "
        r"\cdot\left[m_{I 2} g-\left(k_{I 3 y} y_{I 1}-k_{I 3 y} l_{I 3} \varphi_{I}\right)\right] \cdot "
        r"1\left(m_{I 2} g-\left(k_{I 3 y} y_{I 1}-k_{I 3 y} l_{I 3} \varphi_{I}\right),\right.",
        "m_I2*ddx_I2 - (k_I1x + k_I2x)*x_I1 - (k_I1x + k_I2x)*$l*phi_I + (k_I1x + k_I2x)*x_I2",
        _FRICTION_I,
        slots={"l": _L_II(), "mu": _s(r"\mu_{k}", "mu_Ik", "notation", _MU_NOTE)}),
    "x_II1": Printed(
        "eq. 9, x_II1 equation",
        r"\left\{m_{I I I} \ddot{x}_{I I 1}+\left(k_{I I 1 x}+k_{I I 2 x}+k_{I I 4 x}+k_{I I 5 x}+k_{I I 6 x}\right) "
        r"x_{I I 1}+\right. +\left(k_{I 11 x} l_{I I 1}+k_{I I 2 x} l_{I I 1}-k_{I I 4 x} l_{I I 2}+k_{I I 5 x} "
        r"l_{I I 5}-k_{I I 6 x} l_{I I 2}\right) \varphi_{I I}-\left(k_{I I 1 x}+k_{I I 2 x}\right) x_{I I 2}=0",
        "$m*ddx_II1 + (k_II1x + k_II2x + k_II4x + k_II5x + k_II6x)*x_II1"
        " + ($k*l_II1 + k_II2x*l_II1 - k_II4x*l_II2 + k_II5x*l_II5 - k_II6x*l_II2)*phi_II - (k_II1x + k_II2x)*x_II2",
        slots={"m": _s("m_{I I I}", "m_II1", note="OCR: m_II1 with '1' read as 'I'"),
               "k": _s("k_{I 11 x}", "k_II1x", note="OCR: k_II1x with 'I' read as '1'")}),
    "y_II1": Printed(
        "eq. 9, y_II1 equation",
        r"m_{I I 1} \ddot{y}_{I I 1}+\left(k_{I I 3 y}+k_{I I 4 y}+k_{I I 5 y}+k_{I I 6 y}\right) y_{I I 1}+ "
        r"+\left(-k_{I I 3 y} l_{I I 3}-k_{I I 4 y} l_{I I 4}-k_{I I 5 y} l_{I I 6}+k_{I I 6 y} l_{I I 7}\right) "
        r"\varphi_{I I}+m_{I I 1} g=0",
        "m_II1*ddy_II1 + (k_II3y + k_II4y + k_II5y + k_II6y)*y_II1"
        " + (-k_II3y*l_II3 - k_II4y*l_II4 - k_II5y*l_II6 + k_II6y*l_II7)*phi_II + m_II1*g"),
    "phi_II": Printed(
        "eq. 9, phi_II equation",
        r"I_{I I} \ddot{\varphi}_{I I}+\left(k_{I I 1 x} l_{I I 1}+k_{I I 2 x} l_{I I 1}-k_{I I 4 x} l_{I I 2}+"
        r"k_{I I 5 x} l_{I I 5}-k_{I I 6 x} l_{I I 2}\right) x_{I I 1}+ +\left(-k_{I I 3 y} l_{I I 3}-k_{I I 4 y} "
        r"l_{I I 4}-k_{I I 5 y} l_{I I 6}+k_{I I 6 y} l_{I I 7}\right) y_{I I 1}+ +\left(k_{I I 1 x} l_{I I 1}^{2}+"
        r"k_{I I 2 x} l_{I I 1}^{2}+k_{I I 3 y} l_{I I 3}^{2}+k_{I I 4 x} l_{I I 2}^{2}+k_{I I 4 y} l_{I I 4}^{2}+"
        r"k_{I I 5 x} l_{I I 5}^{2}+k_{I I 5 y} l_{I I 6}^{2}\right) \varphi_{I I}+ \left.+k_{I I 6 x} "
        r"l_{I I 2}^{2}+k_{I I 6 y} l_{I I 7}^{2}\right) \varphi_{I I}-\left(k_{I I 1 x}+k_{I I 2 x}\right) "
        r"l_{I I 1} x_{I I 2}+k_{s}\left(\varphi_{I I}-\varphi_{I}\right)=0",
        "I_II*ddphi_II + (k_II1x*l_II1 + k_II2x*l_II1 - k_II4x*l_II2 + k_II5x*l_II5 - k_II6x*l_II2)*x_II1"
        " + (-k_II3y*l_II3 - k_II4y*l_II4 - k_II5y*l_II6 + k_II6y*l_II7)*y_II1"
        " + (k_II1x*l_II1**2 + k_II2x*l_II1**2 + k_II3y*l_II3**2 + k_II4x*l_II2**2 + k_II4y*l_II4**2"
        " + k_II5x*l_II5**2 + k_II5y*l_II6**2$br k_II6x*l_II2**2 + k_II6y*l_II7**2)*phi_II"
        " - (k_II1x + k_II2x)*l_II1*x_II2 + k_s*(phi_II - phi_I)",
        slots={"br": _s(r"\right) \varphi_{I I}+ \left.+k_{I I 6 x}",
                        (")*phi_II + +", ")*phi_II + (", " + "),
                        note="misplaced bracket and duplicated phi_II: the bracket opened before k_II1x l_II1^2 "
                             "closes after k_II5y l_II6^2 and is followed by 'phi_II +', then a second closing "
                             "bracket after k_II6y l_II7^2 has no partner. Readings: as printed (unbalanced), "
                             "with the missing '(' restored before k_II6x (then the second phi_II is right), "
                             "or with the spurious ') phi_II +' deleted")}),
    "x_II2": Printed(
        "eq. 9, x_II2 equation",
        r"m_{I I 2} \ddot{x}_{I I 2}-\left(k_{I I 1 x}+k_{I I 2 x}\right) x_{I I 1}-\left(k_{I I 1 x}+k_{I I 2 x}"
        r"\right) l_{I I 1} \varphi_{I I}+\left(k_{I I 1 x}+k_{I I 2 x}\right) x_{I I 2}= =\mu_{k}\left(v_{I I 0}-"
        r"\dot{x}_{I I 2}\right) \cdot\left[m_{I I 2} g-\left(k_{I I 3 y} y_{I I 1}-k_{I I 3} y l_{I I 3} "
        r"\varphi_{I I}\right)\right] \cdot \mathbf{1}\left(m_{I I 2} g-\left(k_{I I 3 y} y_{I I 1}-k_{I I 3 y} "
        r"l_{I I 3} \varphi_{I I}\right) .\right.",
        "m_II2*ddx_II2 - (k_II1x + k_II2x)*x_II1 - (k_II1x + k_II2x)*l_II1*phi_II + (k_II1x + k_II2x)*x_II2",
        "$mu(v_II0 - dx_II2)*(m_II2*g - (k_II3y*y_II1 - $k3*l_II3*phi_II))"
        "*One(m_II2*g - (k_II3y*y_II1 - k_II3y*l_II3*phi_II))",
        slots={"mu": _s(r"\mu_{k}", "mu_IIk", "notation", _MU_NOTE),
               "k3": _s(r"k_{I I 3} y", "k_II3y",
                        note="the subscript y slipped out of the subscript (read literally: k_II3 times y)")}),
}

# ----------------------------------------------------------------------------- eqs. (3)-(6)
#: Text after eq. (3): arguments of the kinetic friction coefficients, and the normal forces.
RELATIVE_VELOCITIES: dict[str, Printed] = {
    "I": Printed("text after eq. 3 (mu_k argument, subsystem I)",
                 r"\mu_{k}\left(v_{I 0}-\dot{x}_{I 2}\right)", "v_I0 - dx_I2"),
    "II": Printed("text after eq. 3 (mu_k argument, subsystem II)",
                  r"\mu_{k}\left(v_{I I 0}-\dot{x}_{I 2}\right)", "v_II0 - $dx",
                  slots={"dx": _s(r"\dot{x}_{I 2}", "dx_I2", "typo",
                                  "subsystem II slides on its own belt: the relative velocity is "
                                  "v_II0 - dx_II2 (as in the sentence before eq. 3 and in eq. 6)",
                                  correction="dx_II2")}),
}
NORMAL_FORCES: dict[str, Printed] = {
    "I": Printed("text after eq. 3 (N_I)",
                 r"N_{I}=m_{I 2} g-\left(k_{I 3 y} y_{I 1}-k_{I 3 y} l_{I 3} \varphi_{I}\right)",
                 "m_I2*g - (k_I3y*y_I1 - k_I3y*l_I3*phi_I)"),
    "II": Printed("text after eq. 3 (N_II)",
                  r"N_{I I}=m_{I I 2} g-\left(k_{I I 3 y} y_{I I 1}-k_{I I 3 y} l_{I I 3} \varphi_{I I}\right)",
                  "m_II2*g - (k_II3y*y_II1 - k_II3y*l_II3*phi_II)"),
}
#: Eqs. (5)-(6): the friction forces.
FRICTION_FORCES: dict[str, Printed] = {
    "I": Printed("eq. 5",
                 r"=\mu_{I k}\left(v_{I 0}-\dot{x}_{I 2}\right) \cdot\left[m_{I 2} g-\left(k_{I 3 y} y_{I 1}-k_{I 3 y} "
                 r"l_{I 3} \varphi_{I}\right)\right] \cdot 1\left(m_{I 2} g-\left(k_{I 3 y} y_{I 1}-k_{I 3 y} l_{I 3} "
                 r"\varphi_{I}\right)\right.",
                 "mu_Ik(v_I0 - dx_I2)*(m_I2*g - (k_I3y*y_I1 - k_I3y*l_I3*phi_I))"
                 "*One(m_I2*g - (k_I3y*y_I1 - k_I3y*l_I3*phi_I))"),
    "II": Printed("eq. 6",
                  r"=\mu_{I I k}\left(v_{I I 0}-\dot{x}_{I I 2}\right) \cdot\left[m_{I I 2} g-\left(k_{I I 3 y} "
                  r"y_{I I 1}-k_{I I 3 y} l_{I I 3} \varphi_{I I}\right)\right] \cdot 1\left(m_{I I 2} g-\left("
                  r"k_{I I 3 y} y_{I I 1}-k_{I I 3 y} l_{I I 3} \varphi_{I I}\right)\right.",
                  "mu_IIk(v_II0 - dx_II2)*(m_II2*g - (k_II3y*y_II1 - k_II3y*l_II3*phi_II))"
                  "*One(m_II2*g - (k_II3y*y_II1 - k_II3y*l_II3*phi_II))"),
}

# ----------------------------------------------------------------------------- eqs. (10)-(29)
# The OCR keeps the tags (10)-(13) and (26)-(29) only; the untagged lines are numbered by
# order: (14) a_I3, a_II3; (15) b_I1, b_II1; (16) b_I2; (17) b_II2; (18) f_g; (19) c_I1;
# (20) c_II1; (21) c_I2; (22) c_II2; (23) c_I3; (24) c_II3 -- not printed; (25) c_I4, c_II4.
_K_I44 = _s("k_{I 44}", "k_I4y", note="OCR: k_I4y with 'y' read as '4'")

#: Coefficient name -> printed definition (None: not printed).
COEFFICIENTS: dict[str, Printed | None] = {
    "a_I1": Printed("eq. 10",
                    r"a_{I 1}=\frac{m_{I 2}}{m_{I 1}}\left(\frac{k_{I 1 x}+k_{I 2 x}+k_{I 4 x}+k_{I 5 x}+k_{I 6 x}}"
                    r"{k_{I 1 x}+k_{I 2 x}}\right)",
                    "m_I2/m_I1*((k_I1x + k_I2x + k_I4x + k_I5x + k_I6x)/(k_I1x + k_I2x))"),
    "a_II1": Printed("eq. 11",
                     r"a_{I I 1}=\frac{m_{I 2}}{m_{I I 1}}\left(\frac{k_{I I 1 x}+k_{I I 2 x}+k_{I I 4 x}+k_{I I 5 x}+"
                     r"k_{I I 6 x}}{k_{I 1 x}+k_{I 2 x}}\right)",
                     "m_I2/m_II1*((k_II1x + k_II2x + k_II4x + k_II5x + k_II6x)/(k_I1x + k_I2x))"),
    "a_I2": Printed("eq. 12",
                    r"a_{I 2}=\frac{m_{I 2}}{m_{I 1}}\left(\frac{k_{I I x} l_{I 1}+k_{I 2 x} l_{I 1}-k_{I 4 x} l_{I 2}+"
                    r"k_{I 5 x} l_{I 5}-k_{I 6 x} l_{I 2}}{\left(k_{I 1 x}+k_{I 2 x}\right) l_{I 1}}\right)",
                    "m_I2/m_I1*(($k*l_I1 + k_I2x*l_I1 - k_I4x*l_I2 + k_I5x*l_I5 - k_I6x*l_I2)"
                    "/((k_I1x + k_I2x)*l_I1))",
                    slots={"k": _K_IIX()}),
    "a_II2": Printed("eq. 13",
                     r"a_{I I 2}=\frac{m_{I 2}}{m_{I I 1}}\left(\frac{k_{I I x} l_{I I 1}+k_{I I 2 x} l_{I I I}-k_{I 4 x} "
                     r"l_{I I 2}+k_{I I 5 x} l_{I I 5}-k_{I I 6 x} l_{I I 2}}{\left(k_{I I x}+k_{I 2 x}\right) l_{I I}}"
                     r"\right)",
                     "m_I2/m_II1*(($k1*l_II1 + k_II2x*$l1 - $k4*l_II2 + k_II5x*l_II5 - k_II6x*l_II2)"
                     "/(($kd + k_I2x)*$ld))",
                     slots={"k1": _K_IIX(),
                            "l1": _s("l_{I I I}", "l_II1", note="OCR: l_II1 with '1' read as 'I'"),
                            "k4": _s("k_{I 4 x}", "k_I4x", "error",
                                     "subsystem I's spring in subsystem II's coefficient (cleanly printed "
                                     "'I 4 x'); eq. 9's x_II1 row has k_II4x", correction="k_II4x"),
                            "kd": _K_IIX(), "ld": _L_II()}),
    "a_I3": Printed("eq. 14", r"a_{I 3}=\frac{m_{I 2}}{m_{I 1}}", "m_I2/m_I1",
                    note="printed without the factor (k_I1x + k_I2x)/(k_I1x + k_I2x) = 1"),
    "a_II3": Printed("eq. 14",
                     r"a_{I I 3}=\frac{m_{I 2}}{m_{I I 1}}\left(\frac{k_{I I 1 x}+k_{I I 2 x}}{k_{I I x}+k_{I 2 x}}\right)",
                     "m_I2/m_II1*((k_II1x + k_II2x)/($k + k_I2x))", slots={"k": _K_IIX()}),
    "b_I1": Printed("eq. 15",
                    r"b_{I 1}=\frac{m_{I 2}}{m_{I 1}}\left(\frac{k_{I 3 y}+k_{I 4 y}+k_{I 5 y}+k_{I 6 y}}"
                    r"{k_{I 1 x}+k_{I 2 x}}\right)",
                    "m_I2/m_I1*((k_I3y + k_I4y + k_I5y + k_I6y)/(k_I1x + k_I2x))"),
    "b_II1": Printed("eq. 15",
                     r"b_{I I 1}=\frac{m_{I 2}}{m_{I I 1}}\left(\frac{k_{I I 3 y}+k_{I I 4 y}+k_{I I 5 y}+k_{I I 6 y}}"
                     r"{k_{I 1 x}+k_{I 2 x}}\right)",
                     "m_I2/m_II1*((k_II3y + k_II4y + k_II5y + k_II6y)/(k_I1x + k_I2x))"),
    "b_I2": Printed("eq. 16",
                    r"b_{I 2}=\frac{m_{I 2}}{m_{I 1}}\left(\frac{k_{I 3 y} l_{I 3}+k_{I 44} l_{I 4}+k_{I 5 y} l_{I 6}-"
                    r"k_{I 6 y} l_{I 7}}{\left(k_{I 1 x}+k_{I 2 x}\right) l_{I 1}}\right)",
                    "m_I2/m_I1*((k_I3y*l_I3 + $k*l_I4 + k_I5y*l_I6 - k_I6y*l_I7)/((k_I1x + k_I2x)*l_I1))",
                    slots={"k": _K_I44}),
    "b_II2": Printed("eq. 17",
                     r"b_{I I 2}=\frac{m_{I 2}}{m_{I I 1}}\left(\frac{k_{I I 3 y} l_{I I 3}+k_{I I 4} l_{I I 4}+"
                     r"k_{I 55} l_{I I 6}-k_{I I 6 y} l_{I I 7}}{\left(k_{I 1 x}+k_{I 2 x}\right) l_{I 1}}\right)",
                     "m_I2/m_II1*((k_II3y*l_II3 + $k4*l_II4 + $k5*l_II6 - k_II6y*l_II7)/((k_I1x + k_I2x)*l_I1))",
                     slots={"k4": _s("k_{I I 4}", ("k_II4x", "k_II4y"), note="x/y suffix lost"),
                            "k5": _s("k_{I 55}", ("k_I5y", "k_II5y"),
                                     note="OCR: 'I 55' = k_II5y ('I' lost, 'y' read as '5') or k_I5y")}),
    "f_g": Printed("eq. 18", r"f_{g}=\frac{m_{I 2} g}{\left(k_{I 1 x}+k_{I 2 x}\right) l_{I 1}}",
                   "m_I2*g/((k_I1x + k_I2x)*l_I1)"),
    "c_I1": Printed("eq. 19",
                    r"c_{I 1}=\frac{m_{I 2} l_{I 1}\left(k_{I I x} l_{I I}+k_{I 2 x} l_{I 1}-k_{I 4 x} l_{I 2}+k_{I 5 x} "
                    r"l_{I 5}-k_{I 6 x} l_{I 2}\right)}{\left(k_{I 1 x}+k_{I 2 x}\right) I_{I}}",
                    "m_I2*l_I1*($k*$l + k_I2x*l_I1 - k_I4x*l_I2 + k_I5x*l_I5 - k_I6x*l_I2)/((k_I1x + k_I2x)*I_I)",
                    slots={"k": _K_IIX(), "l": _L_II()}),
    "c_II1": Printed("eq. 20",
                     r"c_{I I 1}=\frac{m_{I 2} l_{I I}\left(k_{I I 1} l_{I I 1}+k_{I I 2 x} l_{I I 1}-k_{I I 4} l_{I I 2}+"
                     r"k_{I I 5 x} l_{I I 5}-k_{I I 6 x} l_{I I 2}\right)}{\left(k_{I I x}+k_{I 2 x}\right) I_{I I}}",
                     "m_I2*$l*($k1*l_II1 + k_II2x*l_II1 - $k4*l_II2 + k_II5x*l_II5 - k_II6x*l_II2)/(($kd + k_I2x)*I_II)",
                     slots={"l": _L_II(), "k1": _s("k_{I I 1}", "k_II1x", note="x suffix lost"),
                            "k4": _s("k_{I I 4}", ("k_II4x", "k_II4y"), note="x/y suffix lost"),
                            "kd": _K_IIX()}),
    "c_I2": Printed("eq. 21",
                    r"c_{I 2}=\frac{m_{I 2} l_{I I}\left(k_{I 3 y} l_{13}+k_{I 4 y} l_{I 4}+k_{I 5 y} l_{I 6}-k_{I 6 y} "
                    r"l_{I 7}\right)}{\left(k_{I 1 x}+k_{I 2 x}\right) I_{I}}",
                    "m_I2*$l*(k_I3y*$l3 + k_I4y*l_I4 + k_I5y*l_I6 - k_I6y*l_I7)/((k_I1x + k_I2x)*I_I)",
                    slots={"l": _L_II(), "l3": _s("l_{13}", "l_I3", note="OCR: 'I' read as '1'")}),
    "c_II2": Printed("eq. 22",
                     r"c_{I I 2}=\frac{m_{I 2} l_{I 1}\left(k_{I I 3} l_{I I 3}+k_{I I 4 y} l_{I 4}+k_{I I 5} l_{I I 6}-"
                     r"k_{I 6 y} l_{I I 7}\right)}{\left(k_{I I x}+k_{I 2 x}\right) I_{I I}}",
                     "m_I2*l_I1*($k3*l_II3 + k_II4y*$l4 + $k5*l_II6 - $k6*l_II7)/(($kd + k_I2x)*I_II)",
                     slots={"k3": _s("k_{I I 3}", "k_II3y", note="y suffix lost"),
                            "l4": _s("l_{I 4}", "l_I4", "error",
                                     "subsystem I's length in subsystem II's coefficient", correction="l_II4"),
                            "k5": _s("k_{I I 5}", ("k_II5x", "k_II5y"), note="x/y suffix lost"),
                            "k6": _s("k_{I 6 y}", "k_I6y", "error",
                                     "subsystem I's spring in subsystem II's coefficient", correction="k_II6y"),
                            "kd": _K_IIX()}),
    "c_I3": Printed("eq. 23",
                    r"c_{13}=\frac{m_{I 2}\left(k_{I I x} l_{I 1}^{2}+k_{I 2 x} l_{I 1}^{2}+k_{I 3 y} l_{I 3}^{2}+"
                    r"k_{I 4} l_{I I}^{2}+k_{I 4 y} l_{I I}^{2}+k_{I 5 x} l_{I S}^{2}+k_{I 5 y} l_{I 6}^{2}+k_{I 6 x} "
                    r"l_{I 2}^{2}+k_{I 66} l_{I 7}^{2}\right)}{\left(k_{I x}+k_{I 2 x}\right) I_{I}}",
                    "m_I2*($k1*l_I1**2 + k_I2x*l_I1**2 + k_I3y*l_I3**2 + $k4*$la**2 + k_I4y*$lb**2"
                    " + k_I5x*$l5**2 + k_I5y*l_I6**2 + k_I6x*l_I2**2 + $k6*l_I7**2)/(($kd + k_I2x)*I_I)",
                    slots={"k1": _K_IIX(),
                           "k4": _s("k_{I 4}", ("k_I4x", "k_I4y"), note="x/y suffix lost"),
                           "la": _s("l_{I I}", ("l_I1", "l_II1"), "typo",
                                    "the arm of k_I4x is l_I2 (eq. 8, eq. 9 phi_I row); neither reading of the "
                                    "OCR'd 'I I' (l_I1, l_II1) is it -- possibly an OCR of 'I 2'",
                                    correction="l_I2"),
                           "lb": _s("l_{I I}", ("l_I1", "l_II1"), "typo",
                                    "the arm of k_I4y is l_I4 (eq. 8, eq. 9 phi_I row); neither reading of the "
                                    "OCR'd 'I I' (l_I1, l_II1) is it -- possibly an OCR of 'I 4'",
                                    correction="l_I4"),
                           "l5": _s("l_{I S}", "l_I5", note="OCR: '5' read as 'S'"),
                           "k6": _s("k_{I 66}", "k_I6y", note="OCR: 'y' read as '6'"),
                           "kd": _s("k_{I x}", "k_I1x", note="'1' lost")},
                    note="the label itself is OCR'd 'c_{13}'"),
    "c_II3": None,
    "c_I4": Printed("eq. 25", r"c_{I 4}=\frac{m_{I 2} l_{I I}^{2}}{I_{I}}", "m_I2*$l**2/I_I",
                    slots={"l": _L_II()},
                    note="printed without the factor (k_I1x + k_I2x)/(k_I1x + k_I2x) = 1"),
    "c_II4": Printed("eq. 25",
                     r"c_{I I 4}=\frac{m_{I 2} l_{I I} l_{I I 1}\left(k_{I I x}+k_{I I 2 x}\right)}{\left(k_{I I x}+"
                     r"k_{I 2 x}\right) I_{I I}}",
                     "m_I2*$l*l_II1*($kn + k_II2x)/(($kd + k_I2x)*I_II)",
                     slots={"l": _L_II(), "kn": _K_IIX(), "kd": _K_IIX()},
                     note="the same OCR token k_{I I x} occurs in numerator and denominator with different "
                          "meanings"),
    "d_II1": Printed("eq. 26",
                     r"d_{I I 1}=\frac{m_{I 2}\left(k_{I I 1 x}+k_{I I 2 x}\right)}{m_{I I 2}\left(k_{I 1 x}+k_{I 2 x}"
                     r"\right)}",
                     "m_I2*(k_II1x + k_II2x)/(m_II2*(k_I1x + k_I2x))"),
    "d_II2": Printed("eq. 26",
                     r"d_{I I 2}=\frac{m_{I 2} l_{I I 1}\left(k_{I I 1 x}+k_{I I 2 x}\right)}{m_{I I 2} l_{I 1}\left("
                     r"k_{I 1 x}+k_{I 2 x}\right)}",
                     "m_I2*l_II1*(k_II1x + k_II2x)/(m_II2*l_I1*(k_I1x + k_I2x))"),
    "k_I": Printed("eq. 27", r"k_{I}=\frac{m_{I 2} k_{s}}{\left(k_{I 1 x}+k_{I 2 x}\right) I_{I}}",
                   "m_I2*k_s/((k_I1x + k_I2x)*I_I)"),
    "k_II": Printed("eq. 27", r"k_{I I}=\frac{m_{I 2} k_{s}}{\left(k_{I 1 x}+k_{I 2 x}\right) I_{I I}}",
                    "m_I2*k_s/((k_I1x + k_I2x)*I_II)"),
    "e_I1": Printed("eq. 28", r"e_{I 1}=\frac{k_{I 3 y}}{\left(k_{I 1 x}+k_{I 2 x}\right)}",
                    "k_I3y/(k_I1x + k_I2x)"),
    "e_II1": Printed("eq. 28", r"e_{I I 1}=\frac{m_{I 2} k_{I I 3 y}}{m_{I I 2}\left(k_{I 1 x}+k_{I 2 x}\right)}",
                     "m_I2*k_II3y/(m_II2*(k_I1x + k_I2x))"),
    "e_I2": Printed("eq. 29", r"e_{I 2}=\frac{l_{I 3}}{l_{I 1}} \frac{k_{I 3 y}}{\left(k_{I 1 x}+k_{I 2 x}\right)}",
                    "l_I3/l_I1*k_I3y/(k_I1x + k_I2x)"),
    "e_II2": Printed("eq. 29",
                     r"e_{I I 2}=\frac{l_{I I 3}}{l_{I 1}} \frac{m_{I 2} k_{I I 3 y}}{m_{I I 2}\left(k_{I 1 x}+"
                     r"k_{I 2 x}\right)}",
                     "l_II3/l_I1*m_I2*k_II3y/(m_II2*(k_I1x + k_I2x))"),
}
#: Where a missing coefficient would have been printed, and why we say it is missing.
MISSING_COEFFICIENTS = {
    "c_II3": ("eq. 24", "eq. 34 uses c_II3 (phi_II equation) but no formula for it is printed: the tags jump "
                        "from c_I3 to c_I4, c_II4, and (24) is the only number missing between (10) and (29)"),
}

# ----------------------------------------------------------------------------- eqs. (30)-(33)
#: Eqs. (30)-(31) define V_j0 implicitly: mu_jk(l_I1/sqrt(m_I2/(k_I1x+k_I2x)) V_j0 - ...) = f_jk(V_j0 - ...).
BELT_SPEEDS: dict[str, Printed] = {
    "V_I0": Printed("eq. 30",
                    r"\mu_{I k}\left(\frac{l_{I 1}}{\sqrt{m_{I 2} /\left(k_{I 1 x}+k_{I 2 x}\right)}} V_{I 0}-"
                    r"\frac{l_{I 1}}{\sqrt{m_{I 2} /\left(k_{I 1 x}+k_{I 2 x}\right)}} \dot{X}_{I 2}\right)"
                    r"=f_{I k}\left(V_{I 0}-\dot{X}_{I 2}\right)",
                    "v_I0/(l_I1/sqrt(m_I2/(k_I1x + k_I2x)))",
                    note="solved for V_I0 from the argument: v_I0 = l_I1/sqrt(m_I2/(k_I1x+k_I2x)) V_I0"),
    "V_II0": Printed("eq. 31",
                     r"\mu_{I I k}\left(\frac{l_{I 1}}{\sqrt{m_{I 2} /\left(k_{I 1 x}+k_{I 2 x}\right)}} V_{I I 0}-"
                     r"\frac{l_{I 1}}{\sqrt{m_{I 2} /\left(k_{I 1 x}+k_{I 2 x}\right)}} \dot{X}_{I I 2}\right)="
                     r"f_{I I k}\left(V_{I I 0}-\dot{X}_{I I 2}\right)",
                     "v_II0/(l_I1/sqrt(m_I2/(k_I1x + k_I2x)))",
                     note="solved for V_II0 from the argument"),
}
#: Eqs. (32)-(33): the dimensionless normal forces inside 1(.).
DIMENSIONLESS_NORMAL_FORCES: dict[str, Printed] = {
    "I": Printed("eq. 32", r"\boldsymbol{1}\left(f_{g}-\left(e_{I 1} Y_{I 1}-e_{I 2} \varphi_{I}\right)\right)",
                 "f_g - (e_I1*Y_I1 - e_I2*phi_I)"),
    "II": Printed("eq. 33", r"\boldsymbol{1}\left(f_{g}-\left(e_{I I 1} Y_{I I 1}-e_{I I 2} \varphi_{I I}\right)\right)",
                  "f_g - (e_II1*Y_II1 - e_II2*phi_II)"),
}

# ----------------------------------------------------------------------------- eq. (34)
_N34_I = "(f_g - (e_I1*Y_I1 - e_I2*phi_I))"
_N34_II = "(f_g - (e_II1*Y_II1 - e_II2*phi_II))"
_DD_XI1 = _s(r"\ddot{X}_{I I}", ("ddX_I1", "ddX_II1"),
             note="first line: 'X_{I I}' = X_I1 ('1' read as 'I') or X_II1")

#: Eq. (34), by state, lhs = rhs as printed.
EQ34: dict[str, Printed] = {
    "X_I1": Printed("eq. 34, X_I1 equation",
                    r"\ddot{X}_{I I}+a_{I 1} X_{I 1}+a_{I 2} \varphi_{I}-a_{I 3} X_{I 2}=0",
                    "$dd + a_I1*X_I1 + a_I2*phi_I - a_I3*X_I2", slots={"dd": _DD_XI1}),
    "Y_I1": Printed("eq. 34, Y_I1 equation", r"\ddot{Y}_{I 1}+b_{I 1} Y_{I 1}-b_{I 2} \varphi_{I}+f_{g}=0",
                    "ddY_I1 + b_I1*Y_I1 - b_I2*phi_I + f_g"),
    "phi_I": Printed("eq. 34, phi_I equation",
                     r"\ddot{\varphi}_{I}+c_{I 1} X_{I 1}-c_{I 2} Y_{I 1}+c_{I 3} \varphi_{I}-c_{I 4} X_{I 2}+k_{I}"
                     r"\left(\varphi_{I}-\varphi_{I I}\right)=0",
                     "ddphi_I + c_I1*X_I1 - c_I2*Y_I1 + c_I3*phi_I - c_I4*X_I2 + k_I*(phi_I - phi_II)"),
    "X_I2": Printed("eq. 34, X_I2 equation",
                    r"\ddot{X}_{I 2}-X_{I 1}-\varphi_{I}+X_{I 2}=f_{I k}\left(V_{I 0}-\dot{X}_{I 2}\right) \cdot\left["
                    r"f_{g}-\left(e_{I 1} Y_{I 1}-e_{I 2} \varphi_{I}\right)\right] \cdot \mathbf{1}\left(f_{g}-\left("
                    r"e_{I 1} Y_{I 1}-e_{I 2} \varphi_{I}\right)\right)",
                    "ddX_I2 - X_I1 - phi_I + X_I2", f"f_Ik(V_I0 - dX_I2)*{_N34_I}*One{_N34_I}"),
    "X_II1": Printed("eq. 34, X_II1 equation",
                     r"\ddot{X}_{I I 1}+a_{I I 1} X_{I I 1}+a_{I I 2} \varphi_{I I}-a_{I I 3} X_{I I 2}=0",
                     "ddX_II1 + a_II1*X_II1 + a_II2*phi_II - a_II3*X_II2"),
    "Y_II1": Printed("eq. 34, Y_II1 equation",
                     r"\ddot{Y}_{I I 1}+b_{I I 1} Y_{I I 1}-b_{I I 2} \varphi_{I I}+f_{g}=0",
                     "ddY_II1 + b_II1*Y_II1 - b_II2*phi_II + f_g"),
    "phi_II": Printed("eq. 34, phi_II equation",
                      r"\ddot{\varphi}_{I I}+c_{I I 1} X_{I I 1}-c_{I I 2} Y_{I I 1}+c_{I I 3} \varphi_{I I}-c_{I I 4} "
                      r"X_{I I 2}+k_{I I}\left(\varphi_{I I}-\varphi_{I}\right)=0",
                      "ddphi_II + c_II1*X_II1 - c_II2*Y_II1 + c_II3*phi_II - c_II4*X_II2 + k_II*(phi_II - phi_I)"),
    "X_II2": Printed("eq. 34, X_II2 equation",
                     r"\ddot{X}_{I I 2}-d_{I I 1} X_{I I 1}-d_{I I 2} \varphi_{I I}+d_{I I 1} X_{I I 2}= =f_{I I k}"
                     r"\left(V_{I I 0}-\dot{X}_{I I 2}\right) \cdot\left[f_{g}-\left(e_{I I 1} Y_{I I 1}-e_{I I 2} "
                     r"\varphi_{I I}\right)\right] \cdot \boldsymbol{l}\left(f_{g}-\left(e_{I I 1} Y_{I I 1}-e_{I I 2} "
                     r"\varphi_{I I}\right)\right)",
                     "ddX_II2 - d_II1*X_II1 - d_II2*phi_II + d_II1*X_II2", f"f_IIk(V_II0 - dX_II2)*{_N34_II}*One{_N34_II}",
                     note="the indicator '1' is OCR'd as a bold 'l'"),
}

# ----------------------------------------------------------------------------- eq. (39)
_N39_I = "(f_g - (e_1*Y_I1 - e_2*phi_I))"
_N39_II = "(f_g - (e_1*Y_II1 - e_2*phi_II))"
_INDICATOR_39 = ("eqs. 37-38 say the computations use the smoothed f_In(n) = tanh^3(n/eps) 1(n) in place of "
                 "1(n); eq. 39, 'the equations of motion we consider in our numerical simulation', prints the "
                 "exact indicator 1(.)")

#: Eq. (39) (identical subsystems, section-4 symbols a_1 ... e_2, k, V_0), lhs = rhs as printed.
EQ39: dict[str, Printed] = {
    "X_I1": Printed("eq. 39, X_I1 equation", r"\ddot{X}_{I I}+a_{1} X_{I 1}+a_{2} \varphi_{I}-a_{3} X_{I 2}=0",
                    "$dd + a_1*X_I1 + a_2*phi_I - a_3*X_I2", slots={"dd": _DD_XI1}),
    "Y_I1": Printed("eq. 39, Y_I1 equation", r"\ddot{Y}_{I 1}+b_{1} Y_{I 1}-b_{2} \varphi_{I}+f_{g}=0",
                    "ddY_I1 + b_1*Y_I1 - b_2*phi_I + f_g"),
    "phi_I": Printed("eq. 39, phi_I equation",
                     r"\ddot{\varphi}_{I}+c_{1} X_{I 1}-c_{2} Y_{I 1}+c_{3} \varphi_{I}-c_{4} X_{I 2}+k\left(\varphi_{I}-"
                     r"\varphi_{I I}\right)=0",
                     "ddphi_I + c_1*X_I1 - c_2*Y_I1 + c_3*phi_I - c_4*X_I2 + k*(phi_I - phi_II)"),
    "X_I2": Printed("eq. 39, X_I2 equation",
                    r"\ddot{X}_{I 2}-X_{I 1}-\varphi_{I}+X_{I 2}=f_{I k}\left(V_{0}-\dot{X}_{I 2}\right) \cdot\left["
                    r"f_{g}-\left(e_{1} Y_{I 1}-e_{2} \varphi_{I}\right)\right] \cdot \boldsymbol{l}\left(f_{g}-\left("
                    r"e_{1} Y_{I 1}-e_{2} \varphi_{I}\right)\right)",
                    "ddX_I2 - X_I1 - phi_I + X_I2", f"f_Ik(V_0 - dX_I2)*{_N39_I}*$one{_N39_I}",
                    slots={"one": _s(r"\boldsymbol{l}", "One", "error", _INDICATOR_39, correction="f_In")}),
    "X_II1": Printed("eq. 39, X_II1 equation",
                     r"\ddot{X}_{I I 1}+a_{1} X_{I I 1}+a_{2} \varphi_{I I}-a_{3} X_{I I 2}=0",
                     "ddX_II1 + a_1*X_II1 + a_2*phi_II - a_3*X_II2"),
    "Y_II1": Printed("eq. 39, Y_II1 equation", r"\ddot{Y}_{I I 1}+b_{1} Y_{I I}-b_{2} \varphi_{I I}+f_{g}=0",
                     "ddY_II1 + b_1*$y - b_2*phi_II + f_g",
                     slots={"y": _s("Y_{I I}", ("Y_II1", "Y_I1"),
                                    note="'b_1 Y_{I I}': Y_II1 (a dropped '1') or Y_I1 ('1' read as 'I')")}),
    "phi_II": Printed("eq. 39, phi_II equation",
                      r"\ddot{\varphi}_{I I}+c_{1} X_{I I 1}-c_{2} Y_{I I 1}+c_{3} \varphi_{I I}-c_{4} X_{I I 2}+k\left("
                      r"\varphi_{I I}-\varphi_{I}\right)=0",
                      "ddphi_II + c_1*X_II1 - c_2*Y_II1 + c_3*phi_II - c_4*X_II2 + k*(phi_II - phi_I)"),
    "X_II2": Printed("eq. 39, X_II2 equation",
                     r"\ddot{X}_{I I 2}-X_{I I 1}-\varphi_{I I}+X_{I I 2}=f_{I I k}\left(V_{0}-\dot{X}_{I I 2}\right) "
                     r"\cdot\left[f_{g}-\left(e_{1} Y_{I I 1}-e_{2} \varphi_{I I}\right)\right] \cdot \boldsymbol{l}"
                     r"\left(f_{g}-\left(e_{1} Y_{I I 1}-e_{2} \varphi_{I I}\right)\right)",
                     "ddX_II2 - X_II1 - phi_II + X_II2", f"f_IIk(V_0 - dX_II2)*{_N39_II}*$one{_N39_II}",
                     slots={"one": _s(r"\boldsymbol{l}", "One", "error", _INDICATOR_39, correction="f_IIn")}),
}

# ----------------------------------------------------------------------------- text and figures
#: Section 2: "lengths l_Ii, l_IIi (i = 1, 2, ..., 6)" and the spring index lists.
TEXT_LENGTHS = ("section 2, text before eq. 1 (lengths)",
                r"lengths $l_{I i}, \quad l_{I I i} \quad(i=1,2, \ldots, 6)$", 6)
TEXT_SPRINGS = ("section 2, text before eq. 1 (springs)",
                r"stiffness coefficients $k_{I I x}, k_{I I i x}, k_{I j y}, k_{I J j y}$ ( $i=1,2,4,5,6 ; j=3,4,5,6$ )",
                {"x": (1, 2, 4, 5, 6), "y": (3, 4, 5, 6)})
#: Text before eq. 9: "Computing the partial derivatives d/dt(dT/dq'), dT/dq, dV/dq' ...".
TEXT_EQ9_INTRO = ("section 2, text before eq. 9",
                  r"\frac{d}{d t}\left(\frac{\partial T}{\partial \dot{\boldsymbol{q}}}\right), "
                  r"\frac{\partial T}{\partial \boldsymbol{q}}, \frac{\partial V}{\partial \dot{\boldsymbol{q}}}",
                  "dV/d(dq/dt)", "dV/dq")
#: Eq. (4) names the indicator with a bold I ('\boldsymbol{I}'), eqs. 5, 9, 34, 39 with a '1'.
TEXT_INDICATOR = ("eq. 4 (and eqs. 32-33 left-hand sides)",
                  r"\boldsymbol{I}\left(N_{I}\right)=\left\{\begin{array}{lll} 1 & \text { for } \quad N_{I}>0",
                  r"1\left(m_{I 2} g-\ldots\right)  (eqs. 5, 6, 9, 34, 39)")
#: Unclosed 1( ... brackets.
UNCLOSED_INDICATOR_BRACKETS = ("eqs. 5, 6, 9 (x_I2, x_II2 rows), 32, 33",
                               r"1\left(m_{I 2} g-\left(k_{I 3 y} y_{I 1}-k_{I 3 y} l_{I 3} \varphi_{I}\right)\right.")

#: Section 5 figures: number -> (caption V0, what it shows).
FIGURES: dict[int, tuple[float, str]] = {
    2: (0.002, "Phase trajectories of the system for $V_{0}=0.002$"),
    3: (0.002, "Poincaré map of the system for $V_{0}=0.002$"),
    4: (0.002, "Power spectral of the system for $V_{0}=0.002$"),
    5: (0.05, "Phase trajectories of the system for $V_{0}=0.05$"),
    6: (0.002, "Poincaré map of the system for $V_{0}=0.002$"),
    7: (0.05, "Power spectral of the system for $V_{0}=0.05$"),
}
#: Section 5 text: which figures show which case.
FIGURE_GROUPS: dict[float, tuple[int, ...]] = {
    0.002: (2, 3, 4),  # "Fig. 2 shows ... V_0 = 0.002 ... Poincaré maps (Fig. 3) ... (Fig. 4)"
    0.05: (5, 6, 7),   # "If we increase V_0 ... presented in the Fig. 5, Fig. 6 and Fig. 7 ... 0.05"
}
#: Section 4 parameters the paper uses but never gives a value for.
UNPRINTED_VALUES = {
    "k": ("section 4 / eq. 39", "eq. 39 uses the coupling k (= k_I = k_II) but section 4 lists no value for it; "
                                "Figs. 2-7 cannot be reproduced without it"),
}

# ----------------------------------------------------------------------------- eqs. (35)-(38)
#: Eqs. (35)-(36): regularised Stribeck friction, in the argument v = V_0 - dX_j2.
FRICTION_LAW = Printed(
    "eqs. 35-36",
    r"f_{I k}\left(V_{0}-\dot{X}_{I 2}\right)=\mu_{0} \tanh \left(\frac{V_{0}-\dot{X}_{I 2}}{\varepsilon}\right)-"
    r"\alpha\left(V_{0}-\dot{X}_{I 2}\right)+\beta\left(V_{0}-\dot{X}_{I 2}\right)^{3}",
    "mu0*tanh(v/eps) - alpha*v + beta*v**3")
#: Eqs. (37)-(38): smoothed contact indicator, in the argument n = f_g - (e_1 Y_j1 - e_2 phi_j).
CONTACT_LAW = Printed(
    "eqs. 37-38",
    r"f_{I n}\left(f_{g}-\left(e_{1} Y_{I 1}-e_{2} \varphi_{I}\right)\right)=\tanh ^{3}\left(\frac{f_{g}-\left("
    r"e_{1} Y_{I 1}-e_{2} \varphi_{I}\right)}{\varepsilon}\right) \cdot 1\left(f_{g}-\left(e_{1} Y_{I 1}-e_{2} "
    r"\varphi_{I}\right)\right)",
    "tanh(n/eps)**3*One(n)")

# ----------------------------------------------------------------------------- claims
#: What the abstract and conclusions claim to show vs what section 5 shows (CASES).
CLAIMS = {
    "abstract": ("abstract", "The presented results show periodic, quasi-periodic, chaotic and hyperchaotic orbits. "
                             "Moreover, synchronization effects between the coupled systems are also detected",
                 ("periodic", "quasi-periodic", "chaotic", "hyperchaotic", "synchronization")),
    "conclusions": ("section 6", "the analyzed system possesses periodic, quasi-periodic or chaotic orbits, as well "
                                 "as fixed points. Moreover, the mentioned results show that synchronization "
                                 "effects between the coupled systems are possible",
                    ("periodic", "quasi-periodic", "chaotic", "fixed points", "synchronization")),
}
