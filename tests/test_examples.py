"""Each example runs, with a tiny duration, as a smoke test."""

import importlib.util
import os

import numpy as np

EXAMPLES = os.path.join(os.path.dirname(os.path.dirname(__file__)), "examples")


def load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(EXAMPLES, name))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_drive_open_loop(capsys):
    module = load("drive_open_loop.py")
    assert module.main(["--duration", "0.3", "--torque", "0.2", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "contact" in out and "ideal" in out
    # Equal torques from rest: straight ahead, a = 2 τ / (r m̄) = 0.762 m/s².
    result = module.simulate(plant="ideal", duration=0.3, torque=[0.2, 0.2])
    a = 2 * 0.2 / 0.05 / 10.5
    np.testing.assert_allclose(result["q"][-1], [0.5 * a * 0.3**2, 0, 0], atol=1e-6)
