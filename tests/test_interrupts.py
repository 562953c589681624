"""Signals as interrupts: SIGTERM like Ctrl-C, the request remembered, a second signal ignored."""

import os
import signal

import pytest

from pinograsp import interrupts


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_raises_keyboard_interrupt_and_is_remembered(signum):
    with interrupts.signals_as_interrupts():
        assert not interrupts.requested()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signum)
            for _ in range(10_000):  # the handler runs between bytecodes
                pass
        assert interrupts.requested()
        with pytest.raises(KeyboardInterrupt):
            interrupts.raise_if_requested()
        # a second signal while the first is being handled is ignored (nothing half-written)
        os.kill(os.getpid(), signum)
        for _ in range(10_000):
            pass
    assert signal.getsignal(signal.SIGTERM) is not interrupts._handler  # restored


def test_a_swallowed_interrupt_is_raised_again():
    with interrupts.signals_as_interrupts():
        try:  # what a C library that catches the exception does
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(10_000):
                pass
        except KeyboardInterrupt:
            pass
        with pytest.raises(KeyboardInterrupt):
            interrupts.raise_if_requested()


def test_the_request_ends_with_the_block():
    """A request seen inside the block does not leak into later code (a refinement run outside
    any block must not raise it again)."""
    with interrupts.signals_as_interrupts():
        try:
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(10_000):
                pass
        except KeyboardInterrupt:
            pass
        assert interrupts.requested()
    assert not interrupts.requested()
    interrupts.raise_if_requested()  # nothing to raise


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_signals_as_requests_record_without_raising(signum):
    with interrupts.signals_as_requests():
        os.kill(os.getpid(), signum)
        for _ in range(10_000):  # the handler runs between bytecodes: nothing raised
            pass
        assert interrupts.requested()
    assert not interrupts.requested()  # the request belonged to the block
    assert signal.getsignal(signum) is not interrupts._record  # restored
