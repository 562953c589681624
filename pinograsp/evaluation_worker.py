"""The helper process of :mod:`pinograsp.evaluation_pool`: ``python -m pinograsp.evaluation_worker``.

It reads length-prefixed pickled messages on its standard input and answers on a copy of its
standard output (the real one points at /dev/null, so that a library's print cannot reach the
protocol): ``("setup", config dump, base dir)`` builds the run's evaluator from its configuration
and answers ``("ready", signature)``; ``("evaluate", X, details, stop_early)`` scores a share of a
batch in one thread and answers ``("result", results, timings)``; ``("task", name, jobs)`` runs a chunk of
the seed stage's shared work (:data:`~pinograsp.evaluation_pool.SHARED_TASKS`) and answers
``("task_result", results)``; any failure answers
``("error", text)`` and the run's process decides. It ignores Ctrl-C (the run's process ends it)
and ends at end of input. It sits above the runs' setup, so the evaluator's own module need not
import the configuration.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .config import validate_run_config
from .evaluation_pool import evaluator_signature, read_message, run_task, write_message
from .setup import build_setup


def _worker_main() -> None:  # pragma: no cover - runs in the helper process (tested end to end)
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    inbox = sys.stdin.fileno()
    outbox = os.dup(sys.stdout.fileno())
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, sys.stdout.fileno())  # a library's print must not reach the protocol

    def send(message: tuple) -> None:
        write_message(outbox, message)

    evaluator = None
    while True:
        try:
            message = read_message(inbox)
        except (EOFError, OSError):
            return
        try:
            if message[0] == "setup":
                config = validate_run_config(message[1])
                evaluator = build_setup(config, Path(message[2])).evaluator
                evaluator.threads = 1
                send(("ready", evaluator_signature(evaluator)))
            elif message[0] == "evaluate":
                if evaluator is None:
                    raise RuntimeError("evaluate before setup")
                _, X, details, stop_early = message
                before = dict(evaluator.timings)
                out = evaluator._run_local(X, details, stop_early, threads=1)
                timings = {
                    k: v - before.get(k, 0) for k, v in evaluator.timings.items()
                }
                send(("result", out, timings))
            elif message[0] == "task":
                if evaluator is None:
                    raise RuntimeError("task before setup")
                send(("task_result", run_task(evaluator, message[1], message[2])))
            else:
                raise RuntimeError(f"unknown message {message[0]!r}")
        except Exception as exc:  # noqa: BLE001 - the run's process decides what to do
            send(("error", f"{type(exc).__name__}: {exc}"))


if __name__ == "__main__":  # pragma: no cover
    _worker_main()
