"""derivation.build.validate_ode (through build_system): bad user models are named, good ones build."""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from derivation.build import validate_ode
from derivation.codegen import build_system
from derivation.laws import Indicator
from stickslip.errors import ModelError

x, v, w, c = sp.symbols("x v w c")


@pytest.mark.parametrize("states, rhs, params, match", [
    ([x, v], [v, -w**2 * x - c * v], {w: 1.0}, r"undeclared symbol\(s\) \['c'\]"),
    ([x, x], [v, v], {w: 1.0}, r"duplicate state\(s\) \['x'\]"),
    ([x, "v"], [v, x], {w: 1.0}, "state 'v' is a str"),
    ([x, v**2], [v, x], {w: 1.0}, "state v\\*\\*2 is a Pow"),
    ([x, v], [v, -w * x], {w: 1.0, v: 2.0}, r"\['v'\] declared both as state"),
    ([x, v], [v], {w: 1.0}, r"1 right-hand side\(s\) for 2 state\(s\)"),
    ([x, v], [v, sp.Piecewise((x, x > 0), (0, True))], {w: 1.0}, "rhs\\[1\\].*Piecewise"),
    ([x, v], [v, sp.erf(x)], {w: 1.0}, "unsupported function erf"),
    ([x, v], [v, sp.Derivative(sp.Function("g")(x), x)], {w: 1.0}, "rhs\\[1\\]"),
    ([x, v], [v, sp.I * x], {w: 1.0}, "contains I, oo or nan"),
    ([x, v], [v, -w * x], {w: "fast"}, "default of parameter w = 'fast'"),
    ([x, v], [v, -w * x], {w: float("nan")}, "default of parameter w = nan"),
    ([x, v], [v, -w * x], {w: 1 + 2j}, r"default of parameter w = \(1\+2j\)"),
    ([x, v], [v, -w * x], {w: True}, "default of parameter w = True"),
    ([x, v], [v, -w * x], [w], "parameters must map"),
])
def test_bad_models_are_named(states, rhs, params, match):
    with pytest.raises(ModelError, match=match):
        validate_ode(states, rhs, params)


def test_a_good_model_passes_with_its_defaults_as_floats():
    states, rhs, params = validate_ode([x, v], [v, -w**2 * sp.tanh(x) * Indicator(1 - x)], {w: np.float32(2)})
    assert states == [x, v] and params == {w: 2.0} and type(params[w]) is float


def test_build_system_rejects_before_generating(tmp_path, monkeypatch):
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path))
    with pytest.raises(ModelError, match="undeclared"):
        build_system([x, v], [v, -c * x], {w: 1.0})
    assert not (tmp_path / "models").exists()


def test_build_system_writes_a_checked_model_once(tmp_path, monkeypatch):
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path))
    sysm = build_system([x, v], [v, -w**2 * x], {w: 3.0}, description="oscillator")
    np.testing.assert_allclose(sysm.rhs([0.5, 0.1], [3.0]), [0.1, -4.5], rtol=1e-15)
    (folder,) = (tmp_path / "models").iterdir()
    manifest = sysm.manifest
    assert manifest["format"] == "stickslip-model-1" and manifest["build"]["rebuildable"] is False
    assert set(manifest["files"]) == {p.relative_to(folder).as_posix() for p in folder.rglob("*")
                                      if p.is_file() and p.name != "manifest.json" and "__pycache__" not in p.parts}
    stamp = (folder / "manifest.json").stat().st_mtime_ns
    build_system([x, v], [v, -w**2 * x], {w: 3.0}, description="oscillator")
    assert (folder / "manifest.json").stat().st_mtime_ns == stamp  # not regenerated
