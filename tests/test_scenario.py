"""Scenario trees: built-ins load, typed parts by tag, YAML round trip, overrides,
errors name the path."""

import dataclasses
import math
import os
import pickle
import re

import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.framework import DiagramBuilder
from robot_facts import I_BAR, M_BAR, G, M, R, r

from drake_wmr.controllers.bel_tsmc import BelTsmc
from drake_wmr.controllers.smc import Smc
from drake_wmr.controllers.tsmc import Tsmc
from drake_wmr.robot import ContactPlant, IdealPlant, add_robot
from drake_wmr.scenario import (
    BUILT_IN,
    Scenario,
    apply_overrides,
    describe_scenario,
    dump_scenario,
    load_scenario,
    validated,
)
from drake_wmr.systems.disturbances import NoDisturbance, SinusoidDisturbance
from drake_wmr.systems.trajectories import CircleTrajectory, LineTrajectory
from drake_wmr.systems.validation import ConfigError


def test_paper_scenario_is_section_5():
    scenario = load_scenario("paper")
    assert scenario.name == "paper"
    assert isinstance(scenario.plant, IdealPlant)
    assert scenario.initial.q == pytest.approx([1.0, 1.0, math.pi / 6])
    assert scenario.initial.V == pytest.approx([0.5, 0.5])
    assert scenario.trajectory == CircleTrajectory()
    k = scenario.kinematic
    assert (k.k1, k.k2, k.k3) == (8.0, 6.3, 4.2)
    assert scenario.control_period == 1e-3
    c = scenario.controllers
    assert list(c) == ["SMC", "TSMC", "BEL-TSMC"]
    assert isinstance(c["SMC"], Smc) and isinstance(c["BEL-TSMC"], BelTsmc)
    assert c["SMC"].K_r == [60.0, 60.0] and c["SMC"].l == [5.0, 5.0]
    assert c["TSMC"].rho == [60.0, 60.0] and c["TSMC"].K_p == [4.0, 4.0]
    assert (c["TSMC"].alpha, c["TSMC"].beta) == (3, 5)
    assert c["BEL-TSMC"].rho == [50.0, 50.0] and c["BEL-TSMC"].eta == 0.01
    bel = c["BEL-TSMC"].bel
    assert (bel.mu1, bel.mu2, bel.gamma, bel.upsilon) == (0.3, 0.4, 0.15, 0.03)
    assert scenario.torque_limit.limit is None
    assert scenario.disturbance == SinusoidDisturbance(magnitude=[2.0, 0.5])
    assert set(scenario.ablation) == {"tsmc_smoothed", "bel_off", "bel_tsmc_sign"}


def test_field_scenario_changes_are_the_documented_ones():
    paper, field = load_scenario("paper"), load_scenario("field")
    assert isinstance(field.plant, ContactPlant) and field.plant.friction == 1.0
    assert field.torque_limit.limit == 2.0 and field.torque_limit.mode == "scale"
    # Switching gains scaled by 0.1, the ratio rho0 / rho kept.
    for name in ("TSMC", "BEL-TSMC"):
        assert field.controllers[name].rho == pytest.approx(
            [0.1 * g for g in paper.controllers[name].rho]
        )
    # A quarter of the paper's initial offset from q_r(0) = [0, 0, pi/4].
    start = [0, 0, math.pi / 4]
    offset = [a - b for a, b in zip(field.initial.q, start, strict=True)]
    paper_offset = [a - b for a, b in zip(paper.initial.q, start, strict=True)]
    assert offset == pytest.approx([0.25 * x for x in paper_offset], abs=1e-9)
    # The same true robot (model error) as the paper scenario.
    assert field.robot == paper.robot
    # Traction of a 10 kg robot on mu = 1: mu m g r / 2 = 2.45 N m > 2 N m.
    assert 1.0 * 10.0 * 9.81 * 0.05 / 2 > field.torque_limit.limit
    # The ablation variant "BEL off" is BEL-TSMC's own TSMC part.
    off, bel_tsmc = field.ablation["bel_off"], field.controllers["BEL-TSMC"]
    assert isinstance(off, Tsmc)
    for gain in ("rho", "switching", "anti_windup", "singular_term_limit", "l"):
        assert getattr(off, gain) == getattr(bel_tsmc, gain)


def test_with_plant_keeps_the_true_robot():
    paper = load_scenario("paper")
    contact = paper.with_plant("contact")
    assert isinstance(contact.plant, ContactPlant)
    assert isinstance(paper.plant, IdealPlant)
    assert contact.robot == paper.robot and contact.robot.mass_scale == 1.1
    assert paper.with_plant("ideal") is paper


def test_yaml_file_overrides_defaults(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(
        "name: mine\n"
        "trajectory: !LineTrajectory {}\n"
        "plant: !ContactPlant {friction: 0.5, multibody: {time_step: 0.002}}\n"
        "controllers: {TSMC: !Tsmc {rho: [10, 12]}}\n"
        "torque_limit: {limit: 3.0}\n"
        "duration: 2.5\n"
    )
    scenario = load_scenario(str(path))
    assert scenario.name == "mine"
    assert scenario.trajectory == LineTrajectory()
    assert scenario.plant.friction == 0.5
    assert scenario.plant.multibody.time_step == 0.002
    # Drake's MultibodyPlantConfig: keys not written keep our defaults.
    assert scenario.plant.multibody.contact_model == "point"
    assert scenario.plant.multibody.discrete_contact_approximation == "lagged"
    # A controllers map replaces the default one (it is not merged).
    assert list(scenario.controllers) == ["TSMC"]
    assert scenario.controllers["TSMC"].rho == [10.0, 12.0]
    assert scenario.controllers["TSMC"].K_p == [4.0, 4.0]  # default kept
    assert scenario.torque_limit.limit == 3.0
    assert scenario.duration == 2.5
    assert scenario.disturbance == NoDisturbance()


@pytest.mark.parametrize("name", ["paper", "field"])
def test_dump_loads_back_to_the_same_scenario(tmp_path, name):
    scenario = load_scenario(name)
    path = tmp_path / "dumped.yaml"
    path.write_text(dump_scenario(scenario))
    again = load_scenario(str(path))
    assert dump_scenario(again) == dump_scenario(scenario)
    assert again.controllers == scenario.controllers
    assert again.ablation == scenario.ablation
    assert again.robot == scenario.robot and again.initial == scenario.initial


def test_overrides_set_dotted_paths_with_yaml_values():
    base = load_scenario("field")
    changed = apply_overrides(
        base,
        [
            "initial.q=[1, 1, 0.5236]",
            "plant.friction=0.5",
            "plant.multibody.stiction_tolerance=1e-3",
            "controllers.TSMC.rho=[3, 4]",
            "trajectory=!LineTrajectory {}",
            "duration=2",
        ],
    )
    assert changed.initial.q == [1.0, 1.0, 0.5236]
    assert changed.plant.friction == 0.5
    assert changed.plant.multibody.stiction_tolerance == 1e-3
    assert changed.controllers["TSMC"].rho == [3.0, 4.0]
    assert changed.trajectory == LineTrajectory()
    assert changed.duration == 2.0
    # The original is untouched.
    assert base.initial.q == [0.25, 0.25, 0.7199483164]
    assert base.controllers["TSMC"].rho == [6.0, 6.0]
    # A whole new controller entry by name.
    added = apply_overrides(base, ["controllers.SMC2=!Smc {K_r: [1, 1]}"])
    assert added.controllers["SMC2"] == Smc(K_r=[1.0, 1.0])


@pytest.mark.parametrize(
    "override, words",
    [
        ("initial.qq=[1, 1, 0]", "'initial.qq' is not one"),
        ("plantt.friction=1", "'plantt' is not one"),
        ("controllers.PID.rho=[1, 1]", "'controllers.PID' is not one"),
        ("duration", "have the form dotted.path=value"),
        ("plant.friction=-1", "scenario.plant.friction must be positive"),
        ("duration.x=1", "is a float, which has no fields"),
    ],
)
def test_bad_overrides_name_the_path(override, words):
    with pytest.raises(ConfigError, match=words.replace(".", r"\.")):
        apply_overrides(load_scenario("field"), [override])


@pytest.mark.parametrize(
    "text, words",
    [
        ("controllers: {TSMC: !Tsmc {alpha: 4}}", "scenario.controllers.TSMC.alpha"),
        (
            "controllers: {B: !BelTsmc {bel: {mu1: 1.5}}}",
            "scenario.controllers.B.bel.mu1 must lie in",
        ),
        ("duration: -1", "scenario.duration must be positive"),
        ("controllers: {}", "scenario.controllers must name at least one"),
        ("control_period: 0", "scenario.control_period must be positive"),
        ("plant: !ContactPlant {friction: 0}", "scenario.plant.friction must be"),
        ("robot: {mass_scale: 0}", "scenario.robot.mass_scale must be positive"),
        ("random_seed: -3", "scenario.random_seed must be an integer"),
        (
            "plant: !ContactPlant {multibody: {discrete_contact_approximation: x}}",
            "multibody.discrete_contact_approximation must be one of",
        ),
        ("ablation: {SMC: !Smc {}}", "scenario.ablation must not repeat"),
    ],
)
def test_bad_values_in_yaml_name_the_path(tmp_path, text, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text + "\n")
    with pytest.raises(ConfigError, match=words.replace(".", r"\.")):
        load_scenario(str(path))


@pytest.mark.parametrize(
    "text, words",
    [
        ("controllers: {TSMC: !Tsmc {rhoo: [1, 1]}}", "rhoo"),
        ("controllers: {TSMC: !Pid {}}", "Pid"),
        ("plant: !WoodenPlant {}", "WoodenPlant"),
        # One sample period, at one place: no per-controller copy to write.
        ("controllers: {TSMC: !Tsmc {control_period: 0.005}}", "control_period"),
    ],
)
def test_unknown_keys_and_tags_are_rejected(tmp_path, text, words):
    path = tmp_path / "typo.yaml"
    path.write_text(text + "\n")
    with pytest.raises(ConfigError, match=words):
        load_scenario(str(path))


def test_missing_scenario_file():
    with pytest.raises(ConfigError, match="scenario must be one of paper, field"):
        load_scenario("/no/such/scenario.yaml")


def test_validated_checks_fields_set_after_construction():
    scenario = Scenario()
    scenario.kinematic.k2 = -1.0
    with pytest.raises(ConfigError, match=r"scenario\.kinematic\.k2"):
        validated(scenario)
    fixed = dataclasses.replace(scenario)
    fixed.kinematic.k2 = 6.3
    assert validated(fixed) is fixed
    scenario.controllers["TSMC"].rho = [1.0, -1.0]
    with pytest.raises(ConfigError, match=r"scenario\.controllers\.TSMC\.rho"):
        validated(scenario)


def test_scenario_pickles_with_drake_configs():
    scenario = load_scenario("field")
    again = pickle.loads(pickle.dumps(scenario))
    assert dump_scenario(again) == dump_scenario(scenario)
    assert again.plant.multibody.time_step == 1e-3


def test_yaml_tags_are_the_entry_types():
    loaded = yaml_load_typed(
        schema=Scenario,
        data="controllers: {A: !Smc {}, B: !Tsmc {}, C: !BelTsmc {}}\n",
        defaults=Scenario(),
        retain_map_defaults=False,
    )
    assert [type(e) for e in loaded.controllers.values()] == [Smc, Tsmc, BelTsmc]


# ------------------------------------------------------------ descriptions


def test_after_set_the_description_says_the_friction_that_runs():
    field = describe_scenario(load_scenario("field"))
    lowered = load_scenario("field", ["plant.friction=0.5"])
    text = describe_scenario(lowered)
    # Traction μ m g r / 2 of the true robot (its 10 % extra m̄ is a payload:
    # 11.05 kg); the controllers assume the nominal robot on the same floor
    # and keep each wheel under 0.7 of that; the bounded law's accelerations
    # are half of what that torque gives (F = 2 τ / r, M = 2 R τ / r).
    true_mass = M + 0.1 * M_BAR
    traction = 0.5 * true_mass * G * r / 2
    assumed = 0.5 * M * G * r / 2
    cap = 0.7 * assumed
    a, alpha = 0.5 * (2 * cap / r) / M_BAR, 0.5 * (2 * R * cap / r) / I_BAR
    assert f"{traction:.3g}" == "1.36" and f"{cap:.3g}" == "0.858"
    for words in (
        f"μ = 0.5: traction {traction:.3g} N m per wheel",
        f"for the {true_mass:.4g} kg robot",
        f"(μ̂ = 0.5: {assumed:.3g} N m): at most {cap:.3g} N m",
        f"accelerations ≤ {a:.3g} m/s² and {alpha:.3g} rad/s²",
        "Set on top of field.yaml: plant.friction=0.5.",
    ):
        assert words in text
    # What μ = 1 gave was there before and is gone.
    stale = [
        f"traction {1.0 * true_mass * G * r / 2:.3g} N m",  # 2.71
        f"at most {0.7 * M * G * r / 2:.3g} N m",  # 1.72
        "μ = 1",
    ]
    assert all(words in field for words in stale)
    assert not [words for words in [*stale, "mu = 1"] if words in text]


def test_the_ideal_plant_gets_its_own_text():
    text = describe_scenario(load_scenario("field").with_plant("ideal"))
    assert "On the ideal plant" in text and "no traction limit" in text
    assert "contact" not in text and "wheel-floor" not in text
    # The controllers assume μ̂ = 1 on the ideal plant (no floor to ask).
    assert f"(μ̂ = 1: {1.0 * M * G * r / 2:.3g} N m)" in text


def test_true_traction_is_what_the_contact_robot_measures():
    scenario = load_scenario("learning", ["plant.friction=0.8"])
    expected = 0.8 * (M + 0.2 * M_BAR) * G * r / 2
    assert scenario.true_traction() == pytest.approx(expected, rel=1e-12)
    robot = add_robot(DiagramBuilder(), scenario.plant, scenario.robot, name="a")
    assert robot.traction_limit() == pytest.approx(expected, rel=1e-12)
    assert scenario.with_plant("ideal").true_traction() is None


def test_the_description_says_each_part_that_runs():
    scenario = load_scenario(
        "field",
        [
            "duration=2.5",
            "sensor_delay=3",
            "encoders.counts_per_revolution=2048",
            "disturbance=!StepDisturbance {magnitude: [1.5, 0.25], start_time: 1}",
            "torque_limit.mode=clip",
            "robot.com_offset=0",
            "controllers={TSMC: !Tsmc {}}",
        ],
    )
    text = describe_scenario(scenario)
    for words in (
        "2.5 s per run, every control sample logged.",
        "a 3-sample (3 ms) delay",
        "V from 2048-count wheel encoders",
        "Disturbance !StepDisturbance {magnitude: [1.5, 0.25], start_time: 1}.",
        "each wheel clipped on its own",
        "Controllers TSMC, sampled every 1 ms.",
        "from q(0) = [0.25, 0.25, 0.72], V(0) = [0.5, 0.5]",
    ):
        assert words in text
    for gone in ("centre of mass", "BEL-TSMC", "tsmc_smoothed", "Sinusoid", "10 s"):
        assert gone not in text
    assert describe_scenario(Scenario()).count("No torque limit.") == 1


def test_setting_the_description_replaces_it_without_a_note():
    scenario = load_scenario("field", ["description=mine", "duration=2"])
    assert scenario.description == "mine Set on top of field.yaml: duration=2."
    assert load_scenario("field", ["description=mine"]).description == "mine"


def test_the_words_of_the_built_in_scenarios_leave_the_numbers_out():
    # Every number is describe_scenario's, from the values ("section 5" is
    # the paper's, not a value; digits in a symbol such as rho0 are no number).
    for name in BUILT_IN:
        words = load_scenario(name).description.replace("section 5", "")
        assert not re.search(r"(?<![A-Za-z_])\d", words), (name, words)


def test_a_scenario_file_starts_from_its_base(tmp_path):
    (tmp_path / "mine.yaml").write_text(
        "base: field   # the built-in\n"
        "name: mine\n"
        "robot: {com_offset: 0.0}\n"
        "plant: !ContactPlant {multibody: {penetration_allowance: 0.002}}\n"
        "initial: {q: [0.2, 0.2, 0.7]}\n"
        "controllers:\n"
        "  TSMC: !Tsmc {rho: [6.0, 6.0]}\n"
    )
    (tmp_path / "on_mine.yaml").write_text(
        "base: mine.yaml\nduration: 3.0\nplant: !ContactPlant {friction: 0.5}\n"
    )
    field = load_scenario("field")
    mine = load_scenario(str(tmp_path / "on_mine.yaml"))
    assert (mine.name, mine.duration) == ("mine", 3.0)
    # A nested part merges field by field: the base's mass_scale stays.
    assert mine.robot.com_offset == 0.0
    assert mine.robot.mass_scale == field.robot.mass_scale == 1.1
    assert mine.initial.q == [0.2, 0.2, 0.7] and mine.initial.V == field.initial.V
    # A tagged part of the base's type merges too; a map is replaced.
    assert mine.plant.friction == 0.5
    assert mine.plant.multibody.penetration_allowance == 0.002
    assert (
        list(mine.controllers) == ["TSMC"] and not mine.controllers["TSMC"].anti_windup
    )
    # Everything else is the base's.
    assert mine.torque_limit == field.torque_limit
    assert mine.ablation == field.ablation


def test_a_tagged_part_of_another_type_replaces_the_base_one(tmp_path):
    (tmp_path / "ideal.yaml").write_text("base: field\nplant: !IdealPlant {}\n")
    assert load_scenario(str(tmp_path / "ideal.yaml")).plant_name == "ideal"
    (tmp_path / "only.yaml").write_text("base: paper\n")
    assert dump_scenario(load_scenario(str(tmp_path / "only.yaml"))) == dump_scenario(
        load_scenario("paper")
    )


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "base: nope\n",
            "base must be one of paper, field, learning, field_sensed, arms, "
            "speed_steps, fast_disturbance, figure_eight_arms, payload or an "
            "existing YAML file, got base='nope'",
        ),
        ("base: loop.yaml\n", "base must not come back to a file of its own chain"),
        ("base: [field]\n", "base must name a built-in scenario or a YAML file"),
    ],
)
def test_a_bad_base_is_one_line_naming_it(tmp_path, text, message):
    path = tmp_path / "loop.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as error:
        load_scenario(str(path))
    assert message in str(error.value) and "\n" not in str(error.value)


def test_a_file_loaded_again_is_parsed_once_and_edits_are_seen(tmp_path, monkeypatch):
    from drake_wmr import scenario as scenario_module

    parsed = []
    original = scenario_module._parse_file
    monkeypatch.setattr(
        scenario_module,
        "_parse_file",
        lambda path, *rest: (
            parsed.append(os.path.basename(path)) or original(path, *rest)
        ),
    )
    monkeypatch.setattr(scenario_module, "_PARSED", {})
    base = tmp_path / "mine_base.yaml"
    base.write_text("base: field\nduration: 3.0\n")
    top = tmp_path / "mine.yaml"
    top.write_text("base: mine_base.yaml\nrobot: {mass_scale: 1.2}\n")
    first = load_scenario(str(top))
    assert parsed == ["mine.yaml", "mine_base.yaml", "field.yaml"]
    second = load_scenario(str(top))
    assert parsed == ["mine.yaml", "mine_base.yaml", "field.yaml"]  # no new parse
    assert dump_scenario(second) == dump_scenario(first)
    # Each load is its own object: changing one changes neither the other
    # nor what the next load gives.
    first.robot.mass_scale = 9.0
    assert load_scenario(str(top)).robot.mass_scale == 1.2
    # An edit of a file anywhere in the chain is read, not the cached parse.
    base.write_text("base: field\nduration: 5.0\n")
    third = load_scenario(str(top))
    assert third.duration == 5.0 and third.robot.mass_scale == 1.2
    assert parsed[3:] == ["mine.yaml", "mine_base.yaml"]  # field.yaml still cached
    top.write_text("base: mine_base.yaml\nrobot: {mass_scale: 1.3}\n")
    assert load_scenario(str(top)).robot.mass_scale == 1.3
    # And the cache gives what parsing gives, for every built-in scenario.
    for name in BUILT_IN:
        cached = dump_scenario(load_scenario(name))
        monkeypatch.setattr(scenario_module, "_PARSED", {})
        assert dump_scenario(load_scenario(name)) == cached
