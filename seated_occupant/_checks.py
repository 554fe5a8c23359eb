"""Argument checks shared by every module, with one message style: ``"what: value unit, expected ..."``.

A bool is never a number here (``True`` is an ``int`` to Python, never a sample rate to a person);
numpy scalars are numbers. Values in messages are plain (``0.5``, not ``np.float64(0.5)``) and
anything unbounded (a long string, a huge integer, a nested structure) is cut to a readable length
with its full length stated, so a message is always one short line.
"""

from __future__ import annotations

import math
import numbers
import sys
from typing import TYPE_CHECKING, Any

from seated_occupant.errors import InputSignalError, ParameterError
from seated_occupant.limits import MAX_SAMPLE_RATE_HZ

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

__all__ = ["as_float_array", "describe", "finite_samples", "integer", "number", "positive", "refuse", "sample_rate",
           "within"]

_MAX_SHOWN = 60  # characters of a value shown in a message


def _is_bool(value: object) -> bool:
    """A Python or numpy bool. numpy is looked at only once something imported it (before, no value can be a
    numpy bool), so that this module imports no numpy: the node's parameter table and --help use it."""
    if isinstance(value, bool):
        return True
    numpy = sys.modules.get("numpy")
    return numpy is not None and isinstance(value, numpy.bool_)


def describe(value: object, *, limit: int = _MAX_SHOWN) -> str:
    """``value`` for a message: a plain number, or its repr cut to ``limit`` characters (length stated)."""
    if isinstance(value, numbers.Integral) and not _is_bool(value):
        value = int(value)
        if value.bit_length() > 64:  # str() of a 400-digit int is fine, but unreadable
            return f"an integer of {len(str(abs(value)))} digits"
        return str(value)
    if isinstance(value, numbers.Real) and not _is_bool(value):
        return repr(float(value))
    text = repr(value)
    if len(text) > limit:
        return f"{text[:limit]}... ({len(text)} characters)"
    return text


def _reject(what: str, value: object, unit: str, expected: str, error: type[Exception], reason: str = "") -> Exception:
    shown = describe(value)
    if _is_bool(value):
        shown += " (a bool)"
    elif not isinstance(value, numbers.Real):
        shown += f" (a {type(value).__name__})"
    elif unit and not shown.startswith("an integer of"):
        shown += f" {unit}"
    return error(f"{what}: {shown}{f' {reason}' if reason else ''}, expected {expected}")


def refuse(what: str, value: object, expected: str, *, unit: str = "", reason: str = "",
           error: type[Exception] = ParameterError) -> Exception:
    """The error (to raise) for ``value`` of ``what`` in this module's style: ``"what: value unit reason,
    expected ..."``, e.g. ``parameter 'max_gap_s': '0.1' (a str) is not a number, expected a finite number in
    [0.001, 10] s``; ``reason`` may be empty."""
    return _reject(what, value, unit, expected, error, reason)


def number(what: str, value: object, *, unit: str = "", error: type[Exception] = ParameterError) -> float:
    """``value`` as a finite float; bools, non-numbers and NaN/inf raise ``error``."""
    if _is_bool(value) or not isinstance(value, numbers.Real):
        raise _reject(what, value, unit, f"a finite number{_in(unit)}", error)
    try:
        result = float(value)
    except OverflowError:  # an int beyond the float range
        result = math.inf
    if not math.isfinite(result):
        raise _reject(what, value, unit, f"a finite number{_in(unit)}", error)
    return result


def positive(what: str, value: object, *, unit: str = "", error: type[Exception] = ParameterError) -> float:
    """``value`` as a finite float > 0."""
    return within(what, value, low=0.0, low_inclusive=False, unit=unit, error=error)


def within(what: str, value: object, *, low: float = -math.inf, high: float = math.inf, low_inclusive: bool = True,
           high_inclusive: bool = True, unit: str = "", error: type[Exception] = ParameterError) -> float:
    """``value`` as a finite float in the interval from ``low`` to ``high`` (each end open or closed)."""
    interval = _interval(low, high, low_inclusive, high_inclusive, unit)
    expected = f"a finite number {interval}" if interval else "a finite number"
    try:
        result = number(what, value, unit=unit, error=error)
    except error:
        raise _reject(what, value, unit, expected, error) from None
    low_ok = result >= low if low_inclusive else result > low
    high_ok = result <= high if high_inclusive else result < high
    if not (low_ok and high_ok):
        raise _reject(what, value, unit, expected, error)
    return result


def integer(what: str, value: object, *, minimum: int, error: type[Exception] = ParameterError) -> int:
    """``value`` as an int >= ``minimum`` (bools and floats refused)."""
    if _is_bool(value) or not isinstance(value, numbers.Integral) or int(value) < minimum:
        raise _reject(what, value, "", f"an integer >= {minimum}", error)
    return int(value)


def sample_rate(value: object, *, what: str = "sample rate", minimum_hz: float = 0.0,
                error: type[Exception] = ParameterError) -> float:
    """A sample rate in Hz: finite, above ``minimum_hz`` (inclusive when it is not 0), at most
    :data:`~seated_occupant.limits.MAX_SAMPLE_RATE_HZ`."""
    return within(what, value, low=minimum_hz, low_inclusive=minimum_hz > 0, high=MAX_SAMPLE_RATE_HZ, unit="Hz",
                  error=error)


def finite_samples(what: str, samples: NDArray[np.float64], *, offset: int = 0, suffix: str = "") -> None:
    """Raise :class:`InputSignalError` naming the first NaN/inf sample of ``samples`` (any shape).

    ``offset``: index of the first sample in a stream (named too); ``suffix``: what happens to the data.
    """
    import numpy as np

    # A sum is non-finite if any sample is: a cheap test for the common, clean case.
    with np.errstate(over="ignore", invalid="ignore"):
        total = float(np.sum(samples)) if samples.size else 0.0
    if math.isfinite(total):
        return
    bad = np.flatnonzero(~np.isfinite(samples))
    if not bad.size:  # the sum overflowed, the samples are finite
        return
    where = tuple(int(i) for i in np.unravel_index(int(bad[0]), samples.shape))
    label = f"sample {where[0]}" + (f" (sample {offset + where[0]} of the stream)" if offset else "")
    if samples.ndim == 2:
        label += f", channel {where[1]}"
    tail = f" ({suffix})" if suffix else ""
    raise InputSignalError(f"{what}: {label} is {describe(samples[where])}, expected finite samples{tail}")


def _in(unit: str) -> str:
    return f" in {unit}" if unit else ""


def _interval(low: float, high: float, low_inclusive: bool, high_inclusive: bool, unit: str) -> str:
    suffix = f" {unit}" if unit else ""
    if high == math.inf and low == -math.inf:
        return f"in {unit}" if unit else ""
    if high == math.inf:
        return f"{'>=' if low_inclusive else '>'} {low:g}{suffix}"
    if low == -math.inf:
        return f"{'<=' if high_inclusive else '<'} {high:g}{suffix}"
    return f"in {'[' if low_inclusive else '('}{low:g}, {high:g}{']' if high_inclusive else ')'}{suffix}"


# Any: anything array-like; checked here
def as_float_array(what: str, values: Any, *, error: type[Exception] = InputSignalError) -> NDArray[np.float64]:
    """``values`` as a float64 array; anything that is not numbers raises ``error`` naming ``what``."""
    import numpy as np

    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what}: {describe(values)} (a {type(values).__name__}), expected numbers") from None
