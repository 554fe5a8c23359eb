"""ISO 8608 roads and the quarter car against the standard's PSD, the roadprofile package, the state-space
frequency response and the consistency numbers of NOTES.md section 3."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from seated_occupant.comfort.weighting import Weighting, apply_weighting
from seated_occupant.errors import ParameterError
from seated_occupant.synthetic import roads, signals


def _band_means(h: np.ndarray, dx: float, edges: list[float], nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    n, pxx = scipy.signal.welch(h, fs=1.0 / dx, window="hann", nperseg=nperseg)
    measured, expected = [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (n >= lo) & (n < hi)
        measured.append(pxx[sel].mean())
        expected.append(np.mean(16e-6 * 16 * (n[sel] / 0.1) ** -2.0))  # class C: Gd(n0) = 256e-6
    return np.array(measured), np.array(expected)


def test_class_values_are_the_geometric_means() -> None:
    assert roads.class_gd0("A") == pytest.approx(16e-6)
    assert roads.class_gd0("c") == pytest.approx(256e-6)
    assert roads.class_gd0("H") == pytest.approx(262144e-6)
    with pytest.raises(ParameterError, match="road class 'I'"):
        roads.class_gd0("I")


def test_profile_psd_matches_iso_class_within_statistical_tolerance() -> None:
    dx = 0.05
    h = roads.road_profile(2**20, dx, roads.RoadSpec(roads.class_gd0("C")), np.random.default_rng(1))
    # Octave bands 0.05-6.4 cycle/m; Welch with 2^13-point segments averages about 250 segments, and each
    # band holds 30+ bins: the relative standard error of a band mean is below 1 %, so 4 % is > 4 sigma
    # (measured: within 0.5 %).
    edges = [0.05 * 2**k for k in range(8)]
    measured, expected = _band_means(h, dx, edges, 2**13)
    np.testing.assert_allclose(measured / expected, 1.0, atol=0.04)
    # The variance is the integral of Gd over the band (exact for a periodic sum of cosines).
    variance = 256e-6 * 0.1**2 * (1 / 0.01 - 1 / 10.0)
    assert np.var(h) == pytest.approx(variance, rel=0.02)


def test_agrees_with_the_roadprofile_package() -> None:
    roadprofile = pytest.importorskip("roadprofile")
    # Its default Gd(n0) is 32e-6 for "A": the class A/B boundary, twice the class's geometric mean.
    assert roadprofile.RoadProfile().Gdn0 == pytest.approx(2 * roads.class_gd0("A"))
    reference = roadprofile.RoadProfile(Gdn0=roads.class_gd0("C"))
    reference.n_min, reference.n_max = 0.01, 4.0
    np.random.seed(5)  # noqa: NPY002 - roadprofile draws its phases from the legacy global generator
    theirs = reference.generate(L=2000.0, dx=0.1).profile
    ours = roads.road_profile(theirs.shape[0], 0.1, roads.RoadSpec(roads.class_gd0("C"), n_max=4.0),
                              np.random.default_rng(5))
    edges = [0.04, 0.08, 0.16, 0.32, 0.64, 1.28, 2.56]
    m_theirs, expected = _band_means(theirs, 0.1, edges, 2048)
    m_ours, _ = _band_means(ours, 0.1, edges, 2048)
    # Both one realisation of 2 km (about 19 segments per estimate, 4 to 130 bins per band): about 5 % standard
    # error in the lowest band, under 2 % above; 15 % and 12 % are 3 sigma or more (measured: 8 % and 3.3 %).
    np.testing.assert_allclose(m_theirs / expected, 1.0, atol=0.15)
    np.testing.assert_allclose(m_ours / m_theirs, 1.0, atol=0.12)


def test_golden_car_modes_and_frequency_response() -> None:
    a, b = roads.GOLDEN_CAR.state_space()
    freqs = sorted(np.abs(np.linalg.eigvals(a).imag) / (2 * np.pi))[::2]
    assert freqs[0] == pytest.approx(1.2, abs=0.15) and freqs[1] == pytest.approx(10.0, abs=1.0)
    fs = 1000.0
    t = np.arange(int(40 * fs)) / fs
    for f in (0.5, 1.2, 4.0, 10.0, 20.0):
        road = 0.01 * np.sin(2 * np.pi * f * t)
        motion = roads.quarter_car_response(road, fs)
        s = 2j * np.pi * f
        transfer = np.linalg.solve(s * np.eye(4) - a, b)[:, 0]
        expected_disp = 0.01 * abs(transfer[0])
        expected_accel = 0.01 * abs(a[1] @ transfer + b[1, 0])
        tail = slice(int(30 * fs), -1)  # transient gone (slowest pole decays in about 1 s); no one-sided end
        assert np.max(np.abs(motion.displacement[tail])) == pytest.approx(expected_disp, rel=5e-3)
        assert np.max(np.abs(motion.acceleration[tail])) == pytest.approx(expected_accel, rel=5e-3)
        np.testing.assert_allclose(np.gradient(motion.displacement, 1 / fs)[tail], motion.velocity[tail],
                                   atol=2e-3 * np.max(np.abs(motion.velocity)))


def _floor_aw(road_class: str, speed: float, seconds: float = 300.0) -> float:
    fs = 1000.0
    spec = roads.RoadSpec(roads.class_gd0(road_class))
    sig = signals.drive([signals.Segment(speed * seconds, spec, speed)], rate_hz=fs, rng=np.random.default_rng(2))
    weighted = apply_weighting(sig.acceleration, Weighting.WK, fs)
    return float(np.sqrt(np.mean(weighted[int(10 * fs):] ** 2)))


def test_notes_section_3_consistency_numbers() -> None:
    class_a = _floor_aw("A", 20.0)
    assert 0.27 <= class_a <= 0.345  # NOTES.md: "about 0.27-0.34 m/s^2 for class A at 20 m/s"
    assert _floor_aw("B", 20.0) / class_a == pytest.approx(2.0, rel=0.03)  # one class up doubles a_w
    assert _floor_aw("A", 40.0) / class_a == pytest.approx(np.sqrt(2.0), rel=0.03)  # double speed: x sqrt 2


def test_bumps_potholes_and_drive_segments() -> None:
    fs = 500.0
    bumps = [roads.Bump(100.0, 0.05, 0.5), roads.Bump(300.0, -0.03, 0.8)]
    sig = signals.drive([signals.Segment(400.0, None, 10.0)], rate_hz=fs, rng=np.random.default_rng(0), bumps=bumps)
    assert sig.road is not None and sig.distance is not None
    assert np.max(sig.road) == pytest.approx(0.05, rel=1e-2)  # sampled every 2 cm
    assert sig.distance[np.argmax(sig.road)] == pytest.approx(100.25, abs=0.05)
    assert np.min(sig.road) == pytest.approx(-0.03, rel=1e-2)
    assert abs(sig.displacement[int(9 * fs)]) < 1e-12  # smooth road before the first bump
    assert np.max(np.abs(sig.acceleration)) > 1.0
    drive = signals.drive([signals.Segment(2000.0, roads.RoadSpec(roads.class_gd0("A")), 20.0),
                           signals.Segment(2000.0, roads.RoadSpec(roads.class_gd0("D")), 20.0)],
                          rate_hz=fs, rng=np.random.default_rng(4))
    assert drive.speed is not None
    half = drive.acceleration.shape[0] // 2
    rms_a = np.std(drive.acceleration[int(10 * fs) : half - int(5 * fs)])
    rms_d = np.std(drive.acceleration[half + int(5 * fs) :])
    assert rms_d / rms_a == pytest.approx(8.0, rel=0.15)  # 3 classes up: Gd x 64, r.m.s. x 8
    slow = signals.drive([signals.Segment(100.0, None, 10.0), signals.Segment(100.0, None, 20.0)], rate_hz=fs,
                         rng=np.random.default_rng(0))
    assert slow.speed is not None and slow.distance is not None
    assert set(np.unique(slow.speed)) == {10.0, 20.0} and slow.acceleration.shape[0] == int(15 * fs)
    assert np.all(np.diff(slow.distance) > 0)
