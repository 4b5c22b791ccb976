"""Issue 21: reproduce states what each task cost in CPU seconds, measured in the worker that ran
it, and per decided label."""
from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor

from stickslip.paper.report import _costs
from stickslip.paper.schedule import Scheduler


def _busy(seconds: float) -> str:
    end = time.process_time() + seconds
    while time.process_time() < end:
        pass
    return "busy"


def _idle(seconds: float) -> str:
    time.sleep(seconds)
    return "idle"


def test_the_scheduler_measures_each_tasks_cpu_in_its_worker():
    """A task that sleeps costs no CPU, one that spins costs what it spun (process CPU time of the
    worker, not wall time, so another load on the machine does not change it)."""
    with ProcessPoolExecutor(1) as pool, Scheduler(pool, workers=1) as sched:
        sched.push(0, 1.0, ("idle",), _idle, 0.4)
        sched.push(0, 1.0, ("busy",), _busy, 0.3)
        results = sched.drain(lambda tag, r: None)
    assert results == {("idle",): "idle", ("busy",): "busy"}
    assert sched.cpu["('idle',)"] < 0.1
    assert 0.3 <= sched.cpu["('busy',)"] < 1.0


def test_the_cost_table_adds_up_per_kind_and_per_decided_label():
    s = {"task_cpu": {"('decided', 0.002, 0.1, 0.0)": 10.0, "('decided', 0.05, 0.1, 0.0)": 30.0,
                      "('attractors', 0.002, 'generic')": 16.0, "('verify',)": 5.0},
         "main_cpu_seconds": 3.0, "seconds": 40.0}
    text = "\n".join(_costs(s, {"atlas_n": 8}))
    assert "64 s in all, 3 s of it in the main process" in text
    assert "| decided | 2 | 40.0 | 30.0 | 2 | 20.0 |" in text
    assert "| attractors | 1 | 16.0 | 16.0 | 8 | 2.0 |" in text
    assert "| verify | 1 | 5.0 | 5.0 | — | — |" in text
    assert _costs({"seconds": 1.0}, {}) == []  # a summary from before the costs were measured
