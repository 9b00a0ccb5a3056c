"""Drive the robot open loop on the contact and the ideal plant; print where it went.

    python examples/drive_open_loop.py [--duration 4] [--torque 0.2 0.15]

Constant wheel torques [τ_R, τ_L] (below traction) from rest at the origin;
prints the final pose on both plants, their distance, the peak wheel slip and
the peak chassis tilt.
"""

from __future__ import annotations

import argparse

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from drake_wmr.robot import PLANT_NAMES, add_robot, plant_from_name


def simulate(*, plant: str, duration: float, torque) -> dict:
    """Run one open-loop drive from rest at the origin.

    Args:
        plant: "contact" or "ideal".
        duration: simulated time [s].
        torque: constant wheel torques [τ_R, τ_L] [N m].

    Returns:
        logged arrays (one row per 10 ms sample): t, q, V, wheel_slip,
        chassis_height, chassis_tilt.
    """
    builder = DiagramBuilder()
    robot = add_robot(builder, plant_from_name(plant))
    source = builder.AddSystem(ConstantVectorSource(np.asarray(torque, float)))
    builder.Connect(source.get_output_port(), robot.wheel_torque)
    sinks = {}
    for name, port in robot.output_ports().items():
        sinks[name] = builder.AddSystem(VectorLogSink(port.size(), 0.01))
        builder.Connect(port, sinks[name].get_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, [0.0, 0.0, 0.0], [0.0, 0.0])
    Simulator(diagram, context).AdvanceTo(duration)
    logs = {name: sink.FindLog(context) for name, sink in sinks.items()}
    result = {name: log.data().T for name, log in logs.items()}
    result["t"] = logs["q"].sample_times()
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0, help="seconds")
    parser.add_argument(
        "--torque", type=float, nargs=2, default=[0.2, 0.15], help="τ_R τ_L [N m]"
    )
    args = parser.parse_args(argv)
    ends = {}
    for plant in PLANT_NAMES:
        result = simulate(plant=plant, duration=args.duration, torque=args.torque)
        x, y, theta = result["q"][-1]
        ends[plant] = result["q"][-1]
        slip = np.max(np.abs(result["wheel_slip"]))
        tilt = np.max(result["chassis_tilt"])
        print(
            f"{plant:8s} t={result['t'][-1]:.2f} s  x={x:+.3f} m  y={y:+.3f} m  "
            f"θ={theta:+.3f} rad  peak slip={slip:.4f} m/s  peak tilt={tilt:.4f} rad"
        )
    gap = np.linalg.norm(ends["contact"][:2] - ends["ideal"][:2])
    print(f"contact vs ideal end distance: {gap * 100:.2f} cm")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
