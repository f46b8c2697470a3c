"""Declared fields (``drake_contact.declared``): the scenario's modulation block is made from the
law's parameters' declarations, and one check refuses what a declaration does not allow."""

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest

from drake_contact.declared import Rule, block_with, check_block, declaration, declared
from drake_contact.law import ModulationParams
from drake_contact.scenario import ModulationConfig
from drake_contact.scenario.build import make_params


def test_modulation_block_is_made_from_the_law_parameters():
    params = {f.name: f for f in dataclasses.fields(ModulationParams)}
    block = {f.name: f for f in dataclasses.fields(ModulationConfig)}
    for name, f in params.items():
        assert name in block
        assert block[name].default == f.default
        assert declaration(block[name]) is declaration(f)  # the one declaration, not a copy
    # the block's own fields are declared too, and none shadows a parameter
    own = set(block) - set(params)
    assert own == {"enabled", "baseline", "normal_limits"}
    assert all(declaration(block[n]).doc for n in block)


def test_make_params_copies_every_field():
    rng = np.random.default_rng(0)
    m = ModulationConfig(
        rho=0.2, omega=3.0, contact_force=rng.uniform(0.1, 2), slide_speed=0.05,
        Sigma=[[2.0, 0.0], [0.0, 1.0]], contact_detection="either",
    )  # fmt: skip
    p = make_params(m)
    for f in dataclasses.fields(ModulationParams):
        assert np.array_equal(np.asarray(getattr(p, f.name)), np.asarray(getattr(m, f.name)))


def test_a_field_added_to_the_parameters_is_one_of_the_block():
    @dataclass(frozen=True)
    class Params:
        gain: float = declared(1.0, unit="N", gt=0.0, doc="a gain")
        sensor: str = declared("wrist", choices=("wrist", "tip"), doc="where it is measured")

    @block_with(Params, before=("enabled",))
    class Block:
        """A block."""

        enabled: bool = declared(True, doc="on")
        extra: list[float] | None = declared(None, size=2, doc="two numbers")

    assert [f.name for f in dataclasses.fields(Block)] == ["enabled", "gain", "sensor", "extra"]
    assert Block.__doc__ == "A block."
    b = Block(gain=2.0)
    assert b.gain == 2.0 and b.sensor == "wrist"
    check_block(Block, b, "block.")
    with pytest.raises(ValueError, match=r"^block\.gain = -1\.0 is invalid: allowed > 0"):
        check_block(Block, dataclasses.replace(b, gain=-1.0), "block.")
    with pytest.raises(ValueError, match=r"^block\.sensor = 'elbow' is invalid: allowed one of"):
        check_block(Block, {"sensor": "elbow"}, "block.")
    with pytest.raises(ValueError, match=r"^block\.extra = \[1\.0\] is invalid"):
        check_block(Block, {"extra": [1.0]}, "block.")


def test_rules_name_the_field_they_are_declared_beside():
    @dataclass
    class Pair:
        low: float = declared(0.0)
        high: float = declared(
            1.0,
            rules=(
                Rule(lambda b, root: b.low <= b.high, ">= {prefix}low = {low}", reads=("low",)),
            ),
        )

    with pytest.raises(
        ValueError, match=r"^pair\.high = 0\.5 is invalid: allowed >= pair\.low = 2"
    ):
        check_block(Pair, {"low": 2.0, "high": 0.5}, "pair.")
    # a rule that reads a field derived later is left to the check after the derivation
    check_block(Pair, {"low": 2.0, "high": 0.5}, "pair.", derived=frozenset({"low"}))


@pytest.mark.parametrize(
    "value", [float("nan"), float("inf"), -float("inf"), "1", [1.0], True, None]
)
def test_a_float_field_refuses_what_is_not_a_finite_number(value):
    with pytest.raises(ValueError, match=r"^modulation\.omega = .* is invalid: allowed"):
        ModulationParams(omega=value)
