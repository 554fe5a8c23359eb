"""Field SEAT (ISO 10326-1:2016 Formula 2) against the value expected from the cushion transfer and the floor
spectrum, the sliding window, the floor threshold, re-chunking and the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seated_occupant.comfort.axes import Axis, RotationAxis
from seated_occupant.comfort.seat_factor import (
    DEFAULT_MIN_FLOOR_RMS_MPS2,
    FIELD_SEAT_LABEL,
    SeatFactorStream,
    record_seat_factor,
)
from seated_occupant.comfort.weighting import Weighting, analog_response
from seated_occupant.errors import InputSignalError, ParameterError
from seated_occupant.synthetic import signals
from seated_occupant.synthetic.sensors import SdofTransfer, SensorSpec, SyntheticSensor, synthetic_sensors

FS = 1000.0
MEMS = 100e-6 * 9.80665  # m/s^2/sqrt(Hz)


def _sdof(f: np.ndarray, fn: float, zeta: float) -> np.ndarray:
    s, w = 2j * np.pi * f, 2 * np.pi * fn
    return (2 * zeta * w * s + w * w) / (s * s + 2 * zeta * w * s + w * w)


def _expected(floor: np.ndarray, fn: float, zeta: float) -> float:
    """sqrt(sum |X H Wk|^2 / sum |X Wk|^2) over the realised floor record's bins (ISO 10326-1 Formula 2 for a
    linear seat: the weighted seat power over the weighted floor power)."""
    f = np.fft.rfftfreq(floor.size, 1 / FS)
    power = np.abs(np.fft.rfft(floor) * analog_response(Weighting.WK, f)) ** 2
    return math.sqrt(float(np.sum(power * np.abs(_sdof(f, fn, zeta)) ** 2) / np.sum(power)))


def _floor_and_seat(duration_s: float, fn: float = 4.0, zeta: float = 0.25, seed: int = 10326):
    rng = np.random.default_rng(seed)
    floor = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=duration_s, rate_hz=FS, rng=rng)
    seat = synthetic_sensors(floor, rng=rng, sensors={SyntheticSensor.SEAT: SensorSpec(FS, MEMS)},
                             cushion=SdofTransfer(fn, zeta))[SyntheticSensor.SEAT]
    return floor.acceleration, seat.acceleration[:, 2]


@pytest.fixture(scope="module")
def cushion_record() -> tuple[np.ndarray, np.ndarray]:
    return _floor_and_seat(300.0)


def test_cumulative_seat_is_the_one_the_cushion_and_floor_spectrum_give(cushion_record) -> None:
    floor, seat = cushion_record
    snapshot = record_seat_factor(floor, seat, FS)
    expected = _expected(floor, 4.0, 0.25)
    # The continuous flat-spectrum value of this cushion is 0.8822 (research-18 section 6).
    assert expected == pytest.approx(0.8822, abs=2e-4)
    value = snapshot.seat()
    assert value is not None and value == pytest.approx(expected, rel=2e-3)  # the issue asks for 2 %
    z = snapshot.cumulative[0]
    assert z.weighting is Weighting.WK and z.duration_s == pytest.approx(300.0)
    # Gaussian-like input: the VDV ratio is the r.m.s. SEAT within about 1 %.
    assert z.vdv_ratio is not None and z.vdv_ratio == pytest.approx(expected, rel=0.015)
    assert snapshot.label == FIELD_SEAT_LABEL and "not a laboratory SEAT" in snapshot.as_dict()["label"]


def test_an_amplifying_seat_has_a_seat_above_one() -> None:
    floor, seat = _floor_and_seat(120.0, fn=4.5, zeta=0.15, seed=7)
    value = record_seat_factor(floor, seat, FS).seat()
    assert value is not None and value == pytest.approx(_expected(floor, 4.5, 0.15), rel=2e-3)
    assert value == pytest.approx(1.2302, rel=0.02)


def test_the_window_covers_the_last_minute_and_scatters_about_the_cumulative(cushion_record) -> None:
    floor, seat = cushion_record
    stream = SeatFactorStream(FS, window_s=60.0, step_s=1.0, start_time_s=10.0)
    stream.push(floor, seat)
    snapshot = stream.current()
    assert (snapshot.window_start_s, snapshot.window_stop_s) == (250.0, 310.0)
    windowed, cumulative = snapshot.seat(windowed=True), snapshot.seat()
    # One random-phase multisine over the whole record: a minute does not resolve its bins (+-4 %).
    assert windowed is not None and cumulative is not None and windowed == pytest.approx(cumulative, rel=0.05)
    # The window is the sums over exactly its samples, weighted as in the whole record.
    start = stream.window_steps * stream.step_samples
    weighted_floor = _weighted(floor, Weighting.WK)[-start:]
    weighted_seat = _weighted(seat, Weighting.WK)[-start:]
    assert windowed == pytest.approx(math.sqrt(np.mean(weighted_seat ** 2) / np.mean(weighted_floor ** 2)), rel=1e-9)


def _weighted(x: np.ndarray, weighting: Weighting) -> np.ndarray:
    from seated_occupant.comfort.weighting import apply_weighting

    return apply_weighting(x, weighting, FS)


def test_any_chunking_gives_the_same_values(cushion_record) -> None:
    floor, seat = (a[:90_000] for a in cushion_record)
    whole = SeatFactorStream(FS, window_s=30.0, step_s=0.5)
    whole.push(floor, seat)
    pieces = SeatFactorStream(FS, window_s=30.0, step_s=0.5)
    rng = np.random.default_rng(3)
    edges = np.concatenate([[0], np.sort(rng.integers(0, floor.size, 40)), [floor.size]])
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        pieces.push(floor[a:b], seat[a:b])
    assert pieces.current() == whole.current()


def test_a_quiet_floor_gives_no_seat_with_the_reason() -> None:
    floor, seat = _floor_and_seat(20.0, seed=1)
    scale = 0.04  # floor a_w about 0.035 m/s^2
    snapshot = record_seat_factor(scale * floor, scale * seat, FS)
    z = snapshot.cumulative[0]
    assert DEFAULT_MIN_FLOOR_RMS_MPS2 == 0.05 and z.floor_rms < 0.05
    assert z.seat is None and z.vdv_ratio is None and snapshot.seat() is None
    assert z.reason == f"floor a_w on z is {z.floor_rms:.3g} m/s^2, below min_floor_rms 0.05 m/s^2: no SEAT"
    assert snapshot.as_dict()["cumulative"]["z"]["reason"] == z.reason
    assert record_seat_factor(scale * floor, scale * seat, FS, min_floor_rms_mps2=0.01).seat() is not None


def test_horizontal_axes_use_wd_and_a_scaled_seat_gives_the_scale() -> None:
    rng = np.random.default_rng(5)
    x = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=0.5, duration_s=30.0, rate_hz=FS, rng=rng).acceleration
    z = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=30.0, rate_hz=FS, rng=rng).acceleration
    snapshot = record_seat_factor(np.column_stack([x, z]), np.column_stack([0.5 * x, 1.5 * z]), FS,
                                  axes=(Axis.X, Axis.Z))
    assert [v.weighting for v in snapshot.cumulative or ()] == [Weighting.WD, Weighting.WK]
    assert snapshot.seat(Axis.X) == pytest.approx(0.5, rel=1e-12)
    assert snapshot.seat(Axis.Z) == pytest.approx(1.5, rel=1e-12)
    assert snapshot.seat(Axis.Y) is None


def test_refusals_name_the_value() -> None:
    stream = SeatFactorStream(FS)
    with pytest.raises(InputSignalError, match=r"SEAT blocks: floor \(10, 1\) and seat \(9, 1\)"):
        stream.push(np.zeros(10), np.zeros(9))
    seat = np.zeros(10)
    seat[4] = math.nan
    with pytest.raises(InputSignalError, match="SEAT seat block.*nan"):
        stream.push(np.zeros(10), seat)
    assert stream.samples_received == 0 and stream.current().cumulative is None
    with pytest.raises(InputSignalError, match=r"SEAT floor block: shape \(10, 2\), expected \(n, 1\) for axes z"):
        stream.push(np.zeros((10, 2)), np.zeros((10, 2)))
    with pytest.raises(ParameterError, match="SEAT window_s: 0.5 s is shorter than step_s 1 s"):
        SeatFactorStream(FS, window_s=0.5)
    with pytest.raises(ParameterError, match="SEAT min_floor_rms.*-1"):
        SeatFactorStream(FS, min_floor_rms_mps2=-1.0)
    with pytest.raises(ParameterError, match="SEAT axes"):
        SeatFactorStream(FS, axes=(RotationAxis.RX,))  # type: ignore[arg-type]
    with pytest.raises(InputSignalError, match=r"SEAT record: 500 samples \(0.5 s\) is too short"):
        record_seat_factor(np.ones(500), np.ones(500), FS)
