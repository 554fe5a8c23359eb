"""ISO 2631-5:2018 doses from peaks (Formulas 3-5) and the Annex C injury risk, pure arithmetic (docs/exposure.md).

* Formula 3, acceleration dose of the positive peaks ``A_z,i`` of the spinal response (m/s^2):
  ``D_z = 1.07 (sum_i A_z,i^6)^(1/6)``.
* Formula 4, daily dose of a measurement of ``t_m`` representing ``t_d`` of the day:
  ``D_zd = D_z (t_d / t_m)^(1/6)``; Formula 5, several conditions j:
  ``D_zd = (sum_j D_z,j^6 t_d,j / t_m,j)^(1/6)``.
* Annex C: compressive stress ``S_d = m_z D_zd`` (MPa), static stress ``S_stat = 9.81 m_z``, ultimate
  strength at age ``b + i`` ``S_u,i = 6.75 - S_age (b + i)`` (MPa), risk factor
  ``R = (sum_{i=0}^{n-1} (S_d N^(1/6) / (S_u,i - S_stat))^6)^(1/6)`` for ``N`` exposure days a year over
  ``n`` years from the age ``b``, and injury probability ``P = 1 - exp(-(R / alpha)^beta)``.
  Constants per sex (:data:`ANNEX_C`): ``m_z`` 0.029 / 0.025 MPa per m/s^2 (the standard's 82 kg male and
  64 kg female), ``S_age`` 0.052 / 0.039 MPa per year, Weibull ``(alpha, beta)`` (1.613, 2.799) /
  (0.959, 3.709); Table C.2 gives R at 10, 50 and 90 % probability.

The standard sets no limit value on R or P; Table C.2 is for reading a result.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np

from seated_occupant import _checks
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

    from numpy.typing import ArrayLike

__all__ = [
    "ANNEX_C",
    "DOSE_FACTOR",
    "STATIC_STRESS_ACCELERATION",
    "ULTIMATE_STRENGTH_MPA",
    "AnnexCConstants",
    "Sex",
    "ShockCondition",
    "SpinalOccupant",
    "SpinalRisk",
    "acceleration_dose",
    "daily_dose",
    "daily_dose_of_conditions",
    "dose_from_sixth_power_sum",
    "injury_probability",
    "risk_of_checked_dose",
    "spinal_risk",
]

DOSE_FACTOR = 1.07  # Formula 3
ULTIMATE_STRENGTH_MPA = 6.75  # Formula C.4, S_u at age 0
STATIC_STRESS_ACCELERATION = 9.81  # m/s^2, Annex C: S_stat = 9.81 m_z (the standard's g, not 9.80665)


class Sex(Enum):
    """Sex of the occupant, which selects the Annex C constants."""

    MALE = "male"
    FEMALE = "female"


class AnnexCConstants(NamedTuple):
    """The Annex C constants of one sex."""

    stress_per_dose: float  # m_z, MPa per m/s^2
    strength_loss_per_year: float  # S_age, MPa per year of age
    weibull_alpha: float  # Table C.1
    weibull_beta: float
    risk_factor_at: tuple[float, float, float]  # Table C.2: R at 10, 50 and 90 % injury probability


ANNEX_C: Mapping[Sex, AnnexCConstants] = {
    Sex.MALE: AnnexCConstants(0.029, 0.052, 1.613, 2.799, (0.72, 1.42, 2.17)),
    Sex.FEMALE: AnnexCConstants(0.025, 0.039, 0.959, 3.709, (0.52, 0.87, 1.20)),
}


@dataclass(frozen=True)
class SpinalOccupant:
    """Who is exposed, for Annex C.

    Defaults: the worked example of ISO 2631-5:2018 Annex C (male, exposure from age 20 for 20 years,
    120 days a year; docs/exposure.md section 3). ``start_age_years`` is ``b``, ``exposure_years`` is ``n``
    (the ages b ... b + n - 1 are summed), ``days_per_year`` is ``N``. The last age must keep the ultimate
    strength above the static stress (Formula C.4 reaches it near 124 years for a male, 166 for a female).
    """

    sex: Sex = Sex.MALE  # or its value, "male" / "female"
    start_age_years: int = 20
    exposure_years: int = 20
    days_per_year: int = 120

    def __post_init__(self) -> None:
        if not isinstance(self.sex, Sex):
            known = {s.value: s for s in Sex}
            sex = known.get(self.sex.strip().lower()) if isinstance(self.sex, str) else None
            if sex is None:
                raise ParameterError(f"occupant sex: {_checks.describe(self.sex)}, expected "
                                     f"{' or '.join(known)}", parameters=("sex",))
            object.__setattr__(self, "sex", sex)  # a frozen dataclass: the name given is stored as the enum
        _checks.integer("occupant start age", self.start_age_years, minimum=0)
        _checks.integer("occupant exposure years", self.exposure_years, minimum=1)
        days = _checks.integer("occupant exposure days per year", self.days_per_year, minimum=1)
        if days > 366:
            raise ParameterError(f"occupant exposure days per year: {days}, expected an integer in [1, 366]",
                                 parameters=("days_per_year",))
        last = self.start_age_years + self.exposure_years - 1
        constants = self.constants
        margin = ULTIMATE_STRENGTH_MPA - constants.strength_loss_per_year * last - self.static_stress_mpa
        if margin <= 0:
            raise ParameterError(
                f"occupant ages: {self.start_age_years} to {last} years ({self.sex.value}), expected a last age at "
                f"which the Annex C ultimate strength exceeds the static stress (at most {self._oldest_age()} "
                "years)", parameters=("start_age_years", "exposure_years"))

    @property
    def constants(self) -> AnnexCConstants:
        """The Annex C constants of the occupant's sex."""
        return ANNEX_C[self.sex]

    @property
    def static_stress_mpa(self) -> float:
        """S_stat = 9.81 m_z (MPa)."""
        return STATIC_STRESS_ACCELERATION * self.constants.stress_per_dose

    @property
    def ages(self) -> tuple[int, ...]:
        """The ages summed in R: b, b + 1, ..., b + n - 1 (years)."""
        return tuple(range(self.start_age_years, self.start_age_years + self.exposure_years))

    @functools.cached_property
    def ultimate_strengths_mpa(self) -> tuple[float, ...]:
        """S_u,i at the ages b ... b + n - 1 (MPa; computed once per occupant)."""
        return tuple(self.ultimate_strength_mpa(age) for age in self.ages)

    @functools.cached_property
    def risk_per_stress(self) -> float:
        """R / (S_d N^(1/6)) = (sum_i (S_u,i - S_stat)^-6)^(1/6) (1/MPa; once per occupant: R is this times
        ``S_d N^(1/6)``, which the live stage needs every metrics period)."""
        static = self.static_stress_mpa
        return cast("float", math.fsum((1 / (s - static)) ** 6 for s in self.ultimate_strengths_mpa) ** (1 / 6))

    def ultimate_strength_mpa(self, age_years: int) -> float:
        """S_u at ``age_years`` (Formula C.4, MPa)."""
        return ULTIMATE_STRENGTH_MPA - self.constants.strength_loss_per_year * age_years

    def _oldest_age(self) -> int:
        """The last age at which S_u,i - S_stat > 0."""
        return math.ceil((ULTIMATE_STRENGTH_MPA - self.static_stress_mpa) / self.constants.strength_loss_per_year) - 1


def _dose(what: str, value: object) -> float:
    return _checks.within(what, value, low=0.0, unit="m/s^2")


def dose_from_sixth_power_sum(sixth_power_sum: float) -> float:
    """Formula 3 from ``sum A_z,i^6`` ((m/s^2)^6): ``1.07 (sum)^(1/6)`` (m/s^2)."""
    return cast("float", DOSE_FACTOR * sixth_power_sum ** (1 / 6))


def acceleration_dose(peaks: ArrayLike) -> float:
    """D_z (Formula 3, m/s^2) of the positive peaks ``peaks`` (m/s^2) of the spinal response; 0 for none."""
    values = np.asarray(_checks.as_float_array("spinal response peaks", peaks, error=InputSignalError)).ravel()
    bad = values[~(np.isfinite(values) & (values > 0))]
    if bad.size:
        raise InputSignalError(f"spinal response peaks: {_checks.describe(bad[0])} m/s^2, expected positive peaks")
    return dose_from_sixth_power_sum(math.fsum((values**6).tolist()))


class ShockCondition(NamedTuple):
    """One exposure condition of Formula 5: a dose measured over ``measured_s`` that stands for
    ``exposure_s`` of the day."""

    dose: float  # D_z, m/s^2
    measured_s: float  # t_m
    exposure_s: float  # t_d


def daily_dose(dose: float, measured_s: float, exposure_s: float) -> float:
    """D_zd = D_z (t_d / t_m)^(1/6) (Formula 4, m/s^2); times in s."""
    return daily_dose_of_conditions([ShockCondition(dose, measured_s, exposure_s)])


def daily_dose_of_conditions(conditions: Iterable[ShockCondition]) -> float:
    """D_zd = (sum_j D_z,j^6 t_d,j / t_m,j)^(1/6) over several conditions (Formula 5, m/s^2)."""
    terms = []
    for j, condition in enumerate(conditions):
        dose = _dose(f"shock condition {j} dose", condition.dose)
        measured = _checks.positive(f"shock condition {j} measured time", condition.measured_s, unit="s")
        exposure = _checks.positive(f"shock condition {j} daily exposure", condition.exposure_s, unit="s")
        terms.append(dose**6 * (exposure / measured))
    if not terms:
        raise InputSignalError("daily dose: need at least one shock condition")
    return cast("float", math.fsum(terms) ** (1 / 6))


def injury_probability(risk_factor: float, sex: Sex) -> float:
    """P = 1 - exp(-(R / alpha)^beta) (Annex C, Weibull; dimensionless, 0 to 1)."""
    return _probability(_checks.within("risk factor R", risk_factor, low=0.0), ANNEX_C[sex])


def _probability(risk_factor: float, c: AnnexCConstants) -> float:
    return -math.expm1(-((risk_factor / c.weibull_alpha) ** c.weibull_beta))


@dataclass(frozen=True)
class SpinalRisk:
    """Annex C for one daily dose and one occupant (stresses in MPa, R and P dimensionless)."""

    daily_dose: float  # D_zd, m/s^2
    occupant: SpinalOccupant
    compressive_stress_mpa: float  # S_d
    static_stress_mpa: float  # S_stat
    ultimate_strength_mpa: tuple[float, ...]  # S_u,i at the ages b ... b + n - 1
    risk_factor: float  # R
    injury_probability: float  # P


def spinal_risk(daily_dose: float, occupant: SpinalOccupant | None = None) -> SpinalRisk:
    """Annex C risk of a daily dose ``daily_dose`` (D_zd, m/s^2) for ``occupant`` (default: the worked example's)."""
    who = occupant if occupant is not None else SpinalOccupant()
    return risk_of_checked_dose(_dose("daily dose D_zd", daily_dose), who)


def risk_of_checked_dose(daily_dose: float, occupant: SpinalOccupant) -> SpinalRisk:
    """:func:`spinal_risk` of a daily dose already known to be a finite number >= 0 (m/s^2; the streaming
    dose's, read every metrics period: no checks)."""
    who, dose = occupant, daily_dose
    stress = who.constants.stress_per_dose * dose
    risk = stress * who.days_per_year ** (1 / 6) * who.risk_per_stress
    return SpinalRisk(daily_dose=dose, occupant=who, compressive_stress_mpa=stress,
                      static_stress_mpa=who.static_stress_mpa, ultimate_strength_mpa=who.ultimate_strengths_mpa,
                      risk_factor=risk, injury_probability=_probability(risk, who.constants))

