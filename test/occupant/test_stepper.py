"""Streaming and offline occupant simulation (seated_occupant.occupant.stepper) against independent references.

References used here, none of them the code's own printed numbers:

* a tight-tolerance ``solve_ivp`` (DOP853, rtol 1e-8) of the same state equation with the same first-order
  hold of the input (:mod:`seated_occupant.occupant.reference`) for accuracy at 50 Hz to 5 kHz;
* scipy's analog Butterworth design and the closed-form Butterworth magnitude for the base high-pass;
* the analytic step response of the high-pass (``zb = a0 * impulse(1 / D)``) for the bias run;
* the displacement-driven simulation fed the exact sine (no high-pass at all) for the high-pass effect on
  the seat-to-head transmissibility, itself anchored to the linear model's |STH|.

The reference solver is slow, so the accuracy records are short (3-4 s, 1.5 s at 5 kHz).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal

from seated_occupant.errors import DivergenceError, InputSignalError, ParameterError
from seated_occupant.occupant.integration import COLUMN, OUTPUT_COLUMNS, butterworth3_coefficients
from seated_occupant.occupant.linear import frequency_response, linearize
from seated_occupant.occupant.model import OccupantModel, build_model
from seated_occupant.occupant.parameters import OccupantParameters
from seated_occupant.occupant.reference import reference_base_acceleration
from seated_occupant.occupant.stepper import (
    InputKind,
    OccupantStepper,
    Response,
    StepperSettings,
    simulate_base_acceleration,
    simulate_base_displacement,
)

REFERENCE = {"method": "DOP853", "rtol": 1e-8, "atol": 1e-10}
ACCURACY_RTOL = 0.01  # the issue: head vertical acceleration within 1 % r.m.s. of the reference
SAME_KERNEL_RTOL = 1e-9  # offline vs streaming, x r.m.s. of each column
BIAS_M_S2 = 0.05
DRIFT_LIMIT_M = 5e-3


@pytest.fixture(scope="module")
def model() -> OccupantModel:
    """The shipped occupant (backrest moving with the seat floor)."""
    return build_model()


@pytest.fixture(scope="module")
def fixed_backrest_model() -> OccupantModel:
    """The paper's occupant (fixed backrest)."""
    return build_model(OccupantParameters(backrest="fixed"))


def band_limited_noise(rate_hz: float, duration_s: float, seed: int, *, low_hz: float = 0.5, high_hz: float = 20.0,
                       rms: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Stamps and a stationary band-pass (4th-order Butterworth) Gaussian noise of the given r.m.s., m/s^2."""
    assert high_hz < 0.5 * rate_hz, "upper band edge must stay below Nyquist"
    n = int(round(duration_s * rate_hz)) + 1
    lead = int(round(20.0 * rate_hz))  # filter settling, dropped
    sos = scipy.signal.butter(4, [low_hz, high_hz], btype="bandpass", fs=rate_hz, output="sos")
    values = scipy.signal.sosfilt(sos, np.random.default_rng(seed).standard_normal(lead + n))[lead:]
    return np.arange(n) / rate_hz, rms * values / np.sqrt(np.mean(values**2))


def rel_rms_error(actual: np.ndarray, expected: np.ndarray) -> float:
    return float(np.sqrt(np.mean((actual - expected) ** 2)) / np.sqrt(np.mean(expected**2)))


def assert_columns_equal(actual: Response, expected: Response, rtol: float, what: str) -> None:
    """Every output column within ``rtol`` x that column's r.m.s. (exact equality for an all-zero column)."""
    assert actual.table.shape == expected.table.shape, what
    np.testing.assert_array_equal(actual.stamps, expected.stamps)
    for name in OUTPUT_COLUMNS:
        ref = expected[name]
        scale = float(np.sqrt(np.mean(ref**2)))
        err = float(np.max(np.abs(actual[name] - ref)))
        assert err <= rtol * scale, f"{what}: column {name}: max difference {err:.3e} > {rtol:g} x r.m.s. {scale:.3e}"


def equilibrium_head_height(model: OccupantModel) -> float:
    """Head centre-of-mass height at the static equilibrium, from q_eq and the segment lengths (paper Eq. 1)."""
    q = model.equilibrium.q
    p = model.params
    return float(q[1] + p.trunk_length * math.sin(q[3]) + 0.5 * p.head_length * math.sin(q[4]))


# --- 1. accuracy against a tight-tolerance reference -------------------------------------------------------


@pytest.mark.parametrize(("rate_hz", "duration_s"), [(50.0, 4.0), (100.0, 4.0), (1000.0, 3.0), (5000.0, 1.5)])
def test_head_acceleration_matches_tight_reference(model: OccupantModel, rate_hz: float, duration_s: float) -> None:
    stamps, accel = band_limited_noise(rate_hz, duration_s, seed=int(rate_hz))
    fast = simulate_base_acceleration(model, stamps, accel)
    ref = reference_base_acceleration(model, stamps, accel, **REFERENCE)
    error = rel_rms_error(fast.head_vertical_accel, ref.head_vertical_accel)
    assert error < ACCURACY_RTOL, f"{rate_hz:g} Hz: head vertical acceleration r.m.s. error {error:.3%}"


def test_irregular_stamps_match_reference_on_the_same_stamps(model: OccupantModel) -> None:
    rate_hz, duration_s = 100.0, 4.0
    rng = np.random.default_rng(7)
    n = int(duration_s * rate_hz)
    intervals = (1.0 + rng.uniform(-0.3, 0.3, n)) / rate_hz  # spacing jittered by +-30 %
    stamps = np.concatenate(([0.0], np.cumsum(intervals)))
    fine_t, fine_a = band_limited_noise(1000.0, stamps[-1] + 0.01, seed=8)
    accel = np.interp(stamps, fine_t, fine_a)
    fast = simulate_base_acceleration(model, stamps, accel)
    ref = reference_base_acceleration(model, stamps, accel, **REFERENCE)
    error = rel_rms_error(fast.head_vertical_accel, ref.head_vertical_accel)
    assert error < ACCURACY_RTOL, f"jittered 100 Hz: head vertical acceleration r.m.s. error {error:.3%}"


# --- 2. IMU specific force (REP-145) -------------------------------------------------------------------------


def test_specific_force_input_subtracts_gravity(model: OccupantModel) -> None:
    stamps, accel = band_limited_noise(200.0, 3.0, seed=2)
    g = model.params.gravity
    imu_settings = StepperSettings(input_kind=InputKind.SPECIFIC_FORCE)
    plain = simulate_base_acceleration(model, stamps, accel)
    imu = simulate_base_acceleration(model, stamps, g + accel, settings=imu_settings)
    head = plain.head_vertical_accel
    err = float(np.max(np.abs(imu.head_vertical_accel - head)))
    assert err <= 1e-12 * float(np.sqrt(np.mean(head**2))), f"head vertical acceleration differs by {err:.3e}"
    # (g + a) - g rounds a by up to ~1e-15; the stiff angular states amplify that to ~1e-12 of their r.m.s.
    assert_columns_equal(imu, plain, 1e-10, "specific force vs acceleration")
    # With a on a 2^-30 grid, g + a and (g + a) - g are exact: the subtraction is all that differs, bit for bit.
    exact = np.round(accel * 2.0**30) / 2.0**30
    assert np.array_equal((g + exact) - g, exact)
    np.testing.assert_array_equal(simulate_base_acceleration(model, stamps, g + exact, settings=imu_settings).table,
                                  simulate_base_acceleration(model, stamps, exact).table)
    # The streaming path too, with the setting given as its string value.
    stepper = OccupantStepper(model, settings=StepperSettings(input_kind="specific_force"))
    rows = np.array([stepper.push(float(t), float(a)) for t, a in zip(stamps, g + accel, strict=True)])
    assert_columns_equal(Response(stamps=stamps, table=rows), plain, 1e-10, "push of specific force")


def test_imu_at_rest_keeps_the_occupant_at_equilibrium(model: OccupantModel) -> None:
    stamps = np.arange(1001) * 1e-3
    response = simulate_base_acceleration(model, stamps, np.full(stamps.size, model.params.gravity),
                                          settings=StepperSettings(input_kind=InputKind.SPECIFIC_FORCE))
    np.testing.assert_allclose(response.q, np.tile(model.equilibrium.q, (stamps.size, 1)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(response["head_vertical_accel"], 0.0, atol=1e-9)
    np.testing.assert_allclose(response["base_displacement"], 0.0, atol=1e-15)


# --- 3. sensor bias: drift-free base conditioning ----------------------------------------------------------


def _bias_run(model: OccupantModel) -> tuple[np.ndarray, Response]:
    rate_hz = 100.0
    stamps = np.arange(int(3600 * rate_hz) + 1) / rate_hz
    return stamps, simulate_base_acceleration(model, stamps, np.full(stamps.size, BIAS_M_S2))


@pytest.mark.parametrize("which", [
    "moving",
    pytest.param("fixed", marks=pytest.mark.xfail(
        strict=True, reason="fixed backrest: the 51 mm high-pass transient of zb moves the seat against the fixed "
                            "backrest; hip fore-aft peaks near 20 mm > 5 mm (documented limitation: the shipped "
                            "occupant uses the moving backrest)")),
])
def test_constant_bias_does_not_carry_the_occupant_away(model: OccupantModel, fixed_backrest_model: OccupantModel,
                                                        which: str) -> None:
    occupant = model if which == "moving" else fixed_backrest_model
    stamps, r = _bias_run(occupant)
    q_eq = occupant.equilibrium.q
    zb = r["base_displacement"]
    relative = {
        "hip vertical - zb": r["hip_vertical"] - zb - q_eq[1],
        "hip fore-aft": r["hip_fore_aft"] - q_eq[0],
        "head vertical - zb": r["head_vertical"] - zb - equilibrium_head_height(occupant),
    }
    first_minute = stamps <= 60.0
    for name, excursion in relative.items():
        peak_first = float(np.max(np.abs(excursion[first_minute])))
        peak_rest = float(np.max(np.abs(excursion[~first_minute])))
        peak = max(peak_first, peak_rest)
        assert peak <= DRIFT_LIMIT_M, f"{which}: {name} reaches {peak:.4g} m"
        assert peak_rest <= peak_first, f"{which}: {name} still grows after the first minute ({peak_rest:.3g} m)"
    # The base displacement follows the analytic step response of s/D(s): zb = a0 * impulse(1/D), -> 0.
    _, den = scipy.signal.butter(3, 2 * math.pi * StepperSettings().highpass_hz, btype="highpass", analog=True)
    _, expected = scipy.signal.impulse(([BIAS_M_S2], den), T=stamps[first_minute])
    np.testing.assert_allclose(zb[first_minute], expected, rtol=0, atol=1e-5 * BIAS_M_S2)
    assert float(np.max(np.abs(zb[~first_minute]))) < 1e-6
    assert abs(float(zb[-1])) < 1e-9 and abs(float(r["base_velocity"][-1])) < 1e-9


def test_bias_run_can_reset_to_equilibrium(model: OccupantModel) -> None:
    stepper = OccupantStepper(model)
    stamps = np.arange(1001) * 0.01
    stepper.push_many(stamps, np.full(stamps.size, BIAS_M_S2))
    assert np.max(np.abs(stepper.state[10:13])) > 1e-3  # the base filter is loaded
    stepper.reset()
    assert stepper.last_stamp is None
    np.testing.assert_array_equal(stepper.state[0:5], model.equilibrium.q)
    np.testing.assert_array_equal(stepper.state[5:], 0.0)


# --- 4. high-pass effect on the seat-to-head transmissibility ----------------------------------------------


def test_highpass_polynomial_is_the_butterworth_design() -> None:
    fc = StepperSettings().highpass_hz
    _, den = scipy.signal.butter(3, 2 * math.pi * fc, btype="highpass", analog=True)
    d0, d1, d2 = butterworth3_coefficients(fc)
    np.testing.assert_allclose([1.0, d2, d1, d0], den, rtol=1e-12)


def test_highpass_changes_sth_magnitude_above_half_hertz_by_under_one_percent() -> None:
    fc = StepperSettings().highpass_hz
    d0, d1, d2 = butterworth3_coefficients(fc)
    f = np.geomspace(0.5, 20.0, 400)
    s = 2j * np.pi * f
    gain = np.abs(s**3 / (s**3 + d2 * s**2 + d1 * s + d0))
    np.testing.assert_allclose(gain, 1.0 / np.sqrt(1.0 + (fc / f) ** 6), rtol=1e-12)  # |Butterworth high-pass|
    assert float(np.max(np.abs(gain - 1.0))) < 0.01


def _steady_amplitude(stamps: np.ndarray, values: np.ndarray, freq_hz: float, start_s: float) -> float:
    """Least-squares amplitude of the fundamental over stamps >= start_s (with offset and two harmonics)."""
    keep = stamps >= start_s
    w = 2 * math.pi * freq_hz * stamps[keep]
    basis = np.column_stack([np.ones_like(w)] + [f(k * w) for k in (1, 2, 3) for f in (np.sin, np.cos)])
    coef, *_ = np.linalg.lstsq(basis, values[keep], rcond=None)
    return float(math.hypot(coef[1], coef[2]))


@pytest.mark.parametrize("freq_hz", [0.5, 1.0])
def test_highpass_effect_on_simulated_sth_is_under_one_percent(model: OccupantModel, freq_hz: float) -> None:
    rate_hz, duration_s, ramp_s, fit_from_s = 500.0, 50.0, 5.0, 30.0
    accel_amplitude = 1.0  # m/s^2
    w = 2 * math.pi * freq_hz
    amp = accel_amplitude / w**2
    t = np.arange(int(duration_s * rate_hz) + 1) / rate_hz
    # zb = amp * e(t) sin(w t) with a raised-cosine envelope e over the first ramp_s; exact derivatives.
    ramp = t < ramp_s
    k = math.pi / ramp_s
    e = np.where(ramp, 0.5 * (1 - np.cos(k * t)), 1.0)
    de = np.where(ramp, 0.5 * k * np.sin(k * t), 0.0)
    dde = np.where(ramp, 0.5 * k * k * np.cos(k * t), 0.0)
    zb = amp * e * np.sin(w * t)
    zbd = amp * (de * np.sin(w * t) + e * w * np.cos(w * t))
    zbdd = amp * (dde * np.sin(w * t) + 2 * de * w * np.cos(w * t) - e * w * w * np.sin(w * t))

    driven = simulate_base_displacement(model, t, zb, zbd)
    stepper = OccupantStepper(model)
    streamed = stepper.push_many(t, zbdd)
    sth_exact = _steady_amplitude(t, driven.head_vertical_accel, freq_hz, fit_from_s) / accel_amplitude
    sth_highpassed = _steady_amplitude(t, streamed.head_vertical_accel, freq_hz, fit_from_s) / accel_amplitude
    # Anchor: at this small amplitude the displacement-driven run is the linear model's |STH| (paper Eq. 9).
    sth_linear = abs(complex(frequency_response(linearize(model), np.array([freq_hz]))[0]))
    assert abs(sth_exact / sth_linear - 1.0) < 0.005, f"{freq_hz} Hz: {sth_exact:.5f} vs linear {sth_linear:.5f}"
    assert abs(sth_highpassed / sth_exact - 1.0) < 0.01, f"{freq_hz} Hz: {sth_highpassed:.5f} vs {sth_exact:.5f}"


# --- 5. offline == streaming ---------------------------------------------------------------------------------


@pytest.mark.parametrize("rate_hz", [100.0, 1000.0])
def test_offline_push_and_chunks_give_the_same_response(model: OccupantModel, rate_hz: float) -> None:
    stamps, accel = band_limited_noise(rate_hz, 2.0, seed=5)
    offline = simulate_base_acceleration(model, stamps, accel)

    single = OccupantStepper(model)
    rows = np.array([single.push(float(t), float(a)) for t, a in zip(stamps, accel, strict=True)])
    assert_columns_equal(Response(stamps=stamps, table=rows), offline, SAME_KERNEL_RTOL, "push vs offline")

    chunked = OccupantStepper(model)
    rng = np.random.default_rng(6)
    cuts = np.cumsum(rng.integers(1, 30, size=stamps.size))
    cuts = np.concatenate(([0], cuts[cuts < stamps.size], [stamps.size]))
    parts = [chunked.push_many(stamps[i:j], accel[i:j]) for i, j in zip(cuts[:-1], cuts[1:], strict=True)]
    table = np.concatenate([p.table for p in parts])
    assert len(parts) > 5
    assert_columns_equal(Response(stamps=stamps, table=table), offline, SAME_KERNEL_RTOL, "push_many vs offline")


# --- 6. reset ------------------------------------------------------------------------------------------------


def test_reset_gives_the_same_response_again(model: OccupantModel) -> None:
    stamps, accel = band_limited_noise(100.0, 2.0, seed=9)
    stamps = stamps + 17.0
    stepper = OccupantStepper(model)
    first = stepper.push_many(stamps, accel)
    stepper.reset()
    assert stepper.last_stamp is None
    np.testing.assert_array_equal(stepper.state[0:5], model.equilibrium.q)
    second = stepper.push_many(stamps, accel)
    np.testing.assert_array_equal(second.table, first.table)


def test_reset_after_divergence_restarts_cleanly(model: OccupantModel) -> None:
    stamps, accel = band_limited_noise(100.0, 1.0, seed=10)
    expected = simulate_base_acceleration(model, stamps, accel)
    stepper = OccupantStepper(model)
    with pytest.raises(DivergenceError):
        stepper.push_many(np.arange(50) * 0.01, np.full(50, 2000.0))
    stepper.reset()
    np.testing.assert_array_equal(stepper.push_many(stamps, accel).table, expected.table)


# --- 7. errors -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_sample_is_an_input_error_naming_the_sample(model: OccupantModel, bad: float) -> None:
    stepper = OccupantStepper(model)
    values = np.zeros(10)
    values[7] = bad
    with pytest.raises(InputSignalError, match=r"sample 7\b"):
        stepper.push_many(np.arange(10) * 0.01, values)
    stepper.push(0.0, 0.0)
    with pytest.raises(
        InputSignalError, match=r"vertical acceleration at 0\.01 s: (nan|inf|-inf) m/s\^2, expected a finite number"
    ):
        stepper.push(0.01, bad)
    stamps = np.arange(10) * 0.01
    stamps[4] = bad
    with pytest.raises(InputSignalError, match=r"sample 4\b"):
        OccupantStepper(model).push_many(stamps, np.zeros(10))
    with pytest.raises(InputSignalError, match="floor acceleration stamp: .* s, expected a finite number in s"):
        stepper.push(bad, 0.0)


@pytest.mark.parametrize("stamps", [[0.0, 0.01, 0.01], [0.0, 0.02, 0.01]], ids=["repeated", "backwards"])
def test_non_increasing_stamps_are_an_input_error(model: OccupantModel, stamps: list[float]) -> None:
    with pytest.raises(InputSignalError, match=r"sample 2 .*stamps must increase"):
        simulate_base_acceleration(model, np.array(stamps), np.zeros(3))
    stepper = OccupantStepper(model)
    stepper.push(0.5, 0.0)
    with pytest.raises(InputSignalError, match="stamps must increase"):
        stepper.push(0.5, 0.0)


def test_gap_over_max_gap_is_an_input_error(model: OccupantModel) -> None:
    settings = StepperSettings(max_gap_s=0.2)
    with pytest.raises(InputSignalError, match=r"gap of 0\.25 s before sample 2 .*max_gap_s"):
        simulate_base_acceleration(model, np.array([0.0, 0.01, 0.26]), np.zeros(3), settings=settings)
    # A gap of exactly max_gap_s is allowed.
    simulate_base_acceleration(model, np.array([0.0, 0.2]), np.zeros(2), settings=settings)


def test_mismatched_lengths_and_empty_record_are_input_errors(model: OccupantModel) -> None:
    with pytest.raises(InputSignalError, match="3 stamps but 2 samples"):
        OccupantStepper(model).push_many(np.arange(3) * 0.01, np.zeros(2))
    with pytest.raises(InputSignalError, match="empty"):
        simulate_base_acceleration(model, np.empty(0), np.empty(0))


@pytest.mark.parametrize("value", [2000.0, -2000.0, 1e300])
def test_huge_input_is_a_divergence_error_not_nan(model: OccupantModel, value: float) -> None:
    stamps = np.arange(200) * 0.01
    values = np.zeros(200)
    values[20:] = value
    with pytest.raises(DivergenceError, match=r"sample \d+ at t = "):
        simulate_base_acceleration(model, stamps, values)
    stepper = OccupantStepper(model)
    rows = []
    with pytest.raises(DivergenceError):
        for t, a in zip(stamps, values, strict=True):
            rows.append(stepper.push(float(t), float(a)))
    assert np.all(np.isfinite(np.array(rows))), "no NaN may be returned before the error"
    assert np.all(np.isfinite(stepper.state))


def _snapshot(stepper: OccupantStepper) -> tuple[np.ndarray, float | None]:
    return stepper.state, stepper.last_stamp


def _bad_chunk(kind: str, start_s: float) -> tuple[np.ndarray, np.ndarray]:
    stamps = start_s + 0.01 * np.arange(1, 81)
    values = np.zeros(80)
    if kind == "nan":
        values[30] = math.nan
    elif kind == "backwards":
        stamps[30] = stamps[28]
    elif kind == "gap":
        stamps[30:] += 2.0
    elif kind == "divergence":
        values[30:] = 2000.0
    return stamps, values


@pytest.mark.parametrize(("kind", "fresh"), [
    ("nan", False),
    ("backwards", False),
    ("gap", False),
    ("divergence", False),
    ("nan", True),
    ("backwards", True),
    ("gap", True),
    ("divergence", True),
])
def test_failed_chunk_leaves_the_stepper_unchanged(model: OccupantModel, kind: str, fresh: bool) -> None:
    stamps, accel = band_limited_noise(100.0, 2.0, seed=11)
    head, tail = slice(0, 100), slice(100, None)
    expected = simulate_base_acceleration(model, stamps, accel)
    stepper = OccupantStepper(model)
    if not fresh:
        stepper.push_many(stamps[head], accel[head])
    before_state, before_stamp = _snapshot(stepper)
    bad_stamps, bad_values = _bad_chunk(kind, float(stamps[99]) if not fresh else -10.0)
    with pytest.raises((InputSignalError, DivergenceError)):
        stepper.push_many(bad_stamps, bad_values)
    after_state, after_stamp = _snapshot(stepper)
    assert after_stamp == before_stamp, f"last_stamp moved from {before_stamp!r} to {after_stamp!r}"
    np.testing.assert_array_equal(after_state, before_state)
    # And the good record continues exactly as if the bad chunk had never been offered.
    part = head if fresh else tail
    rest = stepper.push_many(stamps[part], accel[part])
    assert_columns_equal(rest, Response(stamps=stamps[part], table=expected.table[part]), SAME_KERNEL_RTOL,
                         "continuation after the failed chunk")


def test_failed_single_push_leaves_the_stepper_unchanged(model: OccupantModel) -> None:
    stamps, accel = band_limited_noise(100.0, 1.0, seed=12)
    expected = simulate_base_acceleration(model, stamps, accel)
    stepper = OccupantStepper(model)
    stepper.push_many(stamps[:50], accel[:50])
    before_state, before_stamp = _snapshot(stepper)
    for stamp, value, error in [(float(stamps[50]), math.nan, InputSignalError),
                                (float(stamps[48]), 0.0, InputSignalError),
                                (float(stamps[49]) + 5.0, 0.0, InputSignalError),
                                (float(stamps[50]), 1e300, DivergenceError)]:
        with pytest.raises(error):
            stepper.push(stamp, value)
        after_state, after_stamp = _snapshot(stepper)
        assert after_stamp == before_stamp
        np.testing.assert_array_equal(after_state, before_state)
    rows = np.array([stepper.push(float(t), float(a)) for t, a in zip(stamps[50:], accel[50:], strict=True)])
    assert_columns_equal(Response(stamps=stamps[50:], table=rows),
                         Response(stamps=stamps[50:], table=expected.table[50:]), SAME_KERNEL_RTOL, "after errors")


# --- 8. settings validation ----------------------------------------------------------------------------------


@pytest.mark.parametrize(("field", "value"), [
    ("highpass_hz", -0.1),
    ("highpass_hz", 0.5),
    ("highpass_hz", math.nan),
    ("highpass_hz", "0.1"),
    ("max_step_s", 0.0),
    ("max_step_s", -1e-3),
    ("max_step_s", 1e-2),
    ("max_step_s", math.inf),
    ("max_gap_s", 0.0),
    ("max_gap_s", 1e4),
    ("max_gap_s", None),
    ("input_kind", "bogus"),
])
def test_settings_validation_names_the_field(field: str, value: object) -> None:
    with pytest.raises(ParameterError, match=field):
        StepperSettings(**{field: value})


def test_settings_accept_their_documented_ranges() -> None:
    settings = StepperSettings(input_kind="specific_force", highpass_hz=0.0, max_step_s=5e-3, max_gap_s=3600.0)
    assert settings.input_kind is InputKind.SPECIFIC_FORCE
    assert StepperSettings(highpass_hz=0.45, max_step_s=1e-5, max_gap_s=1e-4).highpass_hz == 0.45
    assert COLUMN["head_vertical_accel"] == OUTPUT_COLUMNS.index("head_vertical_accel")


@pytest.mark.parametrize(("stamp", "value"), [("0.1", 0.0), (0.1, True), (0.1, None)])
def test_push_rejects_non_numbers(model: OccupantModel, stamp: object, value: object) -> None:
    stepper = OccupantStepper(model)
    with pytest.raises(InputSignalError, match=r"\(a (str|bool|NoneType)\), expected a finite number"):
        stepper.push(stamp, value)  # type: ignore[arg-type]


def test_push_many_rejects_two_dimensional_input(model: OccupantModel) -> None:
    with pytest.raises(InputSignalError, match="one-dimensional"):
        OccupantStepper(model).push_many(np.zeros((3, 2)), np.zeros((3, 2)))


def test_settings_are_keyword_only() -> None:
    with pytest.raises(TypeError):
        StepperSettings("acceleration", 0.1)  # type: ignore[misc]
