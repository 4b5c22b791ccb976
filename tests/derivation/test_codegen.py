"""Generated code: SymPy, CasADi VM and compiled C agree; staleness check; modified models."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
import sympy as sp

from derivation import codegen
from derivation.codegen import build_system
from stickslip.compiler import compiled_library
from stickslip.errors import ModelError, ParameterError, StateError
from stickslip.params import Parameters
from stickslip.paths import packaged_folder
from stickslip.system import System


rng = np.random.default_rng(20261212)


def random_points(system: System, n: int) -> tuple[np.ndarray, np.ndarray]:
    """States around the paper's motion (both signs of the normal force and of the slip
    velocity) and parameters scattered by +-50 % around section 4's."""
    p0 = Parameters.paper().vector()
    xs = np.concatenate([rng.normal(0, 0.05, (n, 8)), rng.normal(0, 0.01, (n, 8))], axis=1)
    xs[:, [1, 5]] = rng.normal(0, 0.005, (n, 2))  # Y_j1 near contact loss n_j = 0
    ps = p0 * rng.uniform(0.5, 1.5, (n, len(p0)))
    ps[:, system.parameter_names.index("eps")] = rng.uniform(1e-3, 1e-2, n)  # tanh not saturated
    return xs, ps


def test_rhs_and_jacobian_agree_sympy_vm_c(system, sympy_rhs):
    f_np, J_np = sympy_rhs
    vm_rhs = ca.Function.load(str(packaged_folder() / "rhs.casadi"))
    vm_jac = ca.Function.load(str(packaged_folder() / "jacobian.casadi"))
    xs, ps = random_points(system, 1000)
    worst = {"vm": 0.0, "c": 0.0, "jvm": 0.0, "jc": 0.0}
    for x, p in zip(xs, ps):
        ref, Jref = f_np(x, p), J_np(x, p)
        scale, Jscale = np.abs(ref).max(), np.abs(Jref).max()
        worst["vm"] = max(worst["vm"], np.abs(np.asarray(vm_rhs(x, p)).ravel() - ref).max() / scale)
        worst["c"] = max(worst["c"], np.abs(system.rhs(x, p) - ref).max() / scale)
        worst["jvm"] = max(worst["jvm"], np.abs(np.asarray(vm_jac(x, p)) - Jref).max() / Jscale)
        worst["jc"] = max(worst["jc"], np.abs(system.jacobian(x, p) - Jref).max() / Jscale)
    assert system.compiled
    assert max(worst.values()) < 1e-12, worst


def test_jacobian_matches_central_differences(system):
    xs, ps = random_points(system, 50)
    for x, p in zip(xs, ps):
        J = system.jacobian(x, p)
        d = 1e-7
        fd = np.column_stack([(system.rhs(x + d * e, p) - system.rhs(x - d * e, p)) / (2 * d)
                              for e in np.eye(system.n_states)])
        assert np.abs(J - fd).max() <= 1e-5 * max(1.0, np.abs(J).max())


def test_rk4_step_is_classical_rk4(system):
    x, p = random_points(system, 1)
    x, p, h = x[0], p[0], 0.01
    k1 = system.rhs(x, p)
    k2 = system.rhs(x + h / 2 * k1, p)
    k3 = system.rhs(x + h / 2 * k2, p)
    k4 = system.rhs(x + h * k3, p)
    np.testing.assert_allclose(system.rk4_step(x, p, h), x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4),
                               rtol=1e-13, atol=1e-15)


def test_contact_indicator_is_exactly_zero_without_contact(system):
    p = Parameters.paper(V0=0.05)
    x = np.zeros(16)
    x[system.index("Y_I1")] = 0.01  # n_I = f_g - e1 * 0.01 < 0: contact lost
    dx = system.rhs(x, p)
    # with contact lost the belt force vanishes: X_I2'' = X_I1 - X_I2 + phi_I exactly
    assert dx[system.index("dX_I2")] == 0.0
    assert dx[system.index("dX_II2")] != 0.0


def test_derive_check_passes_and_detects_a_one_character_edit(tmp_path):
    assert codegen.check(packaged_folder()) == []
    copy = tmp_path / "generated"
    shutil.copytree(packaged_folder(), copy, ignore=shutil.ignore_patterns("__pycache__"))
    md = copy / "equations.md"
    text = md.read_text()
    md.write_text(text[:100] + ("X" if text[100] != "X" else "Y") + text[101:])
    assert codegen.check(copy) == ["equations.md"]
    proc = subprocess.run([sys.executable, "-m", "stickslip.cli", "derive", "--check", "--out", str(copy)],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "equations.md" in proc.stderr


def test_modified_model_end_to_end(tmp_path, system):
    """Viscous damping c_j dx_j2/dt on both sliders with chosen coefficient names, derived,
    generated, compiled and loaded, against the same change written by hand on top of the
    packaged right-hand side."""
    from derivation.model import t

    c = {lab: sp.Symbol(f"c_{lab}", positive=True) for lab in ("I", "II")}

    def damping(model):
        return {s.q[3]: -c[s.label] * s.q[3].diff(t) for s in model.subsystems}

    zeta = {"zeta_I": 0.03, "zeta_II": 0.05}
    codegen.derive(tmp_path / "damped", extra_forces=damping, extra_parameters=tuple(c.values()),
                   names={"p_X_I2_dX_I2": "zeta_I", "p_X_II2_dX_II2": "zeta_II"}, defaults=zeta)
    damped = System.load(tmp_path / "damped")
    assert damped.parameter_names[27:29] == ["zeta_I", "zeta_II"]  # after f_g, before the law's
    definitions = damped.manifest["definitions"]
    assert sp.simplify(sp.sympify(definitions["zeta_I"]) - sp.sympify(
        "c_I*sqrt(m_I2)/(m_I2*sqrt(k_I1x + k_I2x))")) == 0
    assert damped.manifest["build"]["names"] == {"p_X_I2_dX_I2": "zeta_I", "p_X_II2_dX_II2": "zeta_II"}
    xs, ps = random_points(system, 20)
    for x, p in zip(xs, ps):
        pd = Parameters.defaults(damped, **dict(zip(system.parameter_names, p)))
        expected = system.rhs(x, p)
        expected[system.index("dX_I2")] -= zeta["zeta_I"] * x[system.index("dX_I2")]
        expected[system.index("dX_II2")] -= zeta["zeta_II"] * x[system.index("dX_II2")]
        np.testing.assert_allclose(damped.rhs(x, pd), expected, rtol=1e-12, atol=1e-15)


def test_from_sympy_user_model():
    x, v, w = sp.symbols("x v w")
    sysm = build_system([x, v], [v, -w**2 * sp.sin(x)], {w: 2.0})
    assert sysm.state_names == ["x", "v"] and sysm.parameter_names == ["w"]
    np.testing.assert_allclose(sysm.rhs([0.3, 0.1], [2.0]), [0.1, -4 * np.sin(0.3)], rtol=1e-14)
    assert sysm.jacobian([0.3, 0.1], [2.0])[1, 0] == pytest.approx(-4 * np.cos(0.3), rel=1e-14)


def test_bad_inputs_are_named(system):
    p = Parameters.paper()
    with pytest.raises(StateError, match=r"shape \(15,\)"):
        system.rhs(np.zeros(15), p)
    with pytest.raises(ParameterError, match=r"shape \(3,\)"):
        system.rhs(np.zeros(16), np.zeros(3))
    bad = p.vector()
    bad[system.parameter_names.index("mu0")] = np.nan
    with pytest.raises(ParameterError, match="mu0"):
        system.rhs(np.zeros(16), bad)
    with pytest.raises(StateError, match="X_I9"):
        system.index("X_I9")
    with pytest.raises(ParameterError, match="'V9'"):
        Parameters.paper(V9=1.0)
    with pytest.raises(ParameterError, match="nan"):
        Parameters.paper(V0=float("nan"))


def test_corrupt_cached_library_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path))
    source = tmp_path / "tiny.c"
    source.write_text("double tiny(double x) { return 2 * x; }\n")
    lib = compiled_library(source)
    good = lib.read_bytes()
    # a truncated library in the cache (a new file: this process has the old one mapped, and
    # truncating a mapped file in place would crash it with SIGBUS)
    cut = lib.with_name("cut.tmp")
    cut.write_bytes(good[: len(good) // 2])
    os.replace(cut, lib)
    again = compiled_library(source)
    assert again == lib and again.read_bytes() == good


def test_generated_c_compiles_alone(tmp_path):
    """The C source needs no CasADi: a plain C compiler builds it (warnings are errors)."""
    src = packaged_folder() / "c" / "stickslip_model.c"
    proc = subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-c", str(src), "-o", str(tmp_path / "m.o")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]


def test_friction_law_extension_point(tmp_path, system):
    """A different friction law (Coulomb-like tanh, no Stribeck terms) through ``laws``."""
    from derivation.laws import Laws, eps, mu0, stribeck_tanh

    paper = stribeck_tanh()
    coulomb = Laws(friction=lambda v: mu0 * sp.tanh(v / eps), contact=paper.contact,
                   parameters={mu0: 0.8, eps: 1e-4})
    codegen.derive(tmp_path / "coulomb", laws=coulomb)
    other = System.load(tmp_path / "coulomb")
    assert "alpha" not in other.parameter_names and "beta" not in other.parameter_names
    xs, ps = random_points(system, 20)
    for x, p in zip(xs, ps):
        values = dict(zip(system.parameter_names, p))
        expected = system.rhs(x, Parameters.defaults(system, **{**values, "alpha": 0.0, "beta": 0.0}))
        mine = Parameters.defaults(other, **{k: v for k, v in values.items() if k in other.parameter_names})
        np.testing.assert_allclose(other.rhs(x, mine), expected, rtol=1e-12, atol=1e-15)


def test_manifest_records_format_build_and_every_file_hash():
    import hashlib
    import json

    folder = packaged_folder()
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["format"] == "stickslip-model-1"
    assert manifest["build"]["n"] == 2 and manifest["build"]["rebuildable"] is True
    files = {p.relative_to(folder).as_posix() for p in folder.rglob("*")
             if p.is_file() and p.name != "manifest.json" and "__pycache__" not in p.parts}
    assert set(manifest["files"]) == files
    for name, digest in manifest["files"].items():
        assert hashlib.sha256((folder / name).read_bytes()).hexdigest() == digest, name
    assert set(manifest["functions"]) >= {"rhs", "jacobian", "rk4_step", "tangent_step", "from_physical"}


def test_derive_check_rebuilds_with_the_recorded_options(tmp_path, capsys):
    """n = 1 with its own stated box (50): recorded, rebuilt with it by --check, loaded as System.box."""
    one = tmp_path / "one"
    codegen.derive(one, 1, box=50.0)
    assert codegen.cli(out=str(one), check=True) == 0  # n = 1, box 50 are not called stale
    assert "up to date" in capsys.readouterr().out
    assert System(one, compile=False).box == 50.0 == json.loads((one / "manifest.json").read_text())["build"]["box"]
    with pytest.raises(ModelError, match="box=-1.0 is invalid"):
        codegen.cli(out=str(tmp_path / "bad"), box=-1.0)
    with pytest.raises(ModelError, match="box=-1.0 is invalid"):
        codegen.build(1, box=-1.0)  # before the derivation's work
    with pytest.raises(ModelError, match=r"^box=50.0 differ\(s\) from the packaged model"):
        codegen.cli(box=50.0)
    with pytest.raises(ModelError, match="box=50.0 with --check"):
        codegen.cli(out=str(one), check=True, box=50.0)
    assert not (tmp_path / "bad").exists()
    src = one / "c" / "stickslip_model.c"
    src.write_text(src.read_text().replace("return 8;", "return 9;"))
    assert codegen.check(one) == ["c/stickslip_model.c"]
    assert codegen.cli(out=str(one), check=True) == 1
    err = capsys.readouterr().err
    assert "c/stickslip_model.c" in err and f"stickslip derive --n 1 --box 50.0 --out {one}" in err


def test_derive_check_of_a_python_built_model_checks_the_hashes(tmp_path, capsys):
    from derivation.laws import Laws, eps, mu0, stribeck_tanh

    coulomb = Laws(friction=lambda v: mu0 * sp.tanh(v / eps), contact=stribeck_tanh().contact,
                   parameters={mu0: 0.8, eps: 1e-4})
    folder = codegen.derive(tmp_path / "coulomb", 1, laws=coulomb)
    assert codegen.cli(out=str(folder), check=True) == 0
    assert "not rebuilt" in capsys.readouterr().out
    (folder / "equations.md").write_text("edited\n")
    assert codegen.check(folder) == ["equations.md"]
    assert codegen.cli(out=str(folder), check=True) == 1
    assert "re-run the Python code" in capsys.readouterr().err
