"""examples/embed_c builds from the generated C alone and matches the Python runtime; every
exported C symbol is prefixed; the header carries the sizes and names."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

from stickslip.params import Parameters
from stickslip.paths import packaged_folder
from stickslip.runs import simulate

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "embed_c"
SOURCE = packaged_folder() / "c" / "stickslip_model.c"
HEADER = packaged_folder() / "c" / "stickslip_model.h"


def test_embed_example_matches_python(tmp_path, system):
    work = tmp_path / "embed_c"
    shutil.copytree(EXAMPLE, work)
    subprocess.run(["make", "-s", f"GENERATED={packaged_folder() / 'c'}", "CC=cc",
                    "CFLAGS=-O3 -std=c99 -Wall -Werror"], cwd=work, check=True)
    params = Parameters.paper(V0=0.002)
    (work / "p.txt").write_text("\n".join(repr(v) for v in params.values) + "\n")
    out = subprocess.run([str(work / "embed"), "p.txt", "10000", "0.001"], cwd=work, check=True,
                         capture_output=True, text=True).stdout
    rows = [line.split() for line in out.splitlines()]
    assert [r[0] for r in rows] == system.state_names
    c_final = np.array([float(r[1]) for r in rows])
    c_rhs = np.array([float(r[2]) for r in rows])
    py_final = simulate(system, params, t_end=10.0, h=1e-3, record_every=10_000).x[-1]
    assert np.abs(c_final - py_final).max() <= 1e-12 * max(1.0, np.abs(py_final).max())
    np.testing.assert_allclose(c_rhs, system.rhs(c_final, params), rtol=1e-13, atol=1e-15)


def test_embed_example_refuses_a_short_parameter_file(tmp_path):
    work = tmp_path / "embed_c"
    shutil.copytree(EXAMPLE, work)
    subprocess.run(["make", "-s", f"GENERATED={packaged_folder() / 'c'}", "CC=cc"], cwd=work, check=True)
    (work / "p.txt").write_text("0.1\n0.2\n")
    proc = subprocess.run([str(work / "embed"), "p.txt", "10", "0.001"], cwd=work, capture_output=True, text=True)
    assert proc.returncode == 2 and "a_I3 is missing" in proc.stderr


def test_every_exported_symbol_is_prefixed(tmp_path):
    assert shutil.which("nm"), "nm (binutils, installed with the C compiler) is needed to list the symbols"
    obj = tmp_path / "m.o"
    subprocess.run(["cc", "-c", "-O0", str(SOURCE), "-o", str(obj)], check=True)
    out = subprocess.run(["nm", "-g", "--defined-only", str(obj)], check=True, capture_output=True, text=True).stdout
    symbols = [line.split()[-1] for line in out.splitlines() if line.strip()]
    assert {"stickslip_rhs", "stickslip_jacobian", "stickslip_rk4_step", "stickslip_tangent_step",
            "stickslip_equilibrium_residual", "stickslip_equilibrium_jacobian", "stickslip_from_physical",
            "stickslip_run", "stickslip_run_lanes", "stickslip_tangent_run", "stickslip_n_states",
            "stickslip_n_parameters", "stickslip_n_lanes", "stickslip_state_names",
            "stickslip_parameter_names"} <= set(symbols)
    assert [s for s in symbols if not s.startswith("stickslip_")] == []


def test_a_program_with_its_own_rhs_and_jacobian_links(tmp_path):
    main = tmp_path / "user.c"
    main.write_text('#include <stdio.h>\nint rhs(void) { return 1; }\nint jacobian(void) { return 2; }\n'
                    'long long stickslip_n_states(void);\n'
                    'int main(void) { printf("%lld %d\\n", stickslip_n_states(), rhs() + jacobian()); return 0; }\n')
    exe = tmp_path / "user"
    subprocess.run(["cc", "-std=c99", str(main), str(SOURCE), "-o", str(exe), "-lm"], check=True)
    assert subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split() == ["16", "3"]


def test_header_carries_sizes_and_names_of_the_manifest():
    manifest = json.loads((packaged_folder() / "manifest.json").read_text())
    header = HEADER.read_text()
    assert f"#define STICKSLIP_N_STATES {len(manifest['states'])}\n" in header
    assert f"#define STICKSLIP_N_PARAMETERS {len(manifest['parameters'])}\n" in header
    assert "extern const char* const stickslip_state_names[STICKSLIP_N_STATES + 1];" in header
    source = SOURCE.read_text()
    names = re.search(r"stickslip_state_names\[\d+ \+ 1\] = \{(.*)\};", source).group(1)
    assert names == ", ".join(f'"{s}"' for s in manifest["states"]) + ", 0"
    assert manifest["c"]["prefix"] == "stickslip_"
    assert manifest["c"]["sizes"] == {"n_states": "stickslip_n_states", "n_parameters": "stickslip_n_parameters",
                                      "lanes": "stickslip_n_lanes"}


def _central_differences(f, x: np.ndarray, step: float) -> np.ndarray:
    """df/dx by central differences, one column per component of x."""
    cols = [(f(x + step * e) - f(x - step * e)) / (2 * step) for e in np.eye(len(x))]
    return np.array(cols).T


def test_dense_jacobians_of_the_c_match_finite_differences_of_the_rhs(tmp_path, system):
    """examples/embed_c/jacobian.c (stickslip_jacobian_dense, stickslip_equilibrium_jacobian_dense,
    STICKSLIP_PARAMETER_DEFAULTS) against central differences (step 1e-7) of the rhs through the
    Python runtime, an independent path.  The state has every velocity within 1e-4 of the belt
    speed, so the steep friction slopes of the sticking contacts (25 and 45 here; every entry is at
    most ~1.3 when all contacts slip at 0.05) are in J; a transposed or misplaced entry fails."""
    work = tmp_path / "embed_c"
    shutil.copytree(EXAMPLE, work)
    subprocess.run(["make", "-s", "jacobian", f"GENERATED={packaged_folder() / 'c'}", "CC=cc",
                    "CFLAGS=-O0 -std=c99 -Wall -Werror"], cwd=work, check=True)
    params = Parameters.defaults(system)
    rng = np.random.default_rng(22)
    nq = system.n_states // 2
    x = np.concatenate([1e-3 * rng.standard_normal(nq), 0.002 + 1e-4 * rng.uniform(-1, 1, nq)])
    (work / "x.txt").write_text("\n".join(repr(float(v)) for v in x) + "\n")
    out = subprocess.run([str(work / "jacobian"), "x.txt"], cwd=work, check=True, capture_output=True,
                         text=True).stdout
    rows = np.array([[float(v) for v in line.split()] for line in out.splitlines()[:system.n_states]])
    rows_q = np.array([[float(v) for v in line.split()] for line in out.splitlines()[system.n_states:]])
    fd = _central_differences(lambda y: system.rhs(y, params), x, 1e-7)
    assert np.abs(fd).max() > 10  # the friction slopes are exercised
    np.testing.assert_allclose(rows, fd, rtol=1e-5, atol=1e-7 * np.abs(fd).max())
    assert np.count_nonzero(rows) <= 38 < system.n_states ** 2  # CasADi's pattern, zeros filled in
    residual = lambda q: system.rhs(np.concatenate([q, np.zeros(nq)]), params)[nq:]
    fd_q = _central_differences(residual, x[:nq], 1e-7)
    np.testing.assert_allclose(rows_q, fd_q, rtol=1e-5, atol=1e-7 * np.abs(fd_q).max())


def test_header_has_a_guard_and_the_defaults_of_the_manifest(tmp_path):
    """Included twice in one program (the guard), the header's defaults initialiser and the
    exported array both equal manifest.json's defaults, to the bit (printed with %.17g)."""
    manifest = json.loads((packaged_folder() / "manifest.json").read_text())
    prog = tmp_path / "defaults.c"
    prog.write_text('#include <stdio.h>\n#include "stickslip_model.h"\n#include "stickslip_model.h"\n'
                    "int main(void) {\n  const double p[STICKSLIP_N_PARAMETERS] = STICKSLIP_PARAMETER_DEFAULTS;\n"
                    "  int i;\n  for (i = 0; i < STICKSLIP_N_PARAMETERS; ++i)\n"
                    '    printf("%s %.17g %.17g\\n", stickslip_parameter_names[i], p[i], stickslip_parameter_defaults[i]);\n'
                    '  printf("%d %d\\n", STICKSLIP_P_V_I0, STICKSLIP_X_dphi_II);\n  return 0;\n}\n')
    exe = tmp_path / "defaults"
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", f"-I{packaged_folder() / 'c'}", str(prog), str(SOURCE),
                    "-o", str(exe), "-lm"], check=True)
    lines = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines()
    rows = [line.split() for line in lines[:-1]]
    assert [r[0] for r in rows] == manifest["parameters"]
    assert [float(r[1]) for r in rows] == [manifest["defaults"][n] for n in manifest["parameters"]]
    assert [float(r[2]) for r in rows] == [float(r[1]) for r in rows]
    assert lines[-1].split() == [str(manifest["parameters"].index("V_I0")), str(manifest["states"].index("dphi_II"))]
