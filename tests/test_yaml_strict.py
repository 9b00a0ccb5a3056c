"""Tests of drake_wmr.yaml_strict.check_unique_keys."""

from __future__ import annotations

import re
from importlib import resources

import pytest
import yaml

from drake_wmr.systems.validation import ConfigError
from drake_wmr.yaml_strict import check_unique_keys


def raises_exactly(message: str):
    """``pytest.raises`` for a ConfigError whose whole message is ``message``."""
    return pytest.raises(ConfigError, match=f"^{re.escape(message)}$")


@pytest.mark.parametrize("name", ["paper.yaml", "field.yaml"])
def test_the_shipped_scenarios_pass(name):
    text = resources.files("drake_wmr").joinpath("scenarios", name).read_text()
    assert "!" in text  # they use Drake's tags, which must be accepted
    assert check_unique_keys(text, name) is None


@pytest.mark.parametrize(
    "text",
    [
        "",
        "plant: !IdealPlant {}\n",
        "plant: !ContactPlant\n  mu: 1.0\n",
        "- !Step [1, 2]\n- !Scale 3\n- !Empty\n",
        "K_r: [6.0, 6.0]\nK_l: [6.0, 6.0]\n",
        # The same key in two different mappings is no duplicate.
        "SMC: !Smc {rho: 1}\nTSMC: !Tsmc {rho: 2}\n",
    ],
)
def test_text_without_duplicates_passes(text):
    assert check_unique_keys(text, "s.yaml") is None


def test_a_duplicate_at_the_top_level():
    text = "name: field\nduration: 20.0\nname: paper\n"
    with raises_exactly(
        "s.yaml line 3: key 'name' appears twice at the top level (first at line 1)"
    ):
        check_unique_keys(text, "s.yaml")


def test_a_duplicate_under_a_tagged_entry_names_its_dotted_path():
    text = (
        "name: field\n"
        "controllers:\n"
        "  SMC: !Smc\n"
        "    K_r: [6.0, 6.0]\n"
        "  TSMC: !Tsmc\n"
        "    rho: 6.0\n"
        "    l: 5.0\n"
        "    rho: 60.0\n"
    )
    with raises_exactly(
        "field.yaml line 8: key 'rho' appears twice in controllers.TSMC"
        " (first at line 6)"
    ):
        check_unique_keys(text, "field.yaml")


def test_a_duplicate_in_a_flow_mapping_under_a_tag():
    with raises_exactly(
        "s.yaml line 1: key 'mu' appears twice in plant (first at line 1)"
    ):
        check_unique_keys("plant: !ContactPlant {mu: 1.0, mu: 0.5}\n", "s.yaml")


def test_a_duplicate_in_a_list_item_names_the_index():
    text = (
        "disturbances:\n"
        "  - !Step\n"
        "    start: 1.0\n"
        "  - !Step\n"
        "    start: 2.0\n"
        "    magnitude: 1.0\n"
        "    start: 3.0\n"
    )
    with raises_exactly(
        "s.yaml line 7: key 'start' appears twice in disturbances[1] (first at line 5)"
    ):
        check_unique_keys(text, "s.yaml")


def test_a_duplicate_in_a_shipped_scenario_is_found():
    text = resources.files("drake_wmr").joinpath("scenarios", "field.yaml")
    text = text.read_text() + "name: again\n"
    with pytest.raises(ConfigError, match=r"^field\.yaml line \d+: key 'name' "):
        check_unique_keys(text, "field.yaml")


def test_a_merge_key_may_be_overridden():
    # YAML's ``<<`` is a default that later keys override, not a duplicate.
    text = "base: &base {rho: 1}\nTSMC:\n  <<: *base\n  rho: 2\n"
    assert check_unique_keys(text, "s.yaml") is None


@pytest.mark.parametrize(
    "text, message",
    [
        ("a: [1, 2\nb: 3\n", "expected ',' or ']', but got ':' at line 2"),
        ("a: b: c\n", "mapping values are not allowed here at line 1"),
        (
            "a:\n\tb: 1\n",
            "found character '\\t' that cannot start any token at line 2",
        ),
        ("a: *missing\n", "found undefined alias 'missing' at line 1"),
    ],
)
def test_malformed_yaml_is_one_line_naming_problem_and_line(text, message):
    with raises_exactly(f"s.yaml: not valid YAML: {message}"):
        check_unique_keys(text, "s.yaml")


def test_python_tags_are_refused_not_run():
    with pytest.raises(ConfigError, match=r"^s\.yaml: not valid YAML: .* at line 1$"):
        check_unique_keys("a: !!python/object/apply:os.getcwd []\n", "s.yaml")


def test_the_safe_loader_is_left_as_it_was():
    # The '!' constructor belongs to the strict loader only.
    with pytest.raises(yaml.constructor.ConstructorError):
        yaml.safe_load("plant: !IdealPlant {}\n")
