"""Weights: defaults, validation, mapping."""

from __future__ import annotations

import math

import pytest

from arctic_core.config import WEIGHT_SPECS, ConcDirection, Weights, weight_spec
from arctic_core.errors import InvalidInputError


def test_defaults_match_specs() -> None:
    w = Weights()
    for spec in WEIGHT_SPECS:
        assert getattr(w, spec.name) == spec.default
        assert spec.low <= spec.default <= spec.high
    assert w.conc_direction is ConcDirection.HIGH
    assert hash(w) == hash(Weights())


@pytest.mark.parametrize("name", ["W_thick", "K_safety", "W_turn", "W_len", "W_dist"])
@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_negative_or_nan_weight_rejected(name: str, bad: float) -> None:
    with pytest.raises(InvalidInputError, match=name):
        Weights(**{name: bad})


def test_h_must_be_positive() -> None:
    with pytest.raises(InvalidInputError, match="H"):
        Weights(H=0.0)


def test_window_order_and_integers() -> None:
    with pytest.raises(InvalidInputError, match="L_min"):
        Weights(L_min=50, L_max=10)
    with pytest.raises(InvalidInputError, match="whole number"):
        Weights(L_min=2.5)
    assert Weights(L_min=3.0).L_min == 3


def test_from_mapping_rejects_unknown() -> None:
    with pytest.raises(InvalidInputError, match="W_thik"):
        Weights.from_mapping({"W_thik": 1})
    w = Weights.from_mapping({"W_turn": 7, "conc_direction": "paper"})
    assert w.W_turn == 7 and w.conc_direction is ConcDirection.PAPER
    assert Weights.from_mapping(w.to_dict()) == w


def test_bad_conc_direction() -> None:
    with pytest.raises(InvalidInputError, match="conc_direction"):
        Weights(conc_direction="sideways")  # type: ignore[arg-type]


def test_weight_spec_lookup() -> None:
    assert weight_spec("W_turn").group == "Geometry"
    with pytest.raises(InvalidInputError):
        weight_spec("nope")


@pytest.mark.parametrize("spec", WEIGHT_SPECS, ids=lambda s: s.name)
def test_weights_outside_their_documented_range_are_rejected_with_it(spec) -> None:
    above = spec.high + max(1.0, abs(spec.high))
    with pytest.raises(InvalidInputError, match=rf"`{spec.name}` = .* outside its range {spec.low:g}\.\.{spec.high:g}"):
        Weights(**{spec.name: above})
    if spec.low > 0:
        with pytest.raises(InvalidInputError, match=spec.name):
            Weights(**{spec.name: spec.low / 2})
    for edge in (spec.low, spec.high):  # the bounds themselves are allowed (L_min <= L_max kept)
        extra = {"L_max": 0} if spec.name == "L_min" else {}
        assert getattr(Weights(**{spec.name: edge}, **extra), spec.name) == edge


@pytest.mark.parametrize("bad", [-1.0, math.nan, 31.0, True])
def test_max_thick_m_is_a_thickness(bad: float) -> None:
    with pytest.raises(InvalidInputError, match="max_thick_m"):
        Weights(max_thick_m=bad)


def test_max_cells_default_and_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    from arctic_core import config

    monkeypatch.delenv(config.MAX_CELLS_ENV, raising=False)
    assert config.max_cells() == config.DEFAULT_MAX_CELLS == 1_500_000
    monkeypatch.setenv(config.MAX_CELLS_ENV, "3_000_000")
    assert config.max_cells() == 3_000_000
    monkeypatch.setenv(config.MAX_CELLS_ENV, "lots")
    with pytest.raises(InvalidInputError, match="ARCTIC_ROUTE_MAX_CELLS='lots'"):
        config.max_cells()
