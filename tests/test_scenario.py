"""Scenario trees: built-ins load, YAML round trip, errors name the path."""

import dataclasses
import math

import pytest

from drake_wmr.scenario import Scenario, load_scenario, validated
from drake_wmr.systems.validation import ConfigError


def test_paper_scenario_is_section_5():
    scenario = load_scenario("paper")
    assert scenario.name == "paper"
    assert scenario.initial.q == pytest.approx([1.0, 1.0, math.pi / 6])
    assert scenario.initial.V == pytest.approx([0.5, 0.5])
    traj = scenario.trajectory
    assert traj.kind == "circle"
    c = scenario.controllers
    assert (c.kinematic.k1, c.kinematic.k2, c.kinematic.k3) == (8.0, 6.3, 4.2)
    assert c.smc.K_r == [60.0, 60.0] and c.smc.l == [5.0, 5.0]
    assert c.tsmc.rho == [60.0, 60.0] and c.tsmc.K_p == [4.0, 4.0]
    assert (c.tsmc.alpha, c.tsmc.beta) == (3, 5)
    assert c.bel_tsmc.rho == [50.0, 50.0] and c.bel_tsmc.eta == 0.01
    assert (c.bel.mu1, c.bel.mu2, c.bel.gamma, c.bel.upsilon) == (0.3, 0.4, 0.15, 0.03)
    assert c.torque_limit.limit is None
    assert scenario.compare == ["smc", "tsmc", "bel_tsmc"]


def test_field_scenario_changes_are_the_documented_ones():
    paper, field = load_scenario("paper"), load_scenario("field")
    assert field.robot.plant == "contact"
    assert field.controllers.torque_limit.limit == 2.0
    assert field.controllers.torque_limit.mode == "scale"
    # Switching gains scaled by 0.1, the ratio rho0 / rho kept.
    assert field.controllers.tsmc.rho == pytest.approx(
        [0.1 * g for g in paper.controllers.tsmc.rho]
    )
    assert field.controllers.bel_tsmc.rho == pytest.approx(
        [0.1 * g for g in paper.controllers.bel_tsmc.rho]
    )
    # A quarter of the paper's initial offset from q_r(0) = [0, 0, pi/4].
    offset = [a - b for a, b in zip(field.initial.q, [0, 0, math.pi / 4], strict=True)]
    paper_offset = [
        a - b for a, b in zip(paper.initial.q, [0, 0, math.pi / 4], strict=True)
    ]
    assert offset == pytest.approx([0.25 * x for x in paper_offset], abs=1e-9)
    # Traction of a 10 kg robot on mu = 1: mu m g r / 2 = 2.45 N m > 2 N m.
    assert 1.0 * 10.0 * 9.81 * 0.05 / 2 > field.controllers.torque_limit.limit


def test_with_plant_copies():
    paper = load_scenario("paper")
    contact = paper.with_plant("contact")
    assert contact.robot.plant == "contact" and paper.robot.plant == "ideal"


def test_yaml_file_overrides_defaults(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(
        "name: mine\n"
        "trajectory: {kind: line}\n"
        "controllers: {tsmc: {rho: [10, 12]}, torque_limit: {limit: 3.0}}\n"
        "duration: 2.5\n"
    )
    scenario = load_scenario(str(path))
    assert scenario.name == "mine"
    assert scenario.trajectory.kind == "line"
    assert scenario.controllers.tsmc.rho == [10.0, 12.0]
    assert scenario.controllers.tsmc.K_p == [4.0, 4.0]  # default kept
    assert scenario.controllers.torque_limit.limit == 3.0
    assert scenario.duration == 2.5


@pytest.mark.parametrize(
    "text, words",
    [
        ("controllers: {tsmc: {alpha: 4}}", "scenario.controllers.tsmc.alpha must be"),
        ("controllers: {bel: {mu1: 1.5}}", "scenario.controllers.bel.mu1 must lie in"),
        ("duration: -1", "scenario.duration must be positive"),
        ("compare: [pid]", "scenario.compare must contain only smc, tsmc, bel_tsmc"),
        ("robot: {plant: wooden}", "scenario.robot.plant must be one of contact"),
        ("robot: {contact: {friction: 0}}", "scenario.robot.contact.friction must be"),
    ],
)
def test_bad_values_in_yaml_name_the_path(tmp_path, text, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text + "\n")
    with pytest.raises(ConfigError, match=words.replace(".", r"\.")):
        load_scenario(str(path))


def test_unknown_key_is_rejected(tmp_path):
    path = tmp_path / "typo.yaml"
    path.write_text("controllers: {tsmc: {rhoo: [1, 1]}}\n")
    with pytest.raises(ConfigError, match="rhoo"):
        load_scenario(str(path))


def test_missing_scenario_file():
    with pytest.raises(ConfigError, match="scenario must be one of paper, field"):
        load_scenario("/no/such/scenario.yaml")


def test_validated_checks_fields_set_after_construction():
    scenario = Scenario()
    scenario.controllers.kinematic.k2 = -1.0
    with pytest.raises(ConfigError, match=r"scenario\.controllers\.kinematic\.k2"):
        validated(scenario)
    fixed = dataclasses.replace(scenario)
    fixed.controllers.kinematic.k2 = 6.3
    assert validated(fixed) is fixed
