"""Feature domains: the one encoding every learner uses (scale, encode, difference, contains)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hitab.errors import DefinitionError
from hitab.model.features import Column, Domain, encode

DIST = Domain.continuous(-2.0, 8.0)
ANGLE = Domain.toroidal(360.0)
ZONE = Domain.categorical(["a", "b", "c"])
ON = Domain.boolean()


def test_scale_is_by_the_range_and_not_clipped() -> None:
    assert DIST.scale(np.array([-2.0, 3.0, 8.0, 18.0])).tolist() == [0.0, 0.5, 1.0, 2.0]
    with pytest.raises(DefinitionError, match="only continuous"):
        ANGLE.scale(np.array([1.0]))


def test_encode_per_kind() -> None:
    assert DIST.encode(np.array([3.0])).tolist() == [[0.5]]
    assert ZONE.encode(np.array([2.0, 0.0, 1.5])).tolist() == [[0, 0, 1], [1, 0, 0], [0, 0, 0]]
    assert ON.encode(np.array([1.0, 0.0])).tolist() == [[1.0], [0.0]]
    # Angles: points of a circle of diameter 1, inside [0, 1] by default, around 0 on request.
    inside = ANGLE.encode(np.array([0.0, 90.0, 180.0, 360.0]))
    assert np.allclose(inside, [[1.0, 0.5], [0.5, 1.0], [0.0, 0.5], [1.0, 0.5]])
    around = ANGLE.encode(np.array([0.0, 180.0]), circle_centre=0.0)
    assert np.allclose(around, [[0.5, 0.0], [-0.5, 0.0]])
    assert math.dist(*inside[[0, 2]]) == pytest.approx(1.0)  # opposite angles are 1 apart
    assert [d.width for d in (DIST, ANGLE, ZONE, ON)] == [1, 2, 3, 1]


def test_encode_columns_side_by_side() -> None:
    cols = [Column(n, d) for n, d in (("d", DIST), ("angle", ANGLE), ("zone", ZONE), ("on", ON))]
    E = encode(np.array([[3.0, 90.0, 1.0, 1.0]]), cols)
    assert np.allclose(E, [[0.5, 0.5, 1.0, 0.0, 1.0, 0.0, 1.0]])
    assert encode(np.zeros((4, 0)), []).shape == (4, 0)


def test_difference_per_kind() -> None:
    assert DIST.difference(np.array([3.0]), np.array([-2.0, 8.0])).tolist() == [[0.5, -0.5]]
    # The short way round: 350 to 10 is 20 degrees; half a period is 1.
    arc = ANGLE.difference(np.array([350.0]), np.array([10.0, 170.0]))
    assert np.allclose(arc, [[20 / 180, 1.0]])
    assert ZONE.difference(np.array([0.0, 2.0]), np.array([0.0, 1.0])).tolist() == [
        [0.0, 1.0],
        [1.0, 1.0],
    ]
    assert ON.difference(np.array([1.0]), np.array([1.0, 0.0])).tolist() == [[0.0, 1.0]]


def test_difference_of_a_row_alone_equals_it_in_a_batch() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.uniform(-5, 400, 30), rng.uniform(-5, 400, 11)
    for dom in (DIST, ANGLE):
        whole = dom.difference(a, b)
        for i in range(a.size):
            assert dom.difference(a[i : i + 1], b)[0].tobytes() == whole[i].tobytes()


def test_contains() -> None:
    values = np.array([0.0, 1.0, 2.0, 2.5, -1.0, 3.0, 359.9, 360.0, math.inf])
    assert ZONE.contains(values).tolist() == [1, 1, 1, 0, 0, 0, 0, 0, 0]
    assert ON.contains(values).tolist() == [1, 1, 0, 0, 0, 0, 0, 0, 0]
    assert ANGLE.contains(values).tolist() == [1, 1, 1, 1, 0, 1, 1, 0, 0]
    assert DIST.contains(values).tolist() == [1, 1, 1, 1, 1, 1, 1, 1, 0]
