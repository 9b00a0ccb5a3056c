"""Shared test set-up: headless plotting, repository root on sys.path-free imports."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import signal  # noqa: E402

import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _signal_handlers_are_given_back():
    """A test (and the code it runs in this process) leaves SIGINT's and
    SIGTERM's handlers as it found them: a handler left behind (a held
    interrupt never released) would make later tests' Ctrl-C do nothing."""
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    after = {s: signal.getsignal(s) for s in before}
    for s in before:
        signal.signal(s, before[s])  # the next test starts clean either way
    assert after == before, f"signal handlers left changed: {before} -> {after}"
