"""Time the toolkit's RK4 runs against a hand-written numba RK4, CasADi's VM and scipy.

    python benchmarks/bench_simulate.py [--steps N] [--quick]

All variants integrate the same work: the paper case V0 = 0.002, k = 0.1, zero initial state,
h = 1e-3 (section 4), recording every 10 steps where the variant records.  Default length is the
paper's tau = 12,000 (12 M steps); ``--quick`` uses 10^6 steps.  See benchmarks/README.md.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "generated"
H = 1e-3
V0 = 0.002
K = 0.1
RECORD_EVERY = 10

# ---- names from the manifest (nothing hard-coded but the names themselves) ---------------------
MANIFEST = json.loads((GENERATED / "manifest.json").read_text())
_P = {n: i for i, n in enumerate(MANIFEST["parameters"])}
_S = {n: i for i, n in enumerate(MANIFEST["states"])}
NX, NP = len(_S), len(_P)

# parameter indices (module globals: numba freezes them as compile-time constants)
pa_I1, pa_I2, pa_I3 = _P["a_I1"], _P["a_I2"], _P["a_I3"]
pb_I1, pb_I2 = _P["b_I1"], _P["b_I2"]
pc_I1, pc_I2, pc_I3, pc_I4 = _P["c_I1"], _P["c_I2"], _P["c_I3"], _P["c_I4"]
pe_I1, pe_I2, pk_I = _P["e_I1"], _P["e_I2"], _P["k_I"]
pa_II1, pa_II2, pa_II3 = _P["a_II1"], _P["a_II2"], _P["a_II3"]
pb_II1, pb_II2 = _P["b_II1"], _P["b_II2"]
pc_II1, pc_II2, pc_II3, pc_II4 = _P["c_II1"], _P["c_II2"], _P["c_II3"], _P["c_II4"]
pd_II1, pd_II2 = _P["d_II1"], _P["d_II2"]
pe_II1, pe_II2, pk_II = _P["e_II1"], _P["e_II2"], _P["k_II"]
pf_g, pmu0, palpha, pbeta, peps = _P["f_g"], _P["mu0"], _P["alpha"], _P["beta"], _P["eps"]
pV_I0, pV_II0 = _P["V_I0"], _P["V_II0"]
# state indices
sX_I1, sY_I1, sphi_I, sX_I2 = _S["X_I1"], _S["Y_I1"], _S["phi_I"], _S["X_I2"]
sX_II1, sY_II1, sphi_II, sX_II2 = _S["X_II1"], _S["Y_II1"], _S["phi_II"], _S["X_II2"]
sdX_I1, sdY_I1, sdphi_I, sdX_I2 = _S["dX_I1"], _S["dY_I1"], _S["dphi_I"], _S["dX_I2"]
sdX_II1, sdY_II1, sdphi_II, sdX_II2 = _S["dX_II1"], _S["dY_II1"], _S["dphi_II"], _S["dX_II2"]
POSITIONS = [_S[n] for n in MANIFEST["states"][:MANIFEST["n_positions"]]]


def paper_vector() -> np.ndarray:
    """Manifest defaults with V0 and k set, in manifest order."""
    d = dict(MANIFEST["defaults"])
    d["V_I0"] = d["V_II0"] = V0
    d["k_I"] = d["k_II"] = K
    return np.array([d[n] for n in MANIFEST["parameters"]], dtype=float)


# ---- hand-written numba RK4 (from generated/equations.md) --------------------------------------
def _build_numba():
    from numba import njit

    @njit(fastmath=False, cache=False, inline="always")
    def friction(N, v, p):
        """(N F(v) tanh^3(N/eps)) if N > 0 else 0, eqs. 35-38; v = V0 - dX_2 (belt-relative)."""
        if not (0.0 < N):
            return 0.0
        F = (p[pbeta] * (v * (v * v)) - p[palpha] * v) + p[pmu0] * math.tanh(v / p[peps])
        t = math.tanh(N / p[peps])
        return (N * F) * (t * (t * t))

    @njit(fastmath=False, cache=False)
    def rhs(x, p, dx):
        # kinematics
        dx[sX_I1] = x[sdX_I1]; dx[sY_I1] = x[sdY_I1]; dx[sphi_I] = x[sdphi_I]; dx[sX_I2] = x[sdX_I2]
        dx[sX_II1] = x[sdX_II1]; dx[sY_II1] = x[sdY_II1]; dx[sphi_II] = x[sdphi_II]
        dx[sX_II2] = x[sdX_II2]
        XI1, YI1, fI, XI2 = x[sX_I1], x[sY_I1], x[sphi_I], x[sX_I2]
        XII1, YII1, fII, XII2 = x[sX_II1], x[sY_II1], x[sphi_II], x[sX_II2]
        # subsystem I
        dx[sdX_I1] = (XI2 * p[pa_I3] - XI1 * p[pa_I1]) - p[pa_I2] * fI
        dx[sdY_I1] = (p[pb_I2] * fI - YI1 * p[pb_I1]) - p[pf_g]
        dx[sdphi_I] = (((XI2 * p[pc_I4] - XI1 * p[pc_I1]) + YI1 * p[pc_I2]) + p[pk_I] * fII) \
            - fI * (p[pc_I3] + p[pk_I])
        NI = (p[pe_I2] * fI - YI1 * p[pe_I1]) + p[pf_g]
        dx[sdX_I2] = ((XI1 - XI2) + fI) + friction(NI, p[pV_I0] - x[sdX_I2], p)
        # subsystem II
        dx[sdX_II1] = (XII2 * p[pa_II3] - XII1 * p[pa_II1]) - p[pa_II2] * fII
        dx[sdY_II1] = (p[pb_II2] * fII - YII1 * p[pb_II1]) - p[pf_g]
        dx[sdphi_II] = (((XII2 * p[pc_II4] - XII1 * p[pc_II1]) + YII1 * p[pc_II2]) + p[pk_II] * fI) \
            - fII * (p[pc_II3] + p[pk_II])
        NII = (p[pe_II2] * fII - YII1 * p[pe_II1]) + p[pf_g]
        dx[sdX_II2] = ((XII1 * p[pd_II1] - XII2 * p[pd_II1]) + p[pd_II2] * fII) \
            + friction(NII, p[pV_II0] - x[sdX_II2], p)

    @njit(fastmath=False, cache=False)
    def run(x, p, h, nsteps, every, out):
        """nsteps RK4 steps from x (in place), out[k] = state after k*every steps (out[0] = x0)."""
        n = x.shape[0]
        k1 = np.empty(n); k2 = np.empty(n); k3 = np.empty(n); k4 = np.empty(n); y = np.empty(n)
        h2 = h / 2.0
        h6 = h / 6.0
        out[0, :] = x
        k = 1
        for s in range(1, nsteps + 1):
            rhs(x, p, k1)
            for i in range(n):
                y[i] = x[i] + h2 * k1[i]
            rhs(y, p, k2)
            for i in range(n):
                y[i] = x[i] + h2 * k2[i]
            rhs(y, p, k3)
            for i in range(n):
                y[i] = x[i] + h * k3[i]
            rhs(y, p, k4)
            for i in range(n):
                x[i] = x[i] + h6 * (((k1[i] + 2.0 * k2[i]) + 2.0 * k3[i]) + k4[i])
            if s % every == 0:
                out[k, :] = x
                k += 1
        return k

    return rhs, run


# ---- helpers -------------------------------------------------------------------------------------
def best_of(fn, repeat: int) -> tuple[float, float]:
    """(best wall time by perf_counter, best CPU time of this process by process_time)."""
    wall = cpu = math.inf
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def lanes_records(lib: Path, P: np.ndarray, nsteps: int) -> np.ndarray:
    """(lanes, nsteps + 1, NX): every step of ``stickslip_run_lanes`` of the library ``lib`` from
    the zero state, parameters P (NP, lanes)."""
    import ctypes

    fn = ctypes.CDLL(str(lib)).stickslip_run_lanes
    fn.restype = ctypes.c_longlong
    W = P.shape[1]
    X, status = np.zeros((NX, W)), np.zeros(W, dtype=np.int64)
    out = np.zeros((W, nsteps + 1, NX))
    ptr, ll = ctypes.c_void_p, ctypes.c_longlong
    if fn(ptr(X.ctypes.data), ptr(np.ascontiguousarray(P).ctypes.data), ctypes.c_double(H), ll(nsteps), ll(0),
          ll(1), ptr(out.ctypes.data), ll(out[0].size), ll(W), ptr(status.ctypes.data)):
        raise RuntimeError("lanes run diverged")
    return out


MEMORY_CHILD = textwrap.dedent("""
    import json, re, resource, sys, time, tracemalloc
    import numpy as np
    from stickslip.params import Parameters
    from stickslip.runs import simulate
    from stickslip.system import System

    def status(key):  # kB -> bytes
        return int(re.search(key + r":\\s+(\\d+)", open("/proc/self/status").read()).group(1)) * 1024

    system = System.load()
    params = Parameters.paper(V0={V0}, k={K})
    if {B} > 1:  # a batch of B members (one block of lanes per core)
        params = [params] * {B}
    simulate(system, params, t_end=10 * {H}, h={H}, record_every={E}, quiet=True)  # warm: load, compile
    try:  # reset the RSS high-water mark (Linux >= 4.0) so the peak below is this run's own
        open("/proc/self/clear_refs", "w").write("5")
        method = "VmHWM after clear_refs=5, minus VmRSS before"
        base = status("VmRSS")
    except OSError:
        method = "ru_maxrss after minus ru_maxrss before"
        base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    t0 = time.perf_counter()
    tr = simulate(system, params, t_end={STEPS} * {H}, h={H}, record_every={E}, quiet=True)
    dt = time.perf_counter() - t0
    try:
        peak = status("VmHWM")
    except OSError:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    del tr
    tracemalloc.start()  # second opinion: peak of traced (numpy) allocations during a run
    cur0 = tracemalloc.get_traced_memory()[0]
    tr = simulate(system, params, t_end={STEPS} * {H}, h={H}, record_every={E}, quiet=True)
    tm_peak = tracemalloc.get_traced_memory()[1] - cur0
    tracemalloc.stop()
    trs = tr if isinstance(tr, list) else [tr]
    print(json.dumps(dict(base=base, peak=peak, tm_peak=tm_peak, method=method, x_bytes=sum(m.x.nbytes for m in trs),
                          t_bytes=trs[0].t.nbytes, seconds=dt, samples=len(trs[0]))))
""")


def memory_check(steps: int, batch: int = 1) -> dict:
    """Peak RSS growth of one toolkit run (``batch`` = 1) or batch, in a fresh process; ``x_bytes``
    sums the members' records (a batch's members share one ``t``)."""
    code = MEMORY_CHILD.format(V0=V0, K=K, H=H, E=RECORD_EVERY, STEPS=steps, B=batch)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def machine() -> str:
    model = "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, nproc={os.cpu_count()}, {platform.python_implementation()} {platform.python_version()}"


def loadavg() -> str:
    """1-minute load average: other work on the machine skews every timing below."""
    try:
        return Path("/proc/loadavg").read_text().split()[0]
    except OSError:
        return "?"


# ---- main ----------------------------------------------------------------------------------------
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=None, help="steps for the long runs (default 12,000,000)")
    ap.add_argument("--quick", action="store_true", help="10^6 steps instead of the paper's 12 M")
    ap.add_argument("--vm-steps", type=int, default=100_000, help="steps for CasADi's VM (fold)")
    ap.add_argument("--scipy-tau", type=float, default=100.0, help="tau span for scipy solve_ivp")
    ap.add_argument("--batch", type=int, default=8, help="batch size on one core (one block of lanes)")
    ap.add_argument("--batch-all", type=int, default=16, help="batch size filling every core")
    ap.add_argument("--no-memory", action="store_true", help="skip the peak-memory subprocess")
    args = ap.parse_args(argv)
    steps = args.steps or (1_000_000 if args.quick else 12_000_000)
    long_repeat = 3 if steps <= 12_000_000 else 1
    t_end = steps * H

    import casadi as ca
    import numba
    import scipy
    from scipy.integrate import solve_ivp

    from stickslip.params import Parameters
    from stickslip.runs import simulate
    from stickslip.system import System

    print(f"# stickslip RK4 benchmark: V0={V0}, k={K}, x0=0, h={H}, {steps:,} steps (tau={t_end:g}), "
          f"record every {RECORD_EVERY}")
    print(f"# {machine()}; numpy {np.__version__}, numba {numba.__version__}, casadi {ca.__version__}, "
          f"scipy {scipy.__version__}; {time.strftime('%Y-%m-%d %H:%M')}; load average {loadavg()}")

    system = System.load()
    params = Parameters.paper(V0=V0, k=K)
    p = paper_vector()
    if not np.array_equal(p, system.check_parameters(params)):
        raise SystemExit("manifest-built parameter vector differs from Parameters.paper(V0, k)")
    print(f"# toolkit: {system!r}")
    from stickslip.compiler import LANES_FLAGS, vector_width

    print(f"# CPU vector width for the lanes kernel: {vector_width() or 'none (plain loop)'}"
          f"{' bits' if vector_width() else ''}; lanes = {system.lanes}; native flags: {' '.join(LANES_FLAGS)}")

    # 3. numba baseline (warm the JIT first)
    nb_rhs, nb_run = _build_numba()
    t0 = time.perf_counter()
    nb_run(np.zeros(NX), p, H, 20, RECORD_EVERY, np.empty((3, NX)))
    jit_s = time.perf_counter() - t0

    def numba_full():
        out = np.empty((steps // RECORD_EVERY + 1, NX))
        nb_run(np.zeros(NX), p, H, steps, RECORD_EVERY, out)
        return out

    # 1. toolkit single run (warm: library load / compile outside the timing).  Interleaved with
    # the numba runs (A B A B ...), best of each, so that load from other processes hits both alike.
    simulate(system, params, t_end=10 * H, h=H, record_every=RECORD_EVERY, quiet=True)

    def single():
        simulate(system, params, t_end=t_end, h=H, record_every=RECORD_EVERY, quiet=True)

    t_numba = t_single = c_numba = c_single = math.inf
    for _ in range(long_repeat):
        w, c = best_of(numba_full, 1)
        t_numba, c_numba = min(t_numba, w / steps), min(c_numba, c / steps)
        w, c = best_of(single, 1)
        t_single, c_single = min(t_single, w / steps), min(c_single, c / steps)

    # 2. toolkit batch: per-trajectory time
    B = args.batch
    batch_params = [params] * B
    batch_repeat = 1 if steps >= 12_000_000 else 3
    simulate(system, batch_params[:2], t_end=10 * H, h=H, record_every=RECORD_EVERY, quiet=True)
    t_batch, c_batch = best_of(lambda: simulate(system, batch_params, t_end=t_end, h=H, record_every=RECORD_EVERY,
                                       quiet=True), batch_repeat)
    t_batch /= steps * B
    c_batch /= steps * B  # CPU time summed over threads, per trajectory: SIMD efficiency, not throughput
    B2 = args.batch_all
    t_all, c_all = best_of(lambda: simulate(system, [params] * B2, t_end=t_end, h=H, record_every=RECORD_EVERY,
                                            quiet=True), batch_repeat)
    t_all /= steps * B2
    c_all /= steps * B2

    # 4. CasADi virtual machine, fold(N) of the serialised rk4_step
    step_vm = ca.Function.load(str(GENERATED / "rk4_step.casadi"))
    n_vm = args.vm_steps
    folded = step_vm.fold(n_vm)
    x_vm = None

    def vm():
        nonlocal x_vm
        x_vm = np.asarray(folded(np.zeros(NX), p, H)).ravel()

    t_vm, c_vm = best_of(vm, 3)
    t_vm, c_vm = t_vm / n_vm, c_vm / n_vm

    # 5. scipy solve_ivp RK45 rtol 1e-6 with the numba rhs
    def f_ivp(t, x, _dx=np.empty(NX)):
        nb_rhs(x, p, _dx)
        return _dx.copy()

    f_ivp(0.0, np.zeros(NX))
    sol = None

    def ivp():
        nonlocal sol
        sol = solve_ivp(f_ivp, (0.0, args.scipy_tau), np.zeros(NX), method="RK45", rtol=1e-6)

    t_ivp, c_ivp = best_of(ivp, 3)
    t_ivp, c_ivp = t_ivp / args.scipy_tau * H, c_ivp / args.scipy_tau * H  # s per h=1e-3 step equivalent

    lanes = getattr(system, "lanes", "?")
    rows = [  # (name, wall s/step, CPU s/step or None, note)
        ("hand-written numba RK4 (baseline)", t_numba, c_numba,
         f"{steps:,} steps, best of {long_repeat}, interleaved"),
        ("toolkit simulate(), single run", t_single, c_single,
         f"{steps:,} steps, best of {long_repeat}, interleaved"),
        (f"toolkit simulate(), batch of {B} (per trajectory)", t_batch, c_batch,
         f"{B} x {steps:,} steps, best of {batch_repeat}; lanes={lanes}, threads on {os.cpu_count()} CPUs; "
         "CPU = summed over threads"),
        (f"toolkit simulate(), batch of {B2} (per trajectory)", t_all, c_all,
         f"{B2} x {steps:,} steps, best of {batch_repeat}; blocks of {lanes} lanes on {os.cpu_count()} CPUs"),
        ("CasADi VM, rk4_step.fold(N)", t_vm, c_vm, f"{n_vm:,} steps, best of 3, extrapolated"),
        ("scipy solve_ivp RK45 rtol=1e-6 (numba rhs)", t_ivp, c_ivp,
         f"tau 0..{args.scipy_tau:g}: {sol.nfev:,} rhs calls, {sol.t.size - 1:,} steps; best of 3, per tau/1e-3"),
    ]

    print()
    print("| variant | ns per step | vs numba (numba_time / time) | CPU ns per step | vs numba, CPU time "
          "| notes |")
    print("|---|---:|---:|---:|---:|---|")
    for name, w, c, note in rows:
        cpu = f"{c * 1e9:,.0f} | {c_numba / c:.2f}"
        print(f"| {name} | {w * 1e9:,.0f} | {t_numba / w:.2f} | {cpu} | {note} |")
    print(f"\n(numba JIT warm-up, not timed: {jit_s:.2f} s; toolkit single run {t_single * steps:.2f} s, "
          f"numba {t_numba * steps:.2f} s, batch {t_batch * steps * B:.2f} s)")
    print(f"numba baseline: {t_numba * 1e9:,.0f} ns per step wall, {c_numba * 1e9:,.0f} ns CPU "
          f"(compare machines by this)")

    # agreement: toolkit vs numba over the first 10^5 steps, every step recorded
    n_cmp = 100_000
    tr = simulate(system, params, t_end=n_cmp * H, h=H, record_every=1, quiet=True)
    ref = np.empty((n_cmp + 1, NX))
    nb_run(np.zeros(NX), p, H, n_cmp, 1, ref)
    diff = np.abs(tr.x - ref)
    maxdiff = float(diff.max())
    first_bad = np.flatnonzero(diff.max(axis=1) > 0)
    scale = float(np.abs(ref).max())
    print(f"\nagreement toolkit vs numba, first {n_cmp:,} steps (every step): max |dx| = {maxdiff:.3e} "
          f"(max |x| = {scale:.3e}); first differing step: "
          f"{int(first_bad[0]) if first_bad.size else 'none (bit-identical)'}")
    trb = simulate(system, [params] * B, t_end=n_cmp * H, h=H, record_every=1, quiet=True)
    db = np.abs(np.stack([m.x for m in trb]) - ref[None])
    per_step = db.max(axis=(0, 2))
    nz = np.flatnonzero(per_step > 0)
    print(f"agreement toolkit batch of {B} vs numba, same {n_cmp:,} steps: max |dx| = {db.max():.3e}; "
          f"first differing step: {int(nz[0]) if nz.size else 'none (bit-identical)'}; "
          f"max |dx| over the first 1,000 steps {per_step[:1001].max():.3e}")
    del trb, db
    from stickslip.compiler import IF_CONVERT_FLAGS, build_library

    before = tuple(f for f in LANES_FLAGS if f not in IF_CONVERT_FLAGS)  # the flags before issue 21
    if before != LANES_FLAGS and system.batched:
        P = np.repeat(p[:, None], system.lanes, axis=1)
        new = lanes_records(build_library(system.source, LANES_FLAGS), P, n_cmp)
        old = lanes_records(build_library(system.source, before), P, n_cmp)
        print(f"lanes library with {' '.join(IF_CONVERT_FLAGS)} against without, same {n_cmp:,} steps: "
              f"bit-identical: {'yes' if np.array_equal(new, old) else 'no'}; max |dx| = {np.abs(new - old).max():.3e}")
        del new, old
    if x_vm is not None:
        ref_vm = np.empty((2, NX))
        xv = np.zeros(NX)
        nb_run(xv, p, H, n_vm, n_vm, ref_vm)
        print(f"agreement CasADi VM vs numba after {n_vm:,} steps: max |dx| = {np.abs(x_vm - xv).max():.3e}")

    # memory: a full-length toolkit run, and batches, each in a fresh process
    mem = {}
    if not args.no_memory:
        for members in (1, B, B2):
            m = memory_check(steps, members)
            rec = m["x_bytes"] + m["t_bytes"]
            extra = m["peak"] - m["base"]
            mem[members] = extra / rec
            print(f"\nmemory, {'single run' if members == 1 else f'batch of {members}'} of {steps:,} steps recording "
                  f"every {RECORD_EVERY} (fresh process): peak RSS growth {extra / 2**20:,.1f} MiB over "
                  f"{rec / 2**20:,.1f} MiB recorded (x {m['x_bytes'] / 2**20:,.1f} + t {m['t_bytes'] / 2**20:,.1f}) "
                  f"= {mem[members]:.3f}x [{m['method']}]; tracemalloc peak of numpy allocations "
                  f"{m['tm_peak'] / 2**20:,.1f} MiB = {m['tm_peak'] / rec:.3f}x")

    print(f"\n(load average at the end: {loadavg()} on {os.cpu_count()} CPUs)")

    # targets (issue 13)
    r_single = t_numba / t_single
    r_batch = t_numba / t_batch
    r_all = t_numba / t_all

    def verdict(ok: bool) -> str:
        return "MET" if ok else "NOT MET"

    # issue 13's targets (AVX-512), issue 21's on AVX2
    t1, t8, t16 = (1.4, 3.0, 5.5) if vector_width() == 256 else (1.3, 4.5, 8.0)
    print(f"\ntargets ({'AVX2, issue 21' if vector_width() == 256 else 'issue 13'}):")
    print(f"  single run >= {t1}x numba speed: {r_single:.2f}x -> {verdict(r_single >= t1)} "
          f"(by CPU time: {c_numba / c_single:.2f}x)")
    print(f"  batch of {B} (one core) per trajectory >= {t8}x numba single: {r_batch:.2f}x -> "
          f"{verdict(r_batch >= t8)} (by CPU time per trajectory, threads summed: {c_numba / c_batch:.2f}x)")
    print(f"  batch of {B2} (all {os.cpu_count()} cores) throughput >= {t16}x numba single: {r_all:.2f}x -> "
          f"{verdict(r_all >= t16)} (by CPU time per trajectory: {c_numba / c_all:.2f}x, times {os.cpu_count()} "
          f"cores if idle: {os.cpu_count() * c_numba / c_all:.2f}x)")
    for members, ratio in mem.items():
        print(f"  peak memory <= 1.1x recorded, {'single run' if members == 1 else f'batch of {members}'}: "
              f"{ratio:.3f}x -> {verdict(ratio <= 1.1)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
