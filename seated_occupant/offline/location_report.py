"""One location of a processed recording (``floor`` or ``seat``, ``trunk``, ``head``): its assessment, typed.

A location's entry in report.json is ``measured_s`` (the time covered there) followed by exactly what the
comfort command prints for a record (:meth:`~seated_occupant.comfort.assessment.RecordAssessment.as_dict`:
location, notes, per-axis weighting and metrics with units, the total value or the weighted root-sum-square
with the reason it is not one, MSDV, comfort reactions and, at the sensor location, the health assessment).
:class:`LocationReport` carries that entry as the comfort layer wrote it (the one writer of the layout, so
report.json and ``comfort --json`` cannot drift apart) and reads from it, checked and typed, the values that
the summary, the fleet table and the commands use, and the ISO 2631-5 dose ``spinal_dose.D_z`` where an
entry has one (the daily exposure adds it up). Light: no numpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from seated_occupant.comfort.axes import Axis
from seated_occupant.errors import ReportFormatError
from seated_occupant.offline._json import JsonObject, Reader
from seated_occupant.offline.spinal_report import SpinalDoseValues

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["AxisValues", "HealthValues", "LocationReport"]


@dataclass(frozen=True)
class AxisValues:
    """One axis of a location: its frequency weighting and its metrics by name (``rms``, ``mtvv``, ``vdv``,
    ``peak``, ``crest_factor``, the ratios and the unweighted values: m/s^2, VDV m/s^1.75), None where not
    finite."""

    weighting: str | None
    metrics: Mapping[str, float | None]

    @property
    def rms(self) -> float | None:
        """Weighted r.m.s. a_w, m/s^2."""
        return self.metrics.get("rms")

    @property
    def mtvv(self) -> float | None:
        """Maximum transient vibration value, m/s^2."""
        return self.metrics.get("mtvv")

    @property
    def vdv(self) -> float | None:
        """Vibration dose value, m/s^1.75."""
        return self.metrics.get("vdv")

    @property
    def peak(self) -> float | None:
        """Weighted peak, m/s^2."""
        return self.metrics.get("peak")

    @property
    def crest_factor(self) -> float | None:
        """Weighted peak over a_w."""
        return self.metrics.get("crest_factor")


@dataclass(frozen=True)
class HealthValues:
    """The health assessment at the sensor location (ISO 2631-1 clause 7, EU 2002/44/EC, Annex B)."""

    exposure_h: float | None  # the daily exposure the record stands for
    governing_axis: Axis | None  # highest k a_w
    a8: float | None  # m/s^2
    a8_zone: str | None  # against the EU action and limit values
    daily_vdv: float | None  # m/s^1.75
    vdv_zone: str | None
    caution_zone: str | None  # ISO 2631-1 Annex B, r.m.s. method


@dataclass(frozen=True)
class LocationReport:
    """A location's report entry (``entry``, as written) and its values, read from it (:meth:`read`)."""

    name: str
    entry: JsonObject
    measured_s: float | None
    axes: Mapping[Axis, AxisValues]
    total_value: float | None  # ISO 2631-1 total value a_v (m/s^2) where the location has one
    weighted_rss: float | None  # root-sum-square of the weighted axes where a_v is not an ISO quantity
    msdv: float | None  # motion sickness dose value, m/s^1.5 (vertical, Wf)
    comfort_reactions: tuple[str, ...]
    health: HealthValues | None
    spinal_dose: float | None = None  # ISO 2631-5 D_z (m/s^2) where the entry has one (``exposure`` uses it)
    spinal: SpinalDoseValues | None = None  # the whole ``spinal_dose`` block, read (offline.spinal_report)

    @classmethod
    def read(cls, name: str, entry: Reader) -> LocationReport:
        """The location ``name`` from its report entry; ReportFormatError naming the path of a wrong value."""
        axes = {}
        for key, axis in entry.children("axes").items():
            try:
                which = Axis(key)
            except ValueError:
                raise ReportFormatError(f"{entry.source}: {axis.where}: not an axis (x, y or z)") from None
            metrics = {metric: value.number("value") for metric, value in axis.children("metrics").items()}
            axes[which] = AxisValues(axis.text("weighting"), metrics)
        total, rss = entry.child("total_value"), entry.child("weighted_rss")
        sickness = entry.child("motion_sickness")
        msdv = sickness.child("msdv") if sickness is not None else None
        comfort = entry.child("comfort")
        block = entry.child("spinal_dose")
        spinal = None if block is None else SpinalDoseValues.read(block)
        return cls(name=name, entry=entry.as_document(), measured_s=entry.number("measured_s"), axes=axes,
                   total_value=None if total is None else total.number("value"),
                   weighted_rss=None if rss is None else rss.number("value"),
                   msdv=None if msdv is None else msdv.number("value"),
                   comfort_reactions=() if comfort is None else comfort.texts("reactions"),
                   health=_health(entry.child("health")), spinal_dose=None if spinal is None else spinal.dose,
                   spinal=spinal)

    @classmethod
    def of(cls, name: str, entry: JsonObject) -> LocationReport:
        """The location ``name`` from an entry just made (``measured_s`` and ``RecordAssessment.as_dict()``)."""
        return cls.read(name, Reader(entry, source="assessment", where=f"locations.{name}"))

    def to_dict(self) -> dict[str, object]:
        """The report entry, as written."""
        return dict(self.entry)


def _health(health: Reader | None) -> HealthValues | None:
    if health is None:
        return None
    governing = health.text("governing_axis")
    try:
        axis = None if governing is None else Axis(governing)
    except ValueError:
        raise ReportFormatError(f"{health.source}: {health.where}.governing_axis: {governing!r}, expected x, y "
                                "or z") from None
    zone = health.child("iso_caution_zone_rms")
    a8, vdv = health.child("a8"), health.child("daily_vdv")
    return HealthValues(exposure_h=health.number("exposure_h"), governing_axis=axis,
                        a8=None if a8 is None else a8.number("value"), a8_zone=health.text("a8_eu_2002_44"),
                        daily_vdv=None if vdv is None else vdv.number("value"),
                        vdv_zone=health.text("vdv_eu_2002_44"),
                        caution_zone=None if zone is None else zone.text("zone"))
