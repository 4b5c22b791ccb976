"""The schema of a generated folder's ``manifest.json``, checked before any field is used.

A manifest is data from a file: it names states, parameters and files, never native symbols.
The C symbols the runtime calls are fixed here (:data:`PREFIX`, :data:`SIZE_SYMBOLS`); a
manifest that names others is refused.  Each error is a FileFormatError naming the field.
"""
from __future__ import annotations

import math
import numbers
import re
from pathlib import PurePosixPath

from .errors import FileFormatError

MODEL_FORMAT = "stickslip-model-1"
#: Prefix of every exported C symbol (part of the generator, not of the manifest).
PREFIX = "stickslip_"
#: The compiled sizes checked against the manifest: manifest key -> C function.
SIZE_SYMBOLS = {"n_states": f"{PREFIX}n_states", "n_parameters": f"{PREFIX}n_parameters",
                "lanes": f"{PREFIX}n_lanes"}
#: The C API's other fixed names (for a reader of the manifest; the runtime never looks them up).
DENSE_SYMBOLS = {"jacobian": f"{PREFIX}jacobian_dense", "equilibrium_jacobian": f"{PREFIX}equilibrium_jacobian_dense"}
DEFAULTS_SYMBOL = f"{PREFIX}parameter_defaults"
#: Functions every generated folder has.
REQUIRED_FUNCTIONS = ("rhs", "jacobian", "rk4_step", "tangent_step", "equilibrium_residual",
                      "equilibrium_jacobian")
#: a state component beyond +-box is "unbounded", unless the model states its own scale ("box")
DEFAULT_BOX = 1e3
MAX_NAMES = 100_000
MAX_TEXT = 100_000
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,199}\Z")
_SHA256 = re.compile(r"[0-9a-f]{64}\Z")


def _fail(field: str, value, allowed: str):
    raise FileFormatError(f"manifest.json: {field} = {value!r:.100} is invalid; allowed: {allowed}")


def _int(field: str, v, low: int, high: int) -> int:
    if not isinstance(v, int) or isinstance(v, bool) or not low <= v <= high:
        _fail(field, v, f"an integer in [{low}, {high}]")
    return v


def _text(field: str, v) -> str:
    if not isinstance(v, str) or len(v) > MAX_TEXT:
        _fail(field, v, f"a string of at most {MAX_TEXT} characters")
    return v


def _names(field: str, v, allow_empty: bool = False) -> list[str]:
    """A list of distinct identifiers."""
    if not isinstance(v, list) or not (allow_empty or v) or len(v) > MAX_NAMES:
        _fail(field, v, f"a {'' if allow_empty else 'non-empty '}list of at most {MAX_NAMES} names")
    bad = [n for n in v if not (isinstance(n, str) and _IDENT.match(n))]
    if bad:
        _fail(f"{field} entry", bad[0], "identifiers (letters, digits, _; not starting with a digit)")
    if len(set(v)) != len(v):
        _fail(field, sorted({n for n in v if v.count(n) > 1}), "distinct names")
    return v


def _subset(field: str, v, allowed: list[str]) -> list[str]:
    _names(field, v, allow_empty=True)
    unknown = [n for n in v if n not in allowed]
    if unknown:
        _fail(field, unknown, f"names from {allowed}")
    return v


def _mapping(field: str, v) -> dict:
    if not isinstance(v, dict):
        _fail(field, v, "a JSON object")
    return v


def _relative(field: str, v) -> str:
    """A relative path inside the folder (no ``..``, not absolute)."""
    path = PurePosixPath(v) if isinstance(v, str) else None
    if path is None or not v or path.is_absolute() or ".." in path.parts or "\\" in v or "\0" in v:
        _fail(field, v, "a relative path inside the model folder (no '..', not absolute)")
    return v


def _defaults(m: dict) -> None:
    d = _mapping("defaults", m.get("defaults"))
    if set(d) != set(m["parameters"]):
        _fail("defaults", sorted(set(d) ^ set(m["parameters"])), "one default for each parameter, no other")
    for name, x in d.items():
        if not (isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)):
            _fail(f"defaults.{name}", x, "a finite number")


def _box(v) -> None:
    if not (isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
        _fail("box", v, "a finite number > 0 (a state component beyond it is unbounded)")


def _files(m: dict) -> None:
    files = _mapping("files", m.get("files"))
    if not files:
        _fail("files", files, "the sha256 of every generated file")
    for rel, digest in files.items():
        _relative("files key", rel)
        if not (isinstance(digest, str) and _SHA256.match(digest)):
            _fail(f"files.{rel}", digest, "a sha256 (64 lower-case hex digits)")
    source = _relative("c.source", m["c"].get("source"))
    if source not in files:
        _fail("c.source", source, f"one of the listed files {sorted(files)}")
    if m.get("source_hash") != files[source]:
        _fail("source_hash", m.get("source_hash"), f"the sha256 of {source} listed in files ({files[source]})")


def _c_entry(m: dict) -> None:
    c = _mapping("c", m.get("c"))
    if c.get("prefix") != PREFIX:
        _fail("c.prefix", c.get("prefix"), repr(PREFIX))
    if c.get("sizes", SIZE_SYMBOLS) != SIZE_SYMBOLS:
        _fail("c.sizes", c.get("sizes"), f"{SIZE_SYMBOLS} (the generator's names)")
    if c.get("dense", DENSE_SYMBOLS) != DENSE_SYMBOLS:
        _fail("c.dense", c.get("dense"), f"{DENSE_SYMBOLS} (the generator's names)")
    if c.get("defaults", DEFAULTS_SYMBOL) != DEFAULTS_SYMBOL:
        _fail("c.defaults", c.get("defaults"), repr(DEFAULTS_SYMBOL))
    _int("c.lanes", c.get("lanes", 0), 0, 64)
    _relative("c.header", c.get("header", "c/header.h"))


def _groups(m: dict) -> None:
    groups = m.get("groups")
    if groups is None:
        return
    if not isinstance(groups, list):
        _fail("groups", groups, "null or a list of lists of state names")
    for g in groups:
        if not isinstance(g, list) or len(g) < 2:
            _fail("groups entry", g, "a list of two or more state names")
        _subset("groups entry", g, m["states"])


def _nonsmooth(m: dict) -> None:
    info = m.get("nonsmooth")
    if info is None:
        return
    _mapping("nonsmooth", info)
    contacts = info.get("contacts")
    if not isinstance(contacts, list) or len(contacts) > len(m["states"]):
        _fail("nonsmooth.contacts", contacts, "a list of at most one contact per state")
    for c in contacts:
        _mapping("nonsmooth.contacts entry", c)
        _text("nonsmooth label", c.get("label"))
        _int("nonsmooth held_state", c.get("held_state"), m["n_positions"], len(m["states"]) - 1)
        gain = c.get("velocity_gain")
        if not (isinstance(gain, numbers.Real) and not isinstance(gain, bool) and math.isfinite(gain)):
            _fail("nonsmooth velocity_gain", gain, "a finite number")
    if info.get("n_positions") != m["n_positions"]:
        _fail("nonsmooth.n_positions", info.get("n_positions"), f"n_positions ({m['n_positions']})")


def validate(m) -> dict:
    """``m`` (a parsed manifest.json) if it follows the schema, else FileFormatError naming the field."""
    _mapping("manifest", m)
    if m.get("format") != MODEL_FORMAT:
        _fail("format", m.get("format"), f"{MODEL_FORMAT!r} (generated by an older stickslip or not at all: "
                                         f"re-derive the folder)")
    _text("description", m.get("description", ""))
    n = len(_names("states", m.get("states")))
    _names("parameters", m.get("parameters"))
    _int("n_positions", m.setdefault("n_positions", 0), 0, n)
    if m["n_positions"] and 2 * m["n_positions"] != n:
        _fail("n_positions", m["n_positions"], f"0 or half the {n} states (positions, then velocities)")
    _defaults(m)
    _subset("positive", m.setdefault("positive", []), m["parameters"])
    _box(m.setdefault("box", DEFAULT_BOX))
    functions = _mapping("functions", m.get("functions"))
    _names("functions", list(functions))
    missing = [f for f in REQUIRED_FUNCTIONS if f not in functions]
    if missing:
        _fail("functions", sorted(functions), f"a mapping with at least {list(REQUIRED_FUNCTIONS)}")
    _c_entry(m)
    _files(m)
    _groups(m)
    if "physical_parameters" in m:
        _names("physical_parameters", m["physical_parameters"])
        _subset("from_physical_outputs", m.get("from_physical_outputs"), m["parameters"])
    _nonsmooth(m)
    return m
