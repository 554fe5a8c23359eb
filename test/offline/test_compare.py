"""The live-against-offline comparison of one message's numbers: a NaN ("no reading") equals a NaN in the same
place only."""

from __future__ import annotations

import math

import numpy as np

from seated_occupant.offline.compare import _largest_difference


def test_nan_in_the_same_place_is_equal_and_elsewhere_is_a_difference() -> None:
    nan = math.nan
    assert _largest_difference(np.array([nan, 0.5, 1.0]), np.array([nan, 0.5, 1.0])) == 0.0
    assert _largest_difference(np.array([nan, 0.5, 1.25]), np.array([nan, 0.5, 1.0])) == 0.25
    assert _largest_difference(np.array([nan, 0.5, 1.0]), np.array([0.0, 0.5, 1.0])) == math.inf
    assert _largest_difference(np.array([nan, nan]), np.array([nan, nan])) == 0.0
