"""One way to check an argument: every public entry point refuses a bool, NaN or out-of-range rate with
the same message style, "what: value, expected ..."."""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant import _checks
from seated_occupant.comfort.metrics import ChannelSpec, WeightedMetricsStream, axis_metrics
from seated_occupant.comfort.resample import StreamingResampler, resample_uniform
from seated_occupant.comfort.transmissibility import StreamingTransmissibility, estimate_transmissibility
from seated_occupant.comfort.weighting import Weighting, WeightingFilter, apply_weighting, design_weighting
from seated_occupant.errors import ParameterError
from seated_occupant.limits import MAX_SAMPLE_RATE_HZ

if TYPE_CHECKING:
    from collections.abc import Callable

SIGNAL = np.sin(np.arange(4000) / 10.0)
RATE_USERS: dict[str, Callable[[object], object]] = {
    "design_weighting": lambda rate: design_weighting(Weighting.WK, rate),  # type: ignore[arg-type]
    "apply_weighting": lambda rate: apply_weighting(SIGNAL, Weighting.WK, rate),  # type: ignore[arg-type]
    "WeightingFilter": lambda rate: WeightingFilter(Weighting.WD, rate),  # type: ignore[arg-type]
    "axis_metrics": lambda rate: axis_metrics(SIGNAL, rate, weighting=Weighting.WK),  # type: ignore[arg-type]
    "WeightedMetricsStream": lambda rate: WeightedMetricsStream(rate, [ChannelSpec("z", 0, None)]),  # type: ignore[arg-type]
    "estimate_transmissibility": lambda rate: estimate_transmissibility(SIGNAL, SIGNAL, rate),  # type: ignore[arg-type]
    "StreamingTransmissibility": lambda rate: StreamingTransmissibility(rate),  # type: ignore[arg-type]
    "resample_uniform": lambda rate: resample_uniform([0.0, 1.0, 2.0], [0.0, 1.0, 2.0], rate_hz=rate),  # type: ignore[arg-type]
    "StreamingResampler": lambda rate: StreamingResampler(rate_hz=rate),  # type: ignore[arg-type]
}
STYLE = re.compile(r"^[^:]+: .+, expected .+$")


@pytest.mark.parametrize("user", sorted(RATE_USERS))
@pytest.mark.parametrize("rate", [True, math.nan, -100.0, 0.0, 2 * MAX_SAMPLE_RATE_HZ, "100", 10**400])
def test_every_rate_is_checked_the_same_way(user: str, rate: object) -> None:
    with pytest.raises(ParameterError) as caught:
        RATE_USERS[user](rate)
    message = str(caught.value)
    assert STYLE.match(message) and "\n" not in message and len(message) < 200, message
    if isinstance(rate, bool):
        assert "(a bool)" in message


def test_describe_keeps_messages_short_and_plain() -> None:
    assert _checks.describe(np.float64(0.5)) == "0.5"
    assert _checks.describe(np.int64(3)) == "3"
    assert _checks.describe(10**400) == "an integer of 401 digits"
    long = _checks.describe("x" * 10_000)
    assert long.endswith("... (10002 characters)") and len(long) < 100


def test_finite_samples_names_the_first_bad_one() -> None:
    _checks.finite_samples("z", np.array([1.0, 2.0]))
    with pytest.raises(Exception, match=r"^z: sample 2 \(sample 12 of the stream\) is nan, expected finite samples$"):
        _checks.finite_samples("z", np.array([1.0, 2.0, np.nan]), offset=10)
    with pytest.raises(Exception, match=r"sample 1, channel 0 is inf"):
        _checks.finite_samples("xy", np.array([[1.0, 2.0], [np.inf, 1.0]]))
    _checks.finite_samples("big", np.array([1e308, 1e308]))  # the sum overflows, the samples are finite
