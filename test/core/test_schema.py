"""One description of a parameter: ranges, choices, and the fields that declare them."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from wolfhunt_ros.core.scenario import PARAM_SECTIONS, WsaParams
from wolfhunt_ros.core.schema import Bound, Param, param, params_of


@pytest.mark.parametrize(("bound", "integer", "text"), [
    (Bound(0.0, 1.0), False, "[0, 1]"),
    (Bound(0.0, None, low_open=True), False, "(0, inf)"),
    (Bound(None, 2.5, high_open=True), False, "(-inf, 2.5)"),
    (Bound(0.01, 3600.0), False, "[0.01, 3600]"),
    (Bound(-1, float(2**62)), True, "[-1, 4611686018427387904]"),
    (Bound(1.0, None), True, "[1, inf)"),
])
def test_a_bound_is_written_in_interval_notation(bound, integer, text):
    assert bound.describe(integer) == text


@pytest.mark.parametrize(("value", "inside"), [(0.0, False), (1e-9, True), (1.0, False),
                                               (0.5, True)])
def test_an_open_bound_leaves_out_its_ends(value, inside):
    assert Bound(0.0, 1.0, low_open=True, high_open=True).contains(value) is inside


def test_a_param_says_what_is_allowed_and_why_a_value_is_not():
    number = Param(0.5, "a fraction", bound=Bound(0.0, 1.0), name="share")
    choice = Param("a", "a letter", choices=("a", "b"), name="letter")
    free = Param("", "any text", name="note")
    assert (number.allowed(), choice.allowed(), free.allowed()) == ("[0, 1]", "a, b", "any")
    assert number.problem(1.5) == "share must be in [0, 1], got 1.5"
    assert choice.problem("c") == "letter must be one of a, b, got 'c'"
    assert number.problem(1.0) is None and choice.problem("b") is None
    assert free.problem("anything") is None


def test_a_param_is_integer_when_its_default_is():
    assert Param(3, "count").integer
    assert not Param(3.0, "length").integer
    assert not Param(True, "flag").integer


def test_params_of_reads_the_fields_declared_with_param_in_order_and_named():
    @dataclass(frozen=True)
    class Section:
        gain: float = param(2.0, description="a gain", bound=Bound(0.0, None), symbol="k")
        steps: int = param(4, description="steps", unit="-")

    gain, steps = params_of(Section)
    assert (gain.name, gain.default, gain.symbol, gain.bound) == ("gain", 2.0, "k",
                                                                  Bound(0.0, None))
    assert (steps.name, steps.unit, steps.integer) == ("steps", "-", True)


def test_every_scenario_parameter_is_declared_with_its_meaning():
    for cls in PARAM_SECTIONS.values():
        for p in params_of(cls):
            assert p.description and (p.bound is not None or p.choices), p.name
    assert params_of(WsaParams)[0].symbol == "λ"
