"""Derived vs printed: findings, numeric consistency of section 4, a physical parameter set.

``verify()`` returns one JSON-serialisable report:

``coefficients``
    one entry per derived coefficient (eqs. 10-29): derived and printed formula and a verdict
    ``ok`` (the printed formula, read as printed, is the derived one), ``ambiguous`` (an OCR'd
    token has several readings and at least one combination gives the derived formula -- the
    ``readings`` field says which the derivation supports), ``wrong`` (no reading of the
    printed text gives the derived formula; ``readings`` gives the correction that does) or
    ``missing`` (not printed).  See :mod:`.coefficients`.
``findings``
    every discrepancy between what the paper prints and the derivation, with ``kind`` (typo,
    error, missing, notation) and ``changes_math``: True when no reading of the printed text
    gives the derived mathematics (a reader using it as printed gets different equations or
    values); False when a reading of it does (OCR ambiguity, notation) or nothing is printed.
``items``
    every printed expression that was compared (eqs. 5-9, 30-34, 39, text after eq. 3) and
    its status.  See :mod:`.items` (equations) and :mod:`.text` (prose, captions).
``consistency``
    identities and inequalities the coefficient definitions imply, checked on the section-4
    numbers with a tolerance propagated from half a unit in the last printed digit.
    See :mod:`.consistency`.
``physical_parameters``
    positive SI parameters (g = 9.81) reproducing every section-4 value to its printed digits.
    See :mod:`.physical`.
"""
from __future__ import annotations

import copy
import sys
from functools import lru_cache

from ..codegen import DEFAULT_COUPLING
from .coefficients import check_coefficients
from .consistency import check_consistency
from .context import context
from .items import check_items
from .physical import physical_parameters
from .report import summary, text_report, to_json
from .text import text_findings

#: The coupling k = k_I = k_II is not printed (paper.UNPRINTED_VALUES); k_s is chosen to give
#: the project's default coupling.
DEFAULT_K = DEFAULT_COUPLING

__all__ = ["DEFAULT_K", "cli", "verify"]


def verify(k: float = DEFAULT_K) -> dict:
    """Compare everything the paper prints with the derivation; return the JSON report.

    Parameters
    ----------
    k : float
        The dimensionless coupling k = k_I = k_II (not printed) the physical set is chosen for.

    Returns
    -------
    dict
        ``paper``, ``summary``, ``coefficients``, ``findings``, ``items``, ``consistency``,
        ``physical_parameters`` and ``facts`` (see the module docstring); a fresh copy.
    """
    return copy.deepcopy(_verify(float(k)))


@lru_cache(maxsize=4)
def _verify(k: float) -> dict:
    model, eom, system = context()
    items, item_findings, facts = check_items(model, eom, system)
    coefficients, coef_findings = check_coefficients(system)
    findings = item_findings + coef_findings + text_findings(model)
    consistency = check_consistency(system)
    physical = physical_parameters(system, k)
    return {
        "paper": "Dynamics of two coupled 4-DOF mechanical linear sliding systems with dry friction",
        "summary": summary(items, coefficients, findings, consistency, physical),
        "coefficients": coefficients,
        "findings": findings,
        "items": items,
        "consistency": consistency,
        "physical_parameters": physical,
        "facts": facts,
    }


def cli(as_json: bool = False) -> int:
    """Print the report (readable, or one JSON object); 0 whenever it ran, whatever it found, 2 if
    it could not run."""
    try:
        report = verify()
    except Exception as exc:  # could not run
        print(f"stickslip verify: could not run: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    sys.stdout.write(to_json(report) if as_json else text_report(report) + "\n")
    return 0
