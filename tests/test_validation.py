"""Tests of drake_wmr.systems.validation: the error vocabulary and validate_tree.

Every message has the form ``"<field> must <rule>, got <field>=<value!r>"``;
the tests compare whole messages, so a change of wording is a visible change.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from drake_wmr.systems.validation import (
    ConfigError,
    fail,
    require,
    require_choice,
    require_finite,
    require_in_open_interval,
    require_nonnegative,
    require_positive,
    require_vector,
    validate_tree,
)


def raises_exactly(message: str):
    """``pytest.raises`` for a ConfigError whose whole message is ``message``."""
    return pytest.raises(ConfigError, match=f"^{re.escape(message)}$")


# fail, require, ConfigError


def test_config_error_is_a_value_error():
    # Callers that predate ConfigError catch ValueError.
    assert issubclass(ConfigError, ValueError)


def test_fail_message_names_field_rule_and_value():
    with raises_exactly("tsmc.alpha must be odd, got tsmc.alpha=4"):
        fail("tsmc.alpha", 4, "be odd")


@pytest.mark.parametrize(
    "value, shown",
    [
        ("ideal", "'ideal'"),  # repr: a string is quoted
        (None, "None"),
        (math.nan, "nan"),
        (-math.inf, "-inf"),
        ([1.0, 2.0], "[1.0, 2.0]"),
        (True, "True"),
    ],
)
def test_fail_shows_the_value_by_repr(value, shown):
    with raises_exactly(f"x must hold, got x={shown}"):
        fail("x", value, "hold")


@pytest.mark.parametrize("condition", [True, 1, "yes", [0]])
def test_require_passes_on_a_truthy_condition(condition):
    assert require(condition, "x", 0, "hold") is None


@pytest.mark.parametrize("condition", [False, 0, "", []])
def test_require_fails_on_a_falsy_condition(condition):
    with raises_exactly("x must hold, got x=0"):
        require(condition, "x", 0, "hold")


# require_finite


@pytest.mark.parametrize(
    "value",
    [0, -3, 2.5, -1e300, np.float64(1.5), np.float32(0.25), np.int64(7), np.int32(-2)],
)
def test_require_finite_accepts_finite_numbers(value):
    assert require_finite("k", value) is None


@pytest.mark.parametrize(
    "value, shown",
    [
        (math.nan, "nan"),
        (math.inf, "inf"),
        (-math.inf, "-inf"),
        (np.float64("nan"), "np.float64(nan)"),
        (None, "None"),
        ("1.0", "'1.0'"),
        ([1.0], "[1.0]"),
        (1j, "1j"),
        (np.float32("inf"), "np.float32(inf)"),
    ],
)
def test_require_finite_rejects_non_finite_and_non_numbers(value, shown):
    with raises_exactly(f"k must be a finite number, got k={shown}"):
        require_finite("k", value)


BOOLS = [(True, "True"), (False, "False"), (np.bool_(True), "np.True_")]


# A bool is an int to Python, but ``true`` written for a gain is a mistake.
@pytest.mark.parametrize(
    "check",
    [
        require_finite,
        require_positive,
        require_nonnegative,
        lambda field, value: require_in_open_interval(field, value, -1.0, 2.0),
    ],
    ids=["finite", "positive", "nonnegative", "open_interval"],
)
@pytest.mark.parametrize("value, shown", BOOLS)
def test_number_checks_reject_a_bool(check, value, shown):
    with raises_exactly(f"k must be a finite number, got k={shown}"):
        check("k", value)


# require_positive, require_nonnegative


@pytest.mark.parametrize("value", [1e-300, 1, 5.0, np.int64(2), np.float32(0.5)])
def test_require_positive_accepts_positive(value):
    assert require_positive("l", value) is None


@pytest.mark.parametrize("value, shown", [(0, "0"), (0.0, "0.0"), (-1, "-1")])
def test_require_positive_rejects_zero_and_negative(value, shown):
    with raises_exactly(f"l must be positive, got l={shown}"):
        require_positive("l", value)


@pytest.mark.parametrize("value, shown", [(math.nan, "nan"), (math.inf, "inf")])
def test_require_positive_reports_non_finite_before_sign(value, shown):
    # inf > 0 holds; the finite rule must catch it first.
    with raises_exactly(f"l must be a finite number, got l={shown}"):
        require_positive("l", value)


@pytest.mark.parametrize("value", [0, 0.0, -0.0, 2.5])
def test_require_nonnegative_accepts_zero_and_positive(value):
    assert require_nonnegative("band", value) is None


def test_require_nonnegative_rejects_negative():
    with raises_exactly("band must be non-negative, got band=-0.001"):
        require_nonnegative("band", -0.001)


@pytest.mark.parametrize("value, shown", [(math.nan, "nan"), (math.inf, "inf")])
def test_require_nonnegative_rejects_non_finite(value, shown):
    with raises_exactly(f"band must be a finite number, got band={shown}"):
        require_nonnegative("band", value)


# require_in_open_interval


@pytest.mark.parametrize("value", [1e-9, 0.5, 1 - 1e-9])
def test_require_in_open_interval_accepts_inside(value):
    assert require_in_open_interval("gamma", value, 0.0, 1.0) is None


@pytest.mark.parametrize("value, shown", [(0.0, "0.0"), (1.0, "1.0"), (-2, "-2")])
def test_require_in_open_interval_rejects_ends_and_outside(value, shown):
    with raises_exactly(f"gamma must lie in (0, 1), got gamma={shown}"):
        require_in_open_interval("gamma", value, 0.0, 1.0)


def test_require_in_open_interval_formats_bounds_compactly():
    with raises_exactly("h must lie in (0.001, 1e+06), got h=0"):
        require_in_open_interval("h", 0, 1e-3, 1e6)


@pytest.mark.parametrize("value, shown", [(math.nan, "nan"), (-math.inf, "-inf")])
def test_require_in_open_interval_rejects_non_finite(value, shown):
    with raises_exactly(f"gamma must be a finite number, got gamma={shown}"):
        require_in_open_interval("gamma", value, -math.inf, math.inf)


# require_choice

PLANTS = ("contact", "ideal")


@pytest.mark.parametrize("value", PLANTS)
def test_require_choice_accepts_a_choice(value):
    assert require_choice("plant", value, PLANTS) is None


@pytest.mark.parametrize(
    "value, shown",
    [("Contact", "'Contact'"), ("", "''"), (None, "None"), (["ideal"], "['ideal']")],
)
def test_require_choice_rejects_others_exactly(value, shown):
    # Case matters; an unhashable value is reported, not a TypeError.
    with raises_exactly(f"plant must be one of contact, ideal, got plant={shown}"):
        require_choice("plant", value, PLANTS)


# require_vector


@pytest.mark.parametrize(
    "value",
    [
        [1.0, 2.0],
        (0, -3.5),
        np.array([6.0, 6.0]),
        np.array([6.0, 6.0], dtype=np.float32),
        np.array([1, 2]),
        [np.float64(1.0), 2],
        [np.int64(1), np.float32(2.0)],
    ],
)
def test_require_vector_accepts_finite_sequences_of_the_size(value):
    assert require_vector("K_r", value, 2) is None


@pytest.mark.parametrize(
    "value, shown",
    [
        (6.0, "6.0"),
        (None, "None"),
        (3, "3"),
        (True, "True"),
        (np.array(6.0), "array(6.)"),
    ],
)
def test_require_vector_names_the_field_for_a_scalar(value, shown):
    with raises_exactly(f"K_r must be a list of 2 numbers, got K_r={shown}"):
        require_vector("K_r", value, 2)


@pytest.mark.parametrize(
    "value, shown",
    [
        # A mapping iterates over its keys, a string over its characters.
        ({"R": 1.0, "L": 2.0}, "{'R': 1.0, 'L': 2.0}"),
        ({1.0: "a", 2.0: "b"}, "{1.0: 'a', 2.0: 'b'}"),
        ("ab", "'ab'"),
        (b"ab", "b'ab'"),
        ({1.0, 2.0}, "{1.0, 2.0}"),  # unordered: which entry is which wheel?
    ],
)
def test_require_vector_rejects_mappings_strings_and_sets(value, shown):
    with raises_exactly(f"K_r must be a list of 2 numbers, got K_r={shown}"):
        require_vector("K_r", value, 2)


def test_require_vector_rejects_a_generator():
    # A generator is used up by the check; the caller would get nothing.
    value = (x for x in [1.0, 2.0])
    with raises_exactly(f"K_r must be a list of 2 numbers, got K_r={value!r}"):
        require_vector("K_r", value, 2)


def test_require_vector_rejects_a_two_dimensional_array():
    value = np.ones((1, 2))
    with raises_exactly(f"K_r must be a list of 2 numbers, got K_r={value!r}"):
        require_vector("K_r", value, 2)


@pytest.mark.parametrize(
    "value, shown",
    [([1.0], "[1.0]"), ([1.0, 2.0, 3.0], "[1.0, 2.0, 3.0]"), ([], "[]")],
)
def test_require_vector_rejects_the_wrong_size(value, shown):
    with raises_exactly(f"K_r must have 2 entries, got K_r={shown}"):
        require_vector("K_r", value, 2)


@pytest.mark.parametrize(
    "value, shown, index",
    [
        ([1.0, math.nan], "[1.0, nan]", 1),
        ([math.inf, 1.0], "[inf, 1.0]", 0),
        ([1.0, None], "[1.0, None]", 1),
        ([1.0, "2"], "[1.0, '2']", 1),
        ([True, 1.0], "[True, 1.0]", 0),
        ([1.0, np.bool_(False)], "[1.0, np.False_]", 1),
        (np.array([True, True]), "array([ True,  True])", 0),
        ([math.nan, None], "[nan, None]", 0),  # the first bad entry is named
    ],
)
def test_require_vector_names_the_first_bad_entry(value, shown, index):
    with raises_exactly(
        f"K_r must contain only finite numbers, got K_r={shown} (entry {index})"
    ):
        require_vector("K_r", value, 2)


def test_require_vector_checks_the_size_before_the_entries():
    with raises_exactly("K_r must have 2 entries, got K_r=[nan]"):
        require_vector("K_r", [math.nan], 2)


def test_fail_appends_where_in_the_value_the_rule_breaks():
    with raises_exactly("q must be finite, got q=[0, nan] (entry 1)"):
        fail("q", [0, math.nan], "be finite", where="entry 1")


# validate_tree


@dataclasses.dataclass
class Gains:
    l: float = 5.0
    alpha: int = 3

    def validate(self):
        require_positive("l", self.l)
        require(self.alpha % 2 == 1, "alpha", self.alpha, "be odd")


@dataclasses.dataclass
class Plant:
    # No validate(): the walk must still look inside it.
    gains: Gains = dataclasses.field(default_factory=Gains)


@dataclasses.dataclass
class Config:
    gains: Gains = dataclasses.field(default_factory=Gains)
    plant: Plant = dataclasses.field(default_factory=Plant)
    stages: list = dataclasses.field(default_factory=list)
    pair: tuple = ()
    period: float = 1e-3

    def validate(self):
        require_positive("period", self.period)


def test_validate_tree_returns_the_same_object():
    config = Config(stages=[Gains()])
    assert validate_tree(config) is config


@pytest.mark.parametrize("value", [None, 3, "text", [Gains(l=-1.0)], {"a": 1}])
def test_validate_tree_returns_non_dataclasses_unchanged(value):
    assert validate_tree(value) is value


def test_validate_tree_prefixes_a_top_level_error():
    with raises_exactly("config.period must be positive, got period=0"):
        validate_tree(Config(period=0))


def test_validate_tree_uses_the_given_name():
    with raises_exactly("scenario.period must be positive, got period=-1"):
        validate_tree(Config(period=-1), "scenario")


def test_validate_tree_names_the_dotted_path_of_a_nested_dataclass():
    with raises_exactly("config.gains.alpha must be odd, got alpha=4"):
        validate_tree(Config(gains=Gains(alpha=4)))


def test_validate_tree_prefixes_an_error_about_a_bool():
    with raises_exactly("config.gains.l must be a finite number, got l=True"):
        validate_tree(Config(gains=Gains(l=True)))


def test_validate_tree_keeps_the_entry_of_a_vector_error():
    @dataclasses.dataclass
    class Smc:
        K_r: list = dataclasses.field(default_factory=lambda: [6.0, 6.0])

        def validate(self):
            require_vector("K_r", self.K_r, 2)

    with raises_exactly(
        "smc.K_r must contain only finite numbers, got K_r=[6.0, inf] (entry 1)"
    ):
        validate_tree(Smc(K_r=[6.0, math.inf]), "smc")


def test_validate_tree_walks_through_a_dataclass_without_validate():
    config = Config(plant=Plant(gains=Gains(l=math.nan)))
    with raises_exactly("config.plant.gains.l must be a finite number, got l=nan"):
        validate_tree(config)


def test_validate_tree_indexes_a_list_of_dataclasses():
    config = Config(stages=[Gains(), Gains(), Gains(l=0.0)])
    with raises_exactly("config.stages[2].l must be positive, got l=0.0"):
        validate_tree(config)


def test_validate_tree_indexes_a_tuple_of_dataclasses():
    config = Config(pair=(Gains(alpha=2), Gains()))
    with raises_exactly("config.pair[0].alpha must be odd, got alpha=2"):
        validate_tree(config)


def test_validate_tree_skips_non_dataclass_items_of_a_list():
    assert validate_tree(Config(stages=[1, "a", None, Gains()])).stages[-1] == Gains()


def test_validate_tree_reports_the_innermost_error_first():
    # Children are validated before their parent, and the prefix is added once.
    config = Config(gains=Gains(l=-2.0), period=0)
    with raises_exactly("config.gains.l must be positive, got l=-2.0"):
        validate_tree(config)


def test_validate_tree_validates_fields_set_after_construction():
    # yaml_load_typed sets fields after __init__; validate_tree sees them.
    config = Config()
    config.gains.alpha = 6
    with raises_exactly("config.gains.alpha must be odd, got alpha=6"):
        validate_tree(config)


def test_validate_tree_lets_other_exceptions_through_unchanged():
    @dataclasses.dataclass
    class Broken:
        def validate(self):
            raise KeyError("not a ConfigError")

    with pytest.raises(KeyError, match="not a ConfigError"):
        validate_tree(Broken())


def test_require_choice_rejects_a_bool():
    with raises_exactly("plant must be one of contact, ideal, got plant=True"):
        require_choice("plant", True, PLANTS)
