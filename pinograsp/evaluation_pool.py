"""Both cores for one run: helper processes that evaluate part of every batch.

The swarm's and the seed search's batches (tens of candidates) are scored by Python code a
candidate (``docs/performance.md``), which one process runs on one core. A run with
``workers: 2`` (the default on a machine with two cores) starts one *helper*: a separate Python
process (``python -m pinograsp.evaluation_worker``) that builds the same evaluator from the same
configuration and, for every batch of at least :data:`MIN_SPLIT` candidates, scores every second
candidate while the run's own process scores the others. A candidate's evaluation does not
depend on the other candidates of its batch (the numeric IK draws its restarts per target), so
the results are the same as one process's, bit for bit (``tests/test_evaluation_pool.py``).
The contacts-first seed stage's own work is shared too (:data:`SHARED_TASKS`,
:meth:`~pinograsp.evaluation.GraspEvaluator.share`): its hand-free climbs in two lockstep parts
and its palm fits, each with its random draws made beforehand in the run's process, in the order
one process makes them, so that the seed grasp is the same as well (the README's box run's seed
stage 96.6 s with one worker, 75.5 s with two, ``docs/performance.md``, "Session 21").

How it behaves:

- The helper starts when the run starts and needs about two seconds to import its libraries;
  until it says it is ready (with the evaluator's bounds, which must equal the run's), batches
  are scored in one process. Helpers are kept for the next run of the same Python process (a
  notebook, a benchmark), which then finds them ready; they exit with it.
- Terminal signals do not reach a helper (it runs in its own session); it exits when the run's
  process closes its pipe, including when that process is killed.
- A helper that fails (it dies, its setup raises, it answers with an error) is dropped and its
  part of the batch scored in the run's process: nothing is lost and the results do not change;
  the run's ``result.json`` says so under ``timings.workers``.

The protocol: pickled tuples over the helper's stdin and stdout (its own stdout is sent to the
null device, so that no library's print can corrupt it).
"""

from __future__ import annotations

import atexit
import os
import pickle
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np

#: the smallest batch that is split between processes: below it the pipe and the waking of the
#: other process (0.3-0.4 ms on the development machine) cost more than half the batch
MIN_SPLIT = 24

#: the seed stage's work a helper may do besides scoring batches: a task's name -> its function
#: (``module:function``), called as ``function(evaluator, job)`` for each job of a chunk
#: (:meth:`~pinograsp.evaluation.GraspEvaluator.share`); each job's result depends on the job
#: alone (its random draws are part of it), so the results are the same in any process
SHARED_TASKS = {
    "hand_free_climbs": "pinograsp.hand_free:climbs_of_job",
    "palm_fit": "pinograsp.palm_fit:fit_of_job",
}


def run_task(evaluator, task: str, chunk: list) -> list:
    """The results of a chunk of a shared task's jobs (:data:`SHARED_TASKS`), run here."""
    from importlib import import_module

    if task not in SHARED_TASKS:
        raise ValueError(f"unknown shared task {task!r}; known: {sorted(SHARED_TASKS)}")
    module, name = SHARED_TASKS[task].split(":")
    function = getattr(import_module(module), name)
    return [function(evaluator, job) for job in chunk]


def write_message(fd: int, message: tuple) -> None:
    """One pickled message, length first, on a file descriptor."""
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        view = view[os.write(fd, view) :]


def read_message(fd: int) -> tuple:
    """The next message on a file descriptor (blocking; a process that polls its pipe instead
    slows the other one down on the development machine's two virtual cores).

    Raises:
        EOFError: the other side closed the pipe.
    """
    size = int.from_bytes(_read_exactly(fd, 8), "little")
    return pickle.loads(_read_exactly(fd, size))


def _read_exactly(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = os.read(fd, left)
        if not chunk:
            raise EOFError("the pipe was closed")
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


class HelperFailed(RuntimeError):
    """A helper process died, failed to set up, or answered with an error."""


def default_workers() -> int:
    """The processes a run uses when ``workers`` is not set: two, or one on a one-core machine."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, min(2, cores))


def evaluator_signature(evaluator) -> tuple:
    """What must be equal between the run's evaluator and a helper's (bounds, scales, checks)."""
    return (
        evaluator.n_variables,
        np.asarray(evaluator.lower).tobytes(),
        np.asarray(evaluator.upper).tobytes(),
        float(evaluator.floor),
        float(evaluator.torque_scale),
        evaluator.epsilon_solver,
        evaluator.planner is not None,
    )


class EvaluationHelper:
    """One helper process (see the module docstring); used by one evaluator at a time."""

    def __init__(self) -> None:
        package_root = str(Path(__file__).resolve().parents[1])
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(
            p for p in (package_root, env.get("PYTHONPATH")) if p
        )
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "pinograsp.evaluation_worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            env=env,
            start_new_session=True,  # Ctrl-C in the terminal is the run's to handle
        )
        self._ready = threading.Event()
        self._settled = threading.Event()  # the setup answered (ready or failed)
        self._signature: tuple | None = None
        self._error: str | None = None
        self._pending = False
        self._configured: Any = None
        self._setup_thread: threading.Thread | None = None
        #: attached to an evaluator (one evaluator at a time may use a helper)
        self.in_use = False

    # ------------------------------------------------------------------ state
    @property
    def alive(self) -> bool:
        return self._error is None and self._proc.poll() is None

    @property
    def error(self) -> str | None:
        return self._error

    def wait_ready(self, timeout: float) -> bool:
        """Wait up to ``timeout`` [s] for the setup to finish; True if it did."""
        self._settled.wait(timeout)
        return self._ready.is_set() and self.alive

    def ready(self, signature: tuple) -> bool:
        """True once set up with an evaluator of this ``signature`` (never blocks)."""
        if not self._ready.is_set() or not self.alive:
            return False
        if self._signature != signature:
            self._fail("its evaluator differs from the run's (bounds or checks)")
            return False
        return True

    # ------------------------------------------------------------------ protocol
    def _send(self, message: tuple) -> None:
        try:
            write_message(self._proc.stdin.fileno(), message)
        except (OSError, ValueError) as exc:
            self._fail(f"the pipe to it failed ({exc})")
            raise HelperFailed(self._error) from exc

    def _receive(self) -> tuple:
        try:
            message = read_message(self._proc.stdout.fileno())
        except (EOFError, OSError, pickle.UnpicklingError, ValueError) as exc:
            code = self._proc.poll()
            self._fail(f"it exited (code {code})" if code is not None else f"it broke ({exc})")
            raise HelperFailed(self._error) from exc
        if message[0] == "error":
            self._fail(message[1])
            raise HelperFailed(self._error)
        return message

    def configure(self, config_dump: dict, base_dir: str) -> None:
        """Set the helper up for a run (asynchronously: :meth:`ready` says when it is)."""
        key = (repr(config_dump), base_dir)
        if self._setup_thread is not None:
            self._setup_thread.join()  # one answer on the pipe at a time
        if key == self._configured and self._ready.is_set():
            return
        self._ready.clear()
        self._settled.clear()
        self._configured = key
        self._send(("setup", config_dump, base_dir))

        def wait_ready() -> None:
            try:
                message = self._receive()
            except HelperFailed:
                return
            finally:
                self._settled.set()
            self._signature = message[1]
            self._ready.set()

        self._setup_thread = threading.Thread(target=wait_ready, daemon=True)
        self._setup_thread.start()

    def submit(self, X: np.ndarray, details: bool, stop_early: bool) -> None:
        """Send candidates (N, n) to be scored; :meth:`collect` returns the answer."""
        self._send(("evaluate", np.ascontiguousarray(X), details, stop_early))
        self._pending = True

    def collect(self):
        """The answer to the last :meth:`submit`: (scores, the helper's stage timings)."""
        self._pending = False
        _, out, timings = self._receive()
        return out, timings

    def submit_task(self, task: str, chunk: list) -> None:
        """Send a chunk of a shared task's jobs (:data:`SHARED_TASKS`); :meth:`collect_task`
        returns their results."""
        self._send(("task", task, chunk))
        self._pending = True

    def collect_task(self) -> list:
        """The results of the last :meth:`submit_task`'s jobs, in order."""
        self._pending = False
        return self._receive()[1]

    def _fail(self, reason: str) -> None:
        if self._error is None:
            self._error = reason
        self.close()

    def close(self) -> None:
        """End the helper process."""
        try:
            if self._proc.stdin:
                self._proc.stdin.close()
        except OSError:
            pass
        if self._proc.poll() is None:
            try:
                self._proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()


_helpers: list[EvaluationHelper] = []
_lock = threading.Lock()


def helpers_for(
    workers: int, config_dump: dict, base_dir: str, reserve: bool = True
) -> list[EvaluationHelper]:
    """``workers - 1`` helpers set up (asynchronously) for a run; live free ones are reused.
    ``reserve``: mark them in use until the evaluator that gets them detaches them (False: only
    start and set them up, e.g. ahead of a run)."""
    with _lock:
        _helpers[:] = [h for h in _helpers if h.alive and not h._pending]
        free = [h for h in _helpers if not h.in_use]
        while len(free) < workers - 1:  # another evaluator (thread) may hold some
            free.append(EvaluationHelper())
            _helpers.append(free[-1])
        chosen = free[: workers - 1]
        for helper in chosen:
            helper.in_use = reserve
    for helper in chosen:
        try:
            helper.configure(config_dump, base_dir)
        except HelperFailed:
            pass
    return [h for h in chosen if h.alive]


def close_helpers() -> None:
    """End every helper process (also done at exit)."""
    with _lock:
        for helper in _helpers:
            helper.close()
        _helpers.clear()


atexit.register(close_helpers)


def split_batch(n: int, parts: int) -> list[np.ndarray]:
    """Indices of a batch of ``n`` split round robin into ``parts`` (the first is the run's)."""
    return [np.arange(k, n, parts) for k in range(parts)]
