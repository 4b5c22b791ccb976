"""examples/embed_c builds from the generated C alone and matches the Python runtime."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np

from stickslip.params import Parameters
from stickslip.simulate import simulate
from stickslip.paths import packaged_folder

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "embed_c"


def test_embed_example_matches_python(tmp_path, system):
    work = tmp_path / "embed_c"
    shutil.copytree(EXAMPLE, work)
    subprocess.run(["make", "-s", f"GENERATED={packaged_folder() / 'c'}", "CC=cc"], cwd=work, check=True)
    params = Parameters.paper(V0=0.002)
    (work / "p.txt").write_text("\n".join(repr(v) for v in params.values) + "\n")
    out = subprocess.run([str(work / "embed"), "p.txt", "10000", "0.001"], cwd=work, check=True,
                         capture_output=True, text=True).stdout
    c_final = np.array([float(v) for v in out.split()])
    py_final = simulate(system, params, 10.0, 1e-3, record_every=10_000).x[-1]
    assert c_final.shape == (16,)
    assert np.abs(c_final - py_final).max() <= 1e-12 * max(1.0, np.abs(py_final).max())
