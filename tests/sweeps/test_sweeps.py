"""Sweeps: bifurcation diagrams and maps, resumable, on process pools, threads and Dask."""
from __future__ import annotations

import concurrent.futures as cf
import json
from collections import Counter

import numpy as np
import pytest

from stickslip.errors import FileFormatError, ParameterError, StateError
from stickslip.regimes import classify_points
from stickslip.sections import local_maxima
from stickslip.sweeps import SweepSpec, grid, load_sweep, run_sweep
from stickslip.sweeps.point import compute_batch

# tiny spans: each point is a few thousand RK4 steps, its decision two members over 20 tau
FAST = dict(t_transient=30.0, t_end=60.0, record_every=10, budget=20.0, members=2)


def _log(folder) -> list[dict]:
    return [json.loads(line) for line in (folder / "log.jsonl").read_text().splitlines()]


def _png_has_data(path) -> bool:
    import matplotlib.image as mpimg

    img = mpimg.imread(str(path))[..., :3]
    return img.std() > 0.02 and (img < 0.9).mean() > 0.005


def test_local_maxima_of_a_sine_and_a_constant():
    t = np.linspace(0, 20 * np.pi, 20001)
    tm, v = local_maxima(t, np.sin(t))
    assert len(v) == 10
    assert np.allclose(v, 1.0, atol=1e-7)
    assert np.allclose(np.sin(tm), 1.0, atol=1e-7)
    tm, v = local_maxima(t, np.full_like(t, 0.25))
    assert v.tolist() == [0.25]  # a fixed point: its one value
    assert classify_points(v) == "fixed point"
    assert classify_points(np.tile([0.1, 0.2, 0.3], 10)) == "period-3"
    assert classify_points(np.random.default_rng(0).uniform(size=200)) == "irregular"


def test_grid_and_spec_validation():
    assert grid(0.001, 0.08, 3) == (0.001, 0.0405, 0.08)
    assert np.allclose(grid(0.01, 1.0, 3, log=True), (0.01, 0.1, 1.0))
    with pytest.raises(ParameterError, match="mode"):
        SweepSpec(values=(0.01,), mode="sideways")
    with pytest.raises(ParameterError, match="param2"):
        SweepSpec(values=(0.01,), kind="map")
    with pytest.raises(ParameterError, match="at least one"):
        SweepSpec(values=())
    spec = SweepSpec(values=(0.01, 0.02), **FAST)
    assert SweepSpec.from_dict(spec.to_dict()) == spec
    assert SweepSpec.from_dict(spec.to_dict()).key() == spec.key()


def test_decision_options_are_checked_and_enter_the_key(tmp_path):
    """The decision's options are validated with errors naming them, each changes the spec key (a
    changed option is another sweep: its points are computed anew), and a folder of the older format
    (labels not from regime()) is refused with a message saying so."""
    for kwargs, name in (({"budget": 0.0}, "budget=0.0"), ({"members": 0}, "members=0"), ({"members": 65}, "members=65"),
                         ({"window": -1.0}, "window=-1.0"), ({"n_exponents": 1}, "n_exponents=1"),
                         ({"tol": 0.0}, "tol=0.0"), ({"budget": "long"}, "budget='long'")):
        with pytest.raises(ParameterError, match=name):
            SweepSpec(values=(0.01,), **kwargs)
    with pytest.raises(ParameterError, match="n_exponents=17"):
        run_sweep(SweepSpec(values=(0.01,), n_exponents=17, **FAST), tmp_path / "n", workers=1, quiet=True)
    spec = SweepSpec(values=(0.01, 0.02), **FAST)
    keys = {spec.key()} | {SweepSpec(values=(0.01, 0.02), **{**FAST, k: v}).key()
                           for k, v in (("budget", 40.0), ("members", 3), ("window", 10.0), ("n_exponents", 4),
                                        ("tol", 2e-3))}
    assert len(keys) == 6
    run_sweep(spec, tmp_path / "s", workers=1, quiet=True)
    with pytest.raises(ParameterError, match="another sweep"):
        run_sweep(SweepSpec(values=(0.01, 0.02), **{**FAST, "budget": 40.0}), tmp_path / "s", workers=1, quiet=True)
    d = json.loads((tmp_path / "s" / "sweep.json").read_text())
    d.update(format="stickslip-sweep-1", lyapunov=False)
    (tmp_path / "s" / "sweep.json").write_text(json.dumps(d))
    with pytest.raises(FileFormatError, match="stickslip-sweep-1.*older stickslip.*regime"):
        load_sweep(tmp_path / "s")
    d.update(format="stickslip-sweep-2")
    del d["lyapunov"], d["model_hash"]
    (tmp_path / "s" / "sweep.json").write_text(json.dumps(d))
    with pytest.raises(FileFormatError, match="stickslip-sweep-2.*older stickslip.*manifest hash"):
        load_sweep(tmp_path / "s")


def test_interrupted_sweep_resumes_without_losing_or_repeating_points(tmp_path):
    spec = SweepSpec(values=grid(0.002, 0.06, 8), **FAST)
    out = tmp_path / "bif"
    # interrupted after 3 points (one thread: the queued points are cancelled exactly)
    with cf.ThreadPoolExecutor(max_workers=1) as ex:
        first = run_sweep(spec, out, executor=ex, batch=1, limit=3, quiet=True)
    # a point already running when the limit is hit is finished and kept, not thrown away
    assert 3 <= first.computed <= 4 and len(first.points) == first.computed
    assert len(first.missing) == 8 - first.computed and not first.complete
    # a callback can stop a sweep too
    with cf.ThreadPoolExecutor(max_workers=1) as ex:
        second = run_sweep(spec, out, executor=ex, batch=1, callback=lambda r: False, quiet=True)
    assert 1 <= second.computed <= 2 and len(second.points) == first.computed + second.computed
    # the rerun with the same arguments on a process pool finishes the rest
    rest = run_sweep(spec, out, workers=2, batch=2, quiet=True)
    assert rest.complete and first.computed + second.computed + rest.computed == 8
    ids = [e["id"] for e in _log(out)]
    assert Counter(ids) == Counter({p["id"]: 1 for p in spec.point_list()})  # each point exactly once
    again = run_sweep(spec, out, workers=2, quiet=True)
    assert again.computed == 0 and again.complete
    assert len(_log(out)) == 8
    loaded = load_sweep(out)
    assert [p["id"] for p in loaded.points] == [p["id"] for p in spec.point_list()]
    assert all(p["points"].size >= 1 and p["x_end"].shape == (16,) for p in loaded.points)
    assert not list((out / "points").glob(".tmp-*"))
    # the same folder refuses another sweep
    with pytest.raises(ParameterError, match="another sweep"):
        run_sweep(SweepSpec(values=grid(0.002, 0.06, 9), **FAST), out, workers=1, quiet=True)


def test_a_spec_no_point_could_run_fails_before_any_work(tmp_path):
    for kwargs, err in (({"param": "foo"}, ParameterError), ({"perturb": {"X_I9": 1.0}}, StateError)):
        with pytest.raises(err):
            run_sweep(SweepSpec(values=(0.01, 0.02), **{**FAST, **kwargs}), tmp_path / "bad", workers=1, quiet=True)
        assert not (tmp_path / "bad").exists()
    with pytest.raises(ParameterError, match="not finite"):
        SweepSpec(values=(0.01, float("nan")), **FAST)


def test_a_failing_point_is_recorded_and_does_not_stop_the_sweep(tmp_path):
    spec = SweepSpec(param="a1", values=(0.07, -50.0, 0.08), **FAST)  # a1 = -50: the run diverges
    res = run_sweep(spec, tmp_path / "f", workers=2, batch=3, quiet=True)
    assert res.complete and len(res.points) == 3
    assert [p["id"] for p in res.failed] == ["p00001"]
    assert "SimulationError" in res.failed[0]["error"] and "diverged" in res.failed[0]["error"]
    assert all(not p.get("error") for p in res.points if p["id"] != "p00001")
    assert res.summary()["failed"][0]["id"] == "p00001"
    assert run_sweep(spec, tmp_path / "f", workers=1, quiet=True).computed == 0
    retry = run_sweep(spec, tmp_path / "f", workers=1, quiet=True, retry_failed=True)
    assert retry.computed == 1 and len(retry.failed) == 1


def test_follow_mode_walks_both_directions_seeded_from_the_previous_point(tmp_path):
    values = grid(0.01, 0.05, 4)
    spec = SweepSpec(values=values, mode="follow", **FAST)
    res = run_sweep(spec, tmp_path / "fol", workers=2, quiet=True)
    up, down = res.branch("up"), res.branch("down")
    assert [p["values"]["V0"] for p in up] == list(values)
    assert [p["values"]["V0"] for p in down] == list(reversed(values))
    # the second point of the up branch continued from the first one's final state

    again = compute_batch(spec.to_dict(), [spec.point_list()[1]], [up[0]["x_end"].tolist()])[0]
    assert np.array_equal(again["x_end"], up[1]["x_end"])
    fresh = compute_batch(spec.to_dict(), [spec.point_list()[1]])[0]
    assert not np.array_equal(fresh["x_end"], up[1]["x_end"])
    # interrupted follow sweeps resume each chain where it stopped
    spec2 = SweepSpec(values=values, mode="follow", t_transient=20.0, t_end=40.0, budget=20.0, members=2)
    with cf.ThreadPoolExecutor(max_workers=1) as ex:
        part = run_sweep(spec2, tmp_path / "fol2", executor=ex, limit=3, quiet=True)
    assert 3 <= part.computed < 8
    full = run_sweep(spec2, tmp_path / "fol2", workers=2, quiet=True)
    assert full.complete and part.computed + full.computed == 8
    assert Counter(e["id"] for e in _log(tmp_path / "fol2")).most_common(1)[0][1] == 1


def test_sweep_on_a_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = SweepSpec(values=grid(0.005, 0.05, 4), **FAST)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1")
        res = run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address, batch=1, quiet=True)
    assert res.complete and res.computed == 4 and not res.failed
    ref = run_sweep(spec, tmp_path / "local", workers=1, batch=1, quiet=True)
    for a, b in zip(res.points, ref.points):  # the same numbers whatever the executor
        assert np.array_equal(a["points"], b["points"])


def test_a_regime_map_with_plots(tmp_path):
    """A 2x2 map: every cell has its decided regime and a stored decision; the maps draw (the
    exponent panel shows NaN where no exponents were needed)."""
    from stickslip import plots

    mspec = SweepSpec(kind="map", values=(0.002, 0.05), param2="k", values2=(0.05, 0.5), **FAST)
    m = run_sweep(mspec, tmp_path / "map", workers=2, batch=2, quiet=True)
    assert m.complete and not m.failed and m.grid("lambda1").shape == (2, 2)
    assert all(r is not None for r in m.grid("regime").ravel())
    for p in m.points:
        assert p["regime"] == p["decision"]["regime"] and p["span"] == p["decision"]["span"] == 20.0
        assert (p["lambda1"] is None) == (p["decision"]["exponents"] is None)
    assert _png_has_data(plots.save(plots.regime_map(m), tmp_path / "map.png"))
    assert _png_has_data(plots.save(plots.bifurcation_diagram(run_sweep(
        SweepSpec(values=(0.002, 0.05), **FAST), tmp_path / "bif", workers=1, quiet=True)), tmp_path / "bif.png"))


def test_a_point_is_labelled_by_regime_from_its_final_state(lorenz):
    """A Lorenz sweep over r with known answers: r = 28 is chaotic with lambda1 = 0.9056 (Sprott,
    Chaos and Time-Series Analysis, 2003, Table A.1), r = 0.5 rests on the origin (stable for r < 1:
    no exponents needed).  Independent path: each point's stored label, exponents and decision are
    those of a direct :func:`stickslip.regime` call from the point's final state with the same options.
    The budget, 3,000 tau, leaves room: at 1,000 tau the zero exponent's error bar ended at the
    tolerance (-0.0002 +- 0.0027 against 0.01 at 4 sigma), so a round-off change left it undecided."""
    from stickslip.motion import regime

    spec = SweepSpec(param="r", values=(28.0, 0.5), x0=(1.0, 1.0, 1.0), t_transient=5.0, t_end=10.0, h=0.005,
                     state="x", method="section", section_state="z", section_value=27.0, direction=-1,
                     budget=3000.0, window=100.0, members=4, tol=0.01, model=str(lorenz.folder))
    chaos, rest = compute_batch(spec.to_dict(), spec.point_list())
    assert chaos["error"] is None and chaos["regime"] == "chaotic", chaos["label"]
    assert chaos["lambda1"] == pytest.approx(0.9056, abs=4 * chaos["stderr"][0] + 0.01)
    assert rest["regime"] == "fixed point" and rest["lambda1"] is None and rest["exponents"] is None
    for point, r in ((chaos, 28.0), (rest, 0.5)):
        direct = regime(lorenz, {"r": r}, x0=point["x_end"], budget=3000.0, window=100.0, members=4, h=0.005,
                        section=("z", 27.0, -1, "x"), tol=0.01)
        assert point["label"] == direct.label.text and point["full_space"] == direct.full_space
        assert point["span"] == direct.span and point["stopped"] == direct.stopped
        if direct.exponents is not None:
            np.testing.assert_array_equal(point["exponents"], direct.exponents["values"])
        assert point["decision"]["members"] == direct.to_dict()["members"]


def test_the_runs_of_a_batch_of_points_do_not_depend_on_their_batch_mates():
    """Lane independence: a point's run (its section points and final state) and hence its decision
    are bit-identical in a task of 3 points and of 2."""
    spec = SweepSpec(values=(0.01, 0.03, 0.05), perturb={"X_II1": 1e-4}, **FAST)
    pts = spec.point_list()
    three, two = compute_batch(spec.to_dict(), pts), compute_batch(spec.to_dict(), pts[1:])
    for a, b in zip(three[1:], two):
        assert a["error"] is None and np.array_equal(a["x_end"], b["x_end"]) and np.array_equal(a["points"], b["points"])
        assert a["label"] == b["label"] and a["decision"]["members"] == b["decision"]["members"]


def test_sweep_command_line(tmp_path, capsys):
    from stickslip.cli import main

    out, png = tmp_path / "cli", tmp_path / "cli.png"
    args = ["sweep", "--param", "V0", "--from", "0.002", "--to", "0.06", "--n", "6", "-o", str(out),
            "--plot", str(png), "--t-transient", "30", "--t-end", "60", "--workers", "2", "--quiet",
            "--mode", "follow", "--json", "--budget", "20", "--members", "2"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["finished"] == 12 and summary["missing"] == 0 and summary["mode"] == "follow"
    assert _png_has_data(png)
    assert main(args) == 0  # resumed: nothing left to do
    assert json.loads(capsys.readouterr().out)["computed_now"] == 0
    assert main(["sweep", "--state", "nope", "-o", str(tmp_path / "x"), "--n", "2"]) == 2
    assert "unknown state" in capsys.readouterr().err
    assert main(["sweep", "--members", "0", "-o", str(tmp_path / "y"), "--n", "2"]) == 2
    assert "members=0" in capsys.readouterr().err


def test_a_truncated_point_file_is_computed_again(tmp_path):
    spec = SweepSpec(values=(0.01, 0.02), **FAST)
    run_sweep(spec, tmp_path / "c", workers=1, quiet=True)
    victim = sorted((tmp_path / "c" / "points").glob("*.npz"))[0]
    victim.write_bytes(victim.read_bytes()[:100])
    again = run_sweep(spec, tmp_path / "c", workers=1, quiet=True)
    assert again.computed == 1 and again.complete and not again.failed


def test_bad_state_names_fail_before_any_work(tmp_path):
    for kwargs in ({"state": "bogus"}, {"method": "section", "section_state": "dX_I9"}):
        with pytest.raises(StateError):
            run_sweep(SweepSpec(values=(0.01,), **{**FAST, **kwargs}), tmp_path / "s", workers=1, quiet=True)
        assert not (tmp_path / "s").exists()


def test_tables_of_a_sweep_with_a_failed_point_hold_nan_in_float_columns(tmp_path):
    """to_dataframe / to_xarray: the numeric columns are float64, NaN for the failed point and
    where a decision needed no exponent, so pandas' mean is the mean of the points that ran
    (compared with the points' own values)."""
    import pandas as pd  # the test extra installs pandas and xarray

    spec = SweepSpec(param="a1", values=(0.07, -50.0, 0.08), **FAST)  # a1 = -50: the run diverges
    res = run_sweep(spec, tmp_path / "t", workers=1, quiet=True)
    df = res.to_dataframe()
    assert list(df.columns) == ["a1", "id", "branch", "regime", "label", "full_space", "amplitude", "sync_error",
                                "lambda1", "lambda_t", "span", "cpu", "error"]
    for c in ("a1", "amplitude", "sync_error", "lambda1", "lambda_t", "span", "cpu"):
        assert df[c].dtype == np.float64, c
    ran = [p for p in res.points if not p.get("error")]
    assert len(ran) == 2 and "diverged" in df.error[1] and pd.isna(df.error[0])
    assert np.isnan(df.amplitude[1]) and np.isnan(df.lambda1[1])
    assert df.amplitude.mean() == pytest.approx(np.mean([p["amplitude"] for p in ran]), rel=1e-15)
    assert df.lambda1.isna().sum() == 1 + sum(p.get("lambda1") is None for p in ran)
    ds = res.to_xarray()
    assert ds["amplitude"].dtype == np.float64 and int(ds["amplitude"].isnull().sum()) == 1


def test_a_maxima_sweep_of_a_model_without_d_velocities_is_decided(lorenz):
    """Lorenz has no 'dx' state: the decision of a maxima sweep reads the first velocity's section
    (default_section) instead of failing.  r = 0.5: the origin is stable (r < 1), a fixed point."""
    spec = SweepSpec(param="r", values=(0.5,), x0=(1.0, 1.0, 1.0), t_transient=5.0, t_end=10.0, h=0.005,
                     state="x", method="maxima", budget=200.0, window=50.0, members=2, tol=0.01,
                     model=str(lorenz.folder))
    (point,) = compute_batch(spec.to_dict(), spec.point_list())
    assert point["error"] is None and point["regime"] == "fixed point", point["error"] or point["label"]


def test_a_sweep_of_a_re_derived_model_is_not_resumed_with_the_old_points(lorenz, tmp_path):
    """The spec carries the model's manifest hash: the same arguments on a model folder re-derived
    in place (another description, so another manifest) are refused by name, not resumed."""
    import shutil

    import sympy as sp

    from derivation.codegen import build_system

    model = tmp_path / "model"
    shutil.copytree(lorenz.folder, model)
    spec = SweepSpec(param="r", values=(0.5,), x0=(1.0, 1.0, 1.0), t_transient=5.0, t_end=10.0, h=0.005,
                     state="x", method="maxima", budget=200.0, window=50.0, members=2, tol=0.01, model=str(model))
    with cf.ThreadPoolExecutor(max_workers=1) as ex:
        done = run_sweep(spec, tmp_path / "out", executor=ex, quiet=True)
    assert done.complete and done.spec.model_hash and spec.model_hash is None
    x, y, z, s, r, b = sp.symbols("x y z sigma r b")
    other = build_system([x, y, z], [s * (y - x), x * (r - z) - y, x * y - b * z], {s: 10.0, r: 28.0, b: 8 / 3},
                         "Lorenz, re-derived")
    shutil.rmtree(model)
    shutil.copytree(other.folder, model)
    with pytest.raises(ParameterError, match="another model .*re-derived since"):
        run_sweep(spec, tmp_path / "out", executor=cf.ThreadPoolExecutor(max_workers=1), quiet=True)
    with pytest.raises(ParameterError, match="model_hash=.*allowed: None or that hash"):
        run_sweep(done.spec, tmp_path / "out2", executor=cf.ThreadPoolExecutor(max_workers=1), quiet=True)
    (point,) = compute_batch(done.spec.to_dict(), done.spec.point_list())  # a worker with the other copy
    assert "not the sweep's" in point["error"], point["error"]
