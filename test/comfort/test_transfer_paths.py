"""Measured transmissibilities (floor to seat, floor to head, seat to head) against the transfers that made the
synthetic sensors, and the per-band comparison of a measured curve with a model curve."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seated_occupant.comfort.transfer_paths import COMPARISON_BANDS_HZ, MeasuredPath, band_errors
from seated_occupant.comfort.transmissibility import (
    RecordTransmissibility,
    StreamingTransmissibility,
    TransmissibilityEstimate,
    TransmissibilitySettings,
)
from seated_occupant.errors import InputSignalError, ParameterError
from seated_occupant.synthetic import signals
from seated_occupant.synthetic.sensors import CUSHION, SdofTransfer, SensorSpec, SyntheticSensor, synthetic_sensors

MEMS = 100e-6 * 9.80665
SETTINGS = TransmissibilitySettings(resolution_hz=0.125, band_hz=(0.5, 20.0))
HEAD = SdofTransfer(5.0, 0.35)  # a stand-in for the occupant's STH (floor to head), known exactly


@pytest.fixture(scope="module")
def sensors() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(18)
    floor = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=240.0, rate_hz=1000.0, rng=rng)
    f = np.fft.rfftfreq(floor.acceleration.size, 1e-3)
    head = np.fft.irfft(np.fft.rfft(floor.acceleration) * HEAD.response(f), floor.acceleration.size)
    at_200 = SensorSpec(200.0, MEMS)
    records = synthetic_sensors(floor, rng=rng, head_acceleration=head, sensors={
        SyntheticSensor.SEAT: SensorSpec(1000.0, MEMS), SyntheticSensor.FEET: at_200, SyntheticSensor.HEAD: at_200})
    seat_200 = synthetic_sensors(floor, rng=rng, sensors={SyntheticSensor.SEAT: at_200})[SyntheticSensor.SEAT]
    return {"floor": floor.acceleration, "seat": records[SyntheticSensor.SEAT].acceleration[:, 2],
            "floor_200": records[SyntheticSensor.FEET].acceleration[:, 2],  # the feet read the floor (H = 1)
            "seat_200": seat_200.acceleration[:, 2], "head_200": records[SyntheticSensor.HEAD].acceleration[:, 2]}


def _record(rate: float, x: np.ndarray, y: np.ndarray) -> TransmissibilityEstimate:
    estimator = RecordTransmissibility(rate, settings=SETTINGS)
    for start in range(0, x.size, 4096):
        estimator.push(x[start:start + 4096], y[start:start + 4096])
    estimate = estimator.estimate()
    assert estimate is not None
    return estimate


def _worst_relative_gain_error(estimate: TransmissibilityEstimate, truth: np.ndarray) -> float:
    mask = estimate.coherent_mask()
    assert mask.sum() > 100  # nearly every bin of 0.5-20 Hz at 0.125 Hz
    return float(np.max(np.abs(np.abs(estimate.h1[mask]) / np.abs(truth[mask]) - 1)))


def test_floor_to_seat_is_the_cushion(sensors: dict[str, np.ndarray]) -> None:
    estimate = _record(1000.0, sensors["floor"], sensors["seat"])
    truth = CUSHION.response(estimate.frequencies_hz)
    # Welch bias at 0.125 Hz near the 3.8 Hz peak (damping 0.25) is about 1 %.
    assert _worst_relative_gain_error(estimate, truth) < 0.02
    rows = band_errors(estimate, truth)
    assert [r.band_hz for r in rows] == list(COMPARISON_BANDS_HZ) and all(r.bins > 0 for r in rows)
    assert all(abs(r.rms_relative_error) < 0.01 and abs(r.largest_phase_error_deg) < 1.5 for r in rows)
    peak = estimate.peak()
    assert peak is not None and peak.frequency_hz == pytest.approx(3.79, abs=0.13)
    assert peak.gain == pytest.approx(2.28, rel=0.02)


def test_the_sliding_window_serves_the_same_path(sensors: dict[str, np.ndarray]) -> None:
    stream = StreamingTransmissibility(1000.0, settings=SETTINGS, window_s=120.0)
    stream.push(sensors["floor"], sensors["seat"])
    window = stream.current()
    assert window is not None and window.stop_time_s == pytest.approx(240.0, abs=8.0)
    assert _worst_relative_gain_error(window.estimate, CUSHION.response(window.estimate.frequencies_hz)) < 0.03


def test_floor_to_head_and_seat_to_head_at_the_head_rate(sensors: dict[str, np.ndarray]) -> None:
    floor_to_head = _record(200.0, sensors["floor_200"], sensors["head_200"])
    f = floor_to_head.frequencies_hz
    assert _worst_relative_gain_error(floor_to_head, HEAD.response(f)) < 0.02
    # The head made from the floor: seat to head is STH / cushion (docs/comfort.md, synthetic transfers).
    seat_to_head = _record(200.0, sensors["seat_200"], sensors["head_200"])
    assert _worst_relative_gain_error(seat_to_head, HEAD.response(f) / CUSHION.response(f)) < 0.03
    assert MeasuredPath.SEAT_TO_HEAD.input_location.value == "seat surface"
    assert MeasuredPath.FLOOR_TO_HEAD.output_location.value == "occupant head"


def test_band_errors_of_a_model_ten_percent_high(sensors: dict[str, np.ndarray]) -> None:
    estimate = _record(1000.0, sensors["floor"], sensors["seat"])
    exact = np.where(np.isfinite(estimate.h1), estimate.h1, 1.0)
    rows = band_errors(estimate, 1.1 * exact)  # a model 10 % above the measured curve, bin for bin
    for row in rows:
        assert row.mean_relative_error == pytest.approx(1 / 1.1 - 1, rel=1e-12)
        assert row.rms_relative_error == pytest.approx(1 - 1 / 1.1, rel=1e-12)
        assert row.largest_phase_error_deg == pytest.approx(0.0, abs=1e-9)
    modulus_only = band_errors(estimate, np.abs(1.1 * exact), bands_hz=[(2.0, 8.0), (40.0, 50.0)])
    assert math.isnan(modulus_only[0].largest_phase_error_deg)
    assert modulus_only[1].bins == 0 and modulus_only[1].as_dict()["rms_relative_error"] is None


def test_band_error_refusals(sensors: dict[str, np.ndarray]) -> None:
    estimate = _record(1000.0, sensors["floor"][:60_000], sensors["seat"][:60_000])
    with pytest.raises(InputSignalError, match=r"model curve: shape \(3,\), expected \(4001,\)"):
        band_errors(estimate, np.ones(3))
    zero = np.ones(estimate.frequencies_hz.shape)
    zero[40] = 0.0  # 5 Hz, coherent
    with pytest.raises(InputSignalError, match="model curve: 0.0 at 5 Hz"):
        band_errors(estimate, zero)
    with pytest.raises(ParameterError, match=r"comparison band: \(8.0, 2.0\) Hz"):
        band_errors(estimate, np.ones(estimate.frequencies_hz.shape), bands_hz=[(8.0, 2.0)])
