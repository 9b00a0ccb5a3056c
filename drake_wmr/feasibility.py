"""What a scenario's reference asks of the robot, before anything runs.

From the nominal model the controllers are told (M̄0, B̄; the centre of mass
on the axle, so C̄ = 0, eq. 8-9) and the reference alone, at every control
sample t_k = k h over the run:

    τ = B̄⁻¹ M̄0 V̇_r(t_k)                               the wheel torques
    u_i = sqrt((τ_i / (r N))² + (v_r w_r / g)²) / μ      the friction used [μ g]

with N = m g / 2 the load of each wheel, μ the floor the controllers are told
(:meth:`~drake_wmr.scenario.Scenario.assumed_friction`) and the limit the
per-wheel limit they apply (:meth:`~drake_wmr.scenario.Scenario.
wheel_torque_limit`: the motor's, under the traction-aware cap). A
reference with max |τ_i| above the limit, or u above 1 (outside the friction
circle), cannot be followed even by a perfect controller on the nominal
robot: :func:`check_reference` says where, and :meth:`Feasibility.line` in
one line, which ``drake-wmr show``, ``run`` and the study print and the
report and each run's metadata keep. With ``trajectory_governor`` on, the
check is of the governed reference (what the loops run), and says how much
the governor slowed it.
"""

import dataclasses
import math

from drake_wmr.systems.kernels.governor import NominalDemand, demand_peaks
from drake_wmr.systems.trajectories import reference_kernel


@dataclasses.dataclass
class Feasibility:
    """The peaks of the nominal demand of a reference over a run.

    ``peak_torque`` [N m] at ``peak_torque_time`` [s] against
    ``torque_limit`` (None: no limit); ``peak_friction`` [μ g] at
    ``peak_friction_time`` against 1, on the floor ``friction`` (μ).
    ``governed``: whether the reference was the governor's, then
    ``final_time`` (τ at the end of the run [s]), ``duration`` and
    ``min_rate`` (the lowest ṡ); ``ungoverned``: the reference's own check
    (the governor off), or None.
    """

    torque_limit: float | None
    friction: float
    peak_torque: float
    peak_torque_time: float
    peak_friction: float
    peak_friction_time: float
    duration: float
    governed: bool = False
    final_time: float | None = None
    min_rate: float | None = None
    ungoverned: "Feasibility | None" = None

    @property
    def torque_ok(self) -> bool:
        """Whether max |τ_i| stays within the limit (always, without one)."""
        return self.torque_limit is None or self.peak_torque <= self.torque_limit

    @property
    def friction_ok(self) -> bool:
        """Whether the friction used stays within the circle (u ≤ 1)."""
        return self.peak_friction <= 1.0

    @property
    def feasible(self) -> bool:
        """Within both."""
        return self.torque_ok and self.friction_ok

    def line(self) -> str | None:
        """One line on what the reference exceeds (None if nothing), e.g.
        ``the reference needs 2.6 N·m at t = 1.2 s, limit 2.0 N·m``; with the
        governor, what it did."""
        own = self.ungoverned if self.governed else self
        parts = []
        if not own.torque_ok:
            parts.append(
                f"needs {own.peak_torque:.3g} N·m at t = {own.peak_torque_time:.3g} "
                f"s, limit {own.torque_limit:.3g} N·m"
            )
        if not own.friction_ok:
            parts.append(
                f"uses {own.peak_friction:.3g} μg of friction at t = "
                f"{own.peak_friction_time:.3g} s, floor μ = {own.friction:g}"
            )
        slowed = self.governed and self.min_rate < 1.0
        if not parts and not slowed:
            return None
        text = "the reference " + " and ".join(parts) + "; " if parts else ""
        if slowed:
            text += (
                f"the governor slows the reference to ṡ ≥ {self.min_rate:.3g} "
                f"(τ = {self.final_time:.4g} s at t = {self.duration:g} s): it "
                f"needs {self.peak_torque:.3g} N·m and uses "
                f"{self.peak_friction:.3g} μg"
                + ("" if self.feasible else ", still beyond the limits")
            )
        return text.removesuffix("; ")

    def sentence(self) -> str:
        """The report's sentence: :meth:`line`, or that the reference fits."""
        line = self.line()
        if line is None:
            limit = (
                "no torque limit"
                if self.torque_limit is None
                else f"the {self.torque_limit:.3g} N·m limit"
            )
            return (
                f"Feasibility: the reference's nominal demand fits ({limit}: at "
                f"most {self.peak_torque:.3g} N·m; friction at most "
                f"{self.peak_friction:.3g} of the friction circle on the floor the "
                f"controllers are told, μ̂ = {self.friction:g})."
            )
        return f"Feasibility: {line[0].upper()}{line[1:]}."

    def as_dict(self) -> dict:
        """Plain numbers, for metadata (the ungoverned check nested)."""
        data = dataclasses.asdict(self)
        data["feasible"] = self.feasible
        data["line"] = self.line()
        return data


def check_reference(
    scenario, duration: float | None = None, governed: bool | None = None
) -> Feasibility:
    """The nominal demand of ``scenario``'s reference over its run (module docstring).

    Args:
        scenario: the scenario, on the plant it runs on (the floor μ and the
            torque limit the controllers are told depend on it).
        duration: the run's length [s] (default ``scenario.duration``).
        governed: check the governed reference (default: as the scenario
            says, ``trajectory_governor.enabled``); the ungoverned one is
            checked beside it.
    """
    if governed is None:
        governed = scenario.trajectory_governor.enabled
    duration = scenario.duration if duration is None else float(duration)
    demand_args = scenario.nominal_demand()
    demand = NominalDemand(*demand_args)
    h = scenario.control_period
    samples = int(math.floor(duration / h + 1e-9)) + 1
    own = demand_peaks(reference_kernel(scenario.trajectory), demand, h, samples)
    limit = demand_args[6] or None
    ungoverned = Feasibility(limit, demand.mu, *own, duration)
    if not governed:
        return ungoverned
    shape = dataclasses.replace(
        scenario,
        trajectory_governor=dataclasses.replace(
            scenario.trajectory_governor, enabled=True
        ),
    ).reference()
    kernel = shape.kernel()
    peaks = demand_peaks(kernel, demand, h, samples)
    final_time, _, min_rate = kernel.state(duration)
    return Feasibility(
        limit, demand.mu, *peaks, duration, True, final_time, min_rate,
        ungoverned,
    )  # fmt: skip


__all__ = ["Feasibility", "check_reference"]
