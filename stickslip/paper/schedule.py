"""A priority queue of tasks over an Executor: work unlocked by a finished task can go first."""
from __future__ import annotations

import concurrent.futures as cf
import heapq
import os
import sys
import time
from collections.abc import Callable

from ..support import check_integer, process_pool


def _timed(fn: Callable, *args):
    """``fn(*args)`` in the worker, with the CPU seconds it took there (all of the worker's threads)."""
    c0 = time.process_time()
    return fn(*args), time.process_time() - c0


class Scheduler:
    """Tasks ``(priority, expected cost, tag, fn, args)``; at most ``workers + 1`` in flight.

    Lower priority runs first; among equals the most expensive first.  Use as a context manager:
    an own process pool (workers die with the parent) is shut down on exit, errors included."""

    def __init__(self, executor: cf.Executor | None = None, workers: int | None = None) -> None:
        self.workers = check_integer("workers", workers, low=1) if workers is not None else min(2, os.cpu_count() or 1)
        self.own = executor is None
        self.executor = executor or process_pool(self.workers)
        self.queue: list = []
        self.running: dict = {}
        self.results: dict = {}
        self.timeline: dict = {}
        self.cpu: dict = {}  # CPU seconds by task tag (str), measured in the worker that ran it
        self._order = 0
        self._t0 = time.perf_counter()

    def __enter__(self) -> Scheduler:
        return self

    def __exit__(self, *exc) -> None:
        if self.own:
            self.executor.shutdown(wait=True, cancel_futures=True)

    def push(self, priority: int, cost: float, tag: tuple, fn: Callable, *args) -> None:
        self._order += 1
        heapq.heappush(self.queue, (priority, -cost, self._order, tag, fn, args))

    def _fill(self) -> None:
        while self.queue and len(self.running) < self.workers + 1:
            _, _, _, tag, fn, args = heapq.heappop(self.queue)
            self.running[self.executor.submit(_timed, fn, *args)] = tag

    def start(self) -> None:
        """Submit the first tasks (the caller may then work in the meantime)."""
        self._fill()

    def mark(self, name: str) -> None:
        """Note in the timeline that ``name`` finished now (seconds since the start)."""
        self.timeline[name] = round(time.perf_counter() - self._t0, 2)
        if os.environ.get("STICKSLIP_TIMELINE"):
            print(f"[{self.timeline[name]:7.2f} s] {name}", file=sys.stderr)

    def drain(self, on_result: Callable[[tuple, object], None], bar=None) -> dict:
        """Run until no task is left; ``on_result(tag, result)`` may push more.  Returns results by tag."""
        self._fill()
        while self.running:
            done, _ = cf.wait(list(self.running), return_when=cf.FIRST_COMPLETED)
            for f in done:
                tag = self.running.pop(f)
                self.results[tag], self.cpu[str(tag)] = f.result()
                self.mark(str(tag))
                if bar is not None:
                    bar.update(1)
                on_result(tag, self.results[tag])
            self._fill()
            if bar is not None:  # tasks a result unlocked beyond the first count (e.g. a probe's perturbed start)
                bar.total = max(bar.total, len(self.results) + len(self.running) + len(self.queue))
        return self.results
