"""The spinal-dose stage: the ISO 2631-5 dose of the sensor's vertical axis on the uniform grid (docs/exposure.md).

The stage reads the grid's ``floor_z`` column (the sensor's vertical acceleration, gravity removed: the
seat surface when the sensor is there, else the seat floor, labelled by the sensor location ``seat`` or
``floor``) into a :class:`~seated_occupant.comfort.spinal_dose.SpinalDoseStream`, the recursive realisation
of Formula 1 with the clause 5.1 conditioning; peaks are found as the signal streams. Every
``metrics_period_s`` it gives a :class:`~seated_occupant.live.snapshots.SpinalSnapshot`: D_z so far,
D_zd projected to ``daily_exposure_h``, S_d, R and P for the ``spinal_*`` occupant settings (run-time
changeable: the snapshot projects the dose with the settings of the moment).

A long gap ends the stream's segment (the dose carries on, as the ISO 2631-1 doses do); the reset service
forgets it. Below :data:`~seated_occupant.comfort.spinal_response.MIN_SAMPLE_RATE_HZ` the stage is built
but measures nothing: :attr:`SpinalStage.refusal` names the rate (the pipeline's status, a diagnostics
WARN) and no dose is published. With ``keep_record`` (the offline processor) it also runs Formula 2 over
each segment in constant memory (:class:`~seated_occupant.comfort.spinal_blocks.BlockSpinalDose`), for
:meth:`SpinalStage.result`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from seated_occupant.comfort.spinal_dose import SpinalDose, SpinalDoseStream, combine_segments
from seated_occupant.comfort.spinal_response import MIN_SAMPLE_RATE_HZ
from seated_occupant.live.grid import COLUMN
from seated_occupant.live.snapshots import SpinalSnapshot
from seated_occupant.live.spinal_notes import spinal_location_note

if TYPE_CHECKING:
    from seated_occupant.comfort.spinal_blocks import BlockSpinalDose
    from seated_occupant.comfort.spinal_risk import SpinalOccupant
    from seated_occupant.live.grid import UniformGrid
    from seated_occupant.live.parameters import LiveSettings

__all__ = ["SpinalResult", "SpinalStage", "spinal_status_text"]

_Z = COLUMN["floor_z"]


class SpinalResult(NamedTuple):
    """The dose of a whole record at the sensor ``location``: the stream's (``recursive``), Formula 2's
    (``fft``, offline only) and, where there is none, why (``refusal``)."""

    location: str
    recursive: SpinalDose | None
    fft: SpinalDose | None
    refusal: str | None


class SpinalStage:
    """The ISO 2631-5 dose stage on ``grid`` at the sensor location ``sensor`` (see the module docstring)."""

    def __init__(self, settings: LiveSettings, grid: UniformGrid, sensor: str, *, keep_record: bool = False) -> None:
        self.grid, self.sensor, self.rate_hz = grid, sensor, grid.rate_hz
        self.keep_record = keep_record
        self.refusal: str | None = None
        self._settings, self._who = settings, settings.spinal_occupant()
        self._stream: SpinalDoseStream | None = None
        if self.rate_hz < MIN_SAMPLE_RATE_HZ:
            self.refusal = (f"no spinal dose at a grid rate of {self.rate_hz:.6g} Hz: ISO 2631-5 needs at least "
                            f"{MIN_SAMPLE_RATE_HZ:g} Hz (its 80 Hz band limit)")
        else:
            self._stream = self._new_stream(self._who, settings.daily_exposure_h * 3600.0)
        self._finished: list[SpinalDose] = []  # Formula 2's dose of each segment ended (keep_record)
        self._record: BlockSpinalDose | None = None  # Formula 2 of the segment now (keep_record)
        grid.attach(self)

    def _new_stream(self, occupant: SpinalOccupant, daily_exposure_s: float) -> SpinalDoseStream:
        return SpinalDoseStream(self.rate_hz, occupant=occupant, daily_exposure_s=daily_exposure_s)

    # ---- the grid stage ---------------------------------------------------------------------------------

    def take_block(self, rows: np.ndarray) -> None:
        """The block's vertical column through the stream (and kept, offline)."""
        if self._stream is None:
            return
        z = np.ascontiguousarray(rows[:, _Z])
        self._stream.push(z)
        if self.keep_record:
            if self._record is None:
                from seated_occupant.comfort.spinal_blocks import BlockSpinalDose  # scipy: offline only

                self._record = BlockSpinalDose(self.rate_hz)
            self._record.push(z)

    def end_segment(self) -> None:
        """A long gap: the filters start again, the dose carries on."""
        if self._stream is not None:
            self._stream.restart()
        if self._record is not None:
            self._finished.append(self._record.current())
            self._record = None

    def forget(self) -> None:
        """The reset service: the dose back to nothing."""
        if self._stream is not None:
            self._stream = self._new_stream(self._stream.occupant, self._stream.daily_exposure_s)
        self._finished, self._record = [], None

    # ---- readings ---------------------------------------------------------------------------------------

    def _occupant(self, settings: LiveSettings) -> SpinalOccupant:
        """The settings' occupant, built again only when they change (run-time parameters)."""
        if settings is not self._settings:
            self._settings, self._who = settings, settings.spinal_occupant()
        return self._who

    def current(self, settings: LiveSettings) -> SpinalDose | None:
        """The recursive dose so far, projected with ``settings`` (None before a sample or below the rate)."""
        self.grid.flush()
        stream = self._stream
        if stream is None or stream.n_samples == 0:
            return None
        who = self._occupant(settings)
        if stream.occupant != who or stream.daily_exposure_s != settings.daily_exposure_h * 3600.0:
            stream.occupant, stream.daily_exposure_s = who, settings.daily_exposure_h * 3600.0
        return stream.current()

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> SpinalSnapshot | None:
        """The dose now, or None while there is none."""
        dose = self.current(settings)
        return None if dose is None else SpinalSnapshot(stamp_ns, self.sensor, dose)

    def result(self, settings: LiveSettings) -> SpinalResult:
        """The whole record's dose: the stream's and, with ``keep_record``, Formula 2's over each segment."""
        recursive = self.current(settings)
        fft = None
        segments = self._finished + ([self._record.current()] if self._record is not None else [])
        if recursive is not None and segments:
            fft = combine_segments(segments, occupant=self._occupant(settings),
                                   daily_exposure_s=settings.daily_exposure_h * 3600.0)
        refusal = self.refusal if self.refusal is not None or recursive is not None else "no sample measured"
        return SpinalResult(self.sensor, recursive, fft, refusal)


def spinal_status_text(dose: SpinalDose, location: str) -> str:
    """The dose as diagnostics' ``spinal_dose`` text."""
    risk = dose.risk
    where = spinal_location_note(location)
    return (f"D_z {dose.dose:.4g} m/s^2 over {dose.measured_s:.6g} s ({dose.peak_count} peaks), D_zd "
            f"{dose.daily_dose:.4g} m/s^2 at {dose.daily_exposure_s / 3600.0:g} h, S_d "
            f"{dose.compressive_stress_mpa:.4g} MPa, R {risk.risk_factor:.3g}, P {risk.injury_probability:.3g} "
            f"({where}; {risk.occupant.sex.value}, from {risk.occupant.start_age_years} for "
            f"{risk.occupant.exposure_years} years, {risk.occupant.days_per_year} days a year)")
