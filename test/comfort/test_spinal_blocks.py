"""Formula 2 in blocks (comfort/spinal_blocks.py) against Formula 2 over the whole record (one transform).

The two differ only by the taps of the band-limited response beyond 5.3 s (its non-causal part decays as
1/k at low rates): D_z within 1e-5 at 160 Hz and 1e-12 at 1 kHz, whatever the chunking, on noise with
shocks; the peaks and the measured time the same."""

from __future__ import annotations

import numpy as np
import pytest
from spinal_reference import half_sine

from seated_occupant.comfort.spinal_blocks import BlockSpinalDose
from seated_occupant.comfort.spinal_dose import SpinalMethod, record_spinal_dose
from seated_occupant.comfort.spinal_risk import Sex, SpinalOccupant


@pytest.mark.parametrize(("fs", "tolerance"), [(160.0, 1e-5), (1000.0, 1e-12)])
def test_blocks_give_the_whole_record_transforms_dose(fs: float, tolerance: float) -> None:
    x = np.random.default_rng(2).normal(0.0, 1.0, int(60 * fs)) + half_sine(
        fs, 12.0, 0.03, starts=tuple(range(5, 60, 6)), duration=60.0)
    exact = record_spinal_dose(x, fs, method=SpinalMethod.FFT)
    for chunk in (256, 5000, x.size):
        blocks = BlockSpinalDose(fs)
        for k in range(0, x.size, chunk):
            blocks.push(x[k:k + chunk])
        dose = blocks.current()
        assert dose.method is SpinalMethod.FFT and dose.dose == pytest.approx(exact.dose, rel=tolerance)
        assert abs(dose.peak_count - exact.peak_count) <= (1 if fs < 200 else 0)  # a peak near the count floor
        assert dose.measured_s == exact.measured_s
        assert blocks.current() == dose  # reading changes nothing


def test_a_record_shorter_than_the_start_window_and_the_occupant() -> None:
    x = half_sine(500.0, 10.0, 0.05, starts=(0.2,), duration=0.6)
    who = SpinalOccupant(sex=Sex.FEMALE)
    blocks = BlockSpinalDose(500.0, occupant=who, daily_exposure_s=3600.0)
    blocks.push(x)
    exact = record_spinal_dose(x, 500.0, occupant=who, daily_exposure_s=3600.0)
    assert blocks.current().dose == pytest.approx(exact.dose, rel=1e-9)
    assert blocks.current().risk.risk_factor == pytest.approx(exact.risk.risk_factor, rel=1e-9)
