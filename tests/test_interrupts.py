"""Signals held while a pool or a cluster runs: raised only where the loop
that waits for runs looks (drake_wmr.interrupts)."""

import os
import signal
import threading

import pytest

from drake_wmr.interrupts import HeldInterrupts


@pytest.fixture(autouse=True)
def _python_sigint_handler():
    """Python's own SIGINT handler during each test, whatever pytest was
    started with: a shell starts a background job with SIGINT ignored, and
    Python then leaves it ignored (SIG_IGN, which is not held, by design)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_a_signal_is_held_until_check_and_a_second_one_is_dropped():
    with HeldInterrupts() as held:
        os.kill(os.getpid(), signal.SIGINT)  # the handler runs before this returns
        assert held.pending
        with pytest.raises(KeyboardInterrupt):
            held.check()
        assert not held.pending
        held.check()  # nothing held: nothing raised
        os.kill(os.getpid(), signal.SIGINT)  # a second Ctrl-C while stopping
    # Dropped at the end (one was raised already); the handler is back.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_signal_held_at_the_end_is_raised_there_unless_something_else_is():
    with pytest.raises(KeyboardInterrupt):
        with HeldInterrupts():
            os.kill(os.getpid(), signal.SIGINT)
    with pytest.raises(ValueError):  # already leaving with an error: that one
        with HeldInterrupts():
            os.kill(os.getpid(), signal.SIGINT)
            raise ValueError("what went wrong")
    held = HeldInterrupts().hold()
    os.kill(os.getpid(), signal.SIGINT)
    assert held.release() is True  # release() says so instead of raising


def test_a_signal_left_to_the_system_is_not_held():
    previous = signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        with HeldInterrupts():
            assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
            assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_outside_the_main_thread_nothing_is_held():
    seen = []

    def hold():
        with HeldInterrupts() as held:
            seen.append(signal.getsignal(signal.SIGINT))
            held.check()

    thread = threading.Thread(target=hold)
    thread.start()
    thread.join()
    assert seen == [signal.default_int_handler]


def test_holding_twice_then_releasing_gives_the_first_handler_back():
    # A second hold() while holding must not take the holder's own handler
    # for the one to give back (which would leave SIGINT held for good).
    original = signal.getsignal(signal.SIGINT)
    held = HeldInterrupts().hold()
    held.hold()
    assert held.release() is False
    assert signal.getsignal(signal.SIGINT) is original
