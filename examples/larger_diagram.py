"""Compose the tracking loop into a larger diagram of your own.

    python examples/larger_diagram.py [--duration S] [--noise STD]

Two robots in one Diagram, each with its own controller (TSMC and BEL-TSMC)
from ``add_tracking_loop``, and a system of the user's own in the loop: the
BEL-TSMC robot's velocity measurement passes through a noisy sensor
(``RandomSource`` plus an ``Adder``) before its controller sees it. Prints how
closely each robot tracks the paper's circle.
"""

import argparse

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    Gain,
    LogVectorOutput,
    RandomSource,
)

from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import add_tracking_loop


def simulate(*, duration: float = 4.0, noise: float = 0.01, seed: int = 7) -> dict:
    """Run both robots; return the final position error of each [m]."""
    scenario = load_scenario("paper").with_plant("ideal")
    builder = DiagramBuilder()
    clean = add_tracking_loop(builder, scenario, "TSMC", name="clean")
    noisy = add_tracking_loop(builder, scenario, "BEL-TSMC", name="noisy")
    # Re-route the second robot's V through a sensor with white noise.
    sensor = builder.AddNamedSystem("velocity_sensor", Adder(2, 2))
    source = builder.AddNamedSystem(
        "sensor_noise",
        RandomSource(RandomDistribution.kGaussian, 2, sampling_interval_sec=1e-3),
    )
    scale = builder.AddNamedSystem("noise_std", Gain(noise, 2))
    builder.Connect(source.get_output_port(), scale.get_input_port())
    builder.Connect(scale.get_output_port(), sensor.get_input_port(0))
    builder.Disconnect(noisy.robot.V, noisy.controller.get_V_input_port())
    builder.Connect(noisy.robot.V, sensor.get_input_port(1))
    builder.Connect(sensor.get_output_port(), noisy.controller.get_V_input_port())
    logs = {
        name: (
            LogVectorOutput(loop.signals["q"], builder, publish_period=0.01),
            LogVectorOutput(loop.signals["q_r"], builder, publish_period=0.01),
        )
        for name, loop in (("clean", clean), ("noisy", noisy))
    }
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    # A seeded random context gives repeatable noise; it resets every state,
    # so the robots are placed afterwards.
    diagram.SetRandomContext(context, RandomGenerator(seed))
    clean.set_initial_state(context)
    noisy.set_initial_state(context)
    Simulator(diagram, context).AdvanceTo(duration)
    errors = {}
    for name, (q_log, q_r_log) in logs.items():
        q = q_log.FindLog(context).data()[:2, -1]
        q_r = q_r_log.FindLog(context).data()[:2, -1]
        errors[name] = float(np.linalg.norm(q_r - q))
    return errors


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0)
    parser.add_argument("--noise", type=float, default=0.01, help="std [m/s, rad/s]")
    args = parser.parse_args(argv)
    errors = simulate(duration=args.duration, noise=args.noise)
    print(f"TSMC, clean V:      final position error {errors['clean'] * 100:.2f} cm")
    print(f"BEL-TSMC, noisy V:  final position error {errors['noisy'] * 100:.2f} cm")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
