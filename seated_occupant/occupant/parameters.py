"""Occupant parameter set of the 5-DOF seated-human model (Bae & Kang 2018), SI units.

One table, :data:`PARAMETER_TABLE`, lists every numeric parameter with its unit, the symbol and unit the
paper uses, and its allowed range. It drives loading, validation and the documentation of the YAML file
(``config/occupant_bae_kang_2018.yaml``), so adding a parameter is one row here plus one field below.
Parameters are built from a mapping (:func:`occupant_from_mapping`); reading a file into one is
:func:`seated_occupant.io.occupant_file.load_occupant` (the model core reads no files).

Angles are in radians inside and in the file (the paper's degrees are noted in the file's comments).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant import _checks
from seated_occupant.errors import ParameterError
from seated_occupant.limits import STANDARD_GRAVITY_MPS2

if TYPE_CHECKING:
    from pathlib import Path

__all__ = [
    "ELEMENT_DAMPER_FIELDS",
    "ELEMENT_STIFFNESS_FIELDS",
    "PARAMETER_TABLE",
    "Backrest",
    "ContactModel",
    "OccupantParameters",
    "ParameterSource",
    "ParameterSpec",
    "SeatPreload",
    "default_occupant_file",
    "occupant_from_mapping",
]


class ContactModel(str, Enum):
    """How a seat-pan spring/damper element acts when the body would lift off the cushion."""

    #: Total spring + damper force clipped at zero: the cushion pushes, never pulls, never sticks (default).
    CLIPPED_FORCE = "clipped_force"
    #: Spring-only gap law (the paper's Section 4): spring and damper act while the spring is compressed.
    GAP = "gap"
    #: Linear two-sided element (the linear model's assumption; for checks such as energy conservation).
    BILATERAL = "bilateral"


class Backrest(str, Enum):
    """What the backrest springs (3, 4) are attached to."""

    #: A backrest that does not move (the paper's model).
    FIXED = "fixed"
    #: A backrest that moves vertically with the seat floor (a vehicle seat).
    MOVING = "moving"


class SeatPreload(str, Enum):
    """How the unknown free lengths of the springs are chosen (docs/model.md section 2)."""

    #: (a) The paper posture is the static equilibrium, both seat-pan springs equally compressed.
    EQUAL_COMPRESSION = "equal_compression"
    #: (b) Every spring unstressed at the paper posture; the body then settles under gravity.
    UNSTRESSED_AT_POSTURE = "unstressed_at_posture"


class ParameterSpec(NamedTuple):
    """One numeric occupant parameter: SI unit, paper symbol and unit, allowed closed/open range."""

    name: str
    unit: str
    symbol: str
    paper_unit: str
    minimum: float
    maximum: float
    minimum_inclusive: bool
    description: str

    def check(self, value: object) -> float:
        """Return ``value`` as a float or raise :class:`ParameterError` naming the key and the range."""
        what = f"occupant parameter {self.name!r}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            msg = f"{what}: {_checks.describe(value)} (a {type(value).__name__}), expected a number in {self.unit}"
            raise ParameterError(msg, parameters=(self.name,))
        try:
            return _checks.within(what, value, low=self.minimum, low_inclusive=self.minimum_inclusive,
                                  high=self.maximum, unit=self.unit)
        except ParameterError as error:
            # Someone who typed degrees needs to see the range in degrees too.
            degrees = (f" ({math.degrees(self.minimum):g} to {math.degrees(self.maximum):g} deg; angles are in "
                       "radians)") if self.unit == "rad" else ""
            raise ParameterError(f"{error}{degrees}", parameters=(self.name,)) from None


_DEG = math.pi / 180.0


def _spec(name: str, unit: str, symbol: str, paper_unit: str, low: float, high: float, *, closed: bool = False,
          description: str) -> ParameterSpec:
    return ParameterSpec(name, unit, symbol, paper_unit, low, high, closed, description)


#: Every numeric occupant parameter, in file order.
PARAMETER_TABLE: tuple[ParameterSpec, ...] = (
    _spec("lower_body_mass", "kg", "m1", "kg", 0.0, 500.0, description="mass of thighs and pelvis"),
    _spec("trunk_mass", "kg", "m2", "kg", 0.0, 500.0, description="mass of the trunk"),
    _spec("head_mass", "kg", "m3", "kg", 0.0, 100.0, description="mass of head and neck"),
    _spec("lower_body_inertia", "kg m^2", "J1", "kg m^2", 0.0, 50.0,
          description="lower-body moment of inertia about its centre of mass"),
    _spec("trunk_inertia", "kg m^2", "J2", "kg m^2", 0.0, 50.0,
          description="trunk moment of inertia about its centre of mass"),
    _spec("head_inertia", "kg m^2", "J3", "kg m^2", 0.0, 10.0,
          description="head moment of inertia about its centre of mass"),
    _spec("lower_body_length", "m", "Lth", "mm", 0.0, 2.0, description="hip joint to knee end of the lower body"),
    _spec("trunk_length", "m", "Ltr", "mm", 0.0, 2.0, description="hip joint to neck joint"),
    _spec("head_length", "m", "Lh", "mm", 0.0, 1.0, description="neck joint to top of the head"),
    _spec("seat_spring_1_position", "m", "L1", "mm", 0.0, 2.0, closed=True,
          description="hip joint to seat-pan element 1 (rear), along the lower body"),
    _spec("seat_spring_2_position", "m", "L2", "mm", 0.0, 2.0, closed=True,
          description="hip joint to seat-pan element 2 (front), along the lower body"),
    _spec("backrest_spring_3_position", "m", "L3", "mm", 0.0, 2.0, closed=True,
          description="hip joint to backrest element 3 (lower), along the trunk"),
    _spec("backrest_spring_4_position", "m", "L4", "mm", 0.0, 2.0, closed=True,
          description="hip joint to backrest element 4 (upper), along the trunk"),
    _spec("lower_body_thickness", "m", "Lt1", "mm", 0.0, 1.0,
          description="thickness of the lower body (contact points lie half of it below the axis)"),
    _spec("trunk_thickness", "m", "Lt2", "mm", 0.0, 1.0,
          description="thickness of the trunk (contact points lie half of it behind the axis)"),
    _spec("seat_spring_1_stiffness", "N/m", "k1", "kN/m", 0.0, 1e7, description="seat-pan element 1 stiffness"),
    _spec("seat_spring_2_stiffness", "N/m", "k2", "kN/m", 0.0, 1e7, description="seat-pan element 2 stiffness"),
    _spec("backrest_spring_3_stiffness", "N/m", "k3", "kN/m", 0.0, 1e7, closed=True,
          description="backrest element 3 stiffness"),
    _spec("backrest_spring_4_stiffness", "N/m", "k4", "kN/m", 0.0, 1e7, closed=True,
          description="backrest element 4 stiffness"),
    _spec("hip_torsional_stiffness", "N m/rad", "kt1", "kN m/rad", 0.0, 1e6,
          description="torsional spring between lower body and trunk"),
    _spec("neck_torsional_stiffness", "N m/rad", "kt2", "kN m/rad", 0.0, 1e6,
          description="torsional spring between trunk and head"),
    _spec("seat_damper_1", "N s/m", "c1", "kN s/m", 0.0, 1e6, closed=True, description="seat-pan element 1 damping"),
    _spec("seat_damper_2", "N s/m", "c2", "kN s/m", 0.0, 1e6, closed=True, description="seat-pan element 2 damping"),
    _spec("backrest_damper_3", "N s/m", "c3", "kN s/m", 0.0, 1e6, closed=True,
          description="backrest element 3 damping"),
    _spec("backrest_damper_4", "N s/m", "c4", "kN s/m", 0.0, 1e6, closed=True,
          description="backrest element 4 damping"),
    _spec("hip_torsional_damper", "N m s/rad", "ct1", "kN m s/rad", 0.0, 1e5, closed=True,
          description="torsional damper between lower body and trunk"),
    _spec("neck_torsional_damper", "N m s/rad", "ct2", "kN m s/rad", 0.0, 1e5, closed=True,
          description="torsional damper between trunk and head"),
    _spec("seat_pan_angle", "rad", "theta10", "deg", -30 * _DEG, 45 * _DEG, closed=True,
          description="lower-body angle from the horizontal, forward positive"),
    _spec("backrest_angle", "rad", "theta20", "deg", 60 * _DEG, 160 * _DEG, closed=True,
          description="trunk/backrest angle from the horizontal (90 deg is upright)"),
    _spec("head_angle", "rad", "theta30", "deg", 45 * _DEG, 150 * _DEG, closed=True,
          description="head angle from the horizontal"),
    _spec("gravity", "m/s^2", "g", "m/s^2", 0.0, 30.0, closed=True, description="gravitational acceleration"),
)

#: Stiffness and damper fields of the six force elements, in the equations' element order
#: (seat-pan 1, 2, backrest 3, 4, hip, neck).
ELEMENT_STIFFNESS_FIELDS = ("seat_spring_1_stiffness", "seat_spring_2_stiffness", "backrest_spring_3_stiffness",
                            "backrest_spring_4_stiffness", "hip_torsional_stiffness", "neck_torsional_stiffness")
ELEMENT_DAMPER_FIELDS = ("seat_damper_1", "seat_damper_2", "backrest_damper_3", "backrest_damper_4",
                         "hip_torsional_damper", "neck_torsional_damper")

_ENUM_KEYS: dict[str, type[Enum]] = {
    "contact_model": ContactModel,
    "backrest": Backrest,
    "seat_preload": SeatPreload,
}
_TEXT_KEYS = ("name",)


@dataclass(frozen=True)
class OccupantParameters:
    """Immutable parameters of one occupant on one seat, SI units (see :data:`PARAMETER_TABLE`).

    The defaults are the paper's subject: Table 1 (inertia and geometry), Table 3 optimised stiffness and
    damping, posture 12/111/100 deg. ``backrest`` defaults to :attr:`Backrest.MOVING` (a vehicle seat);
    reproducing the paper's curves needs :attr:`Backrest.FIXED`.
    """

    name: str = "bae_kang_2018"
    lower_body_mass: float = 10.49
    trunk_mass: float = 33.98
    head_mass: float = 6.67
    lower_body_inertia: float = 0.23
    trunk_inertia: float = 2.05
    head_inertia: float = 0.03
    lower_body_length: float = 0.5717
    trunk_length: float = 0.5986
    head_length: float = 0.2171
    seat_spring_1_position: float = 0.088
    seat_spring_2_position: float = 0.4598
    backrest_spring_3_position: float = 0.100
    backrest_spring_4_position: float = 0.4789
    lower_body_thickness: float = 0.1562
    trunk_thickness: float = 0.224
    seat_spring_1_stiffness: float = 66.60e3
    seat_spring_2_stiffness: float = 66.60e3
    backrest_spring_3_stiffness: float = 95.54e3
    backrest_spring_4_stiffness: float = 95.54e3
    hip_torsional_stiffness: float = 1.42e3
    neck_torsional_stiffness: float = 1.12e3
    seat_damper_1: float = 0.89e3
    seat_damper_2: float = 0.89e3
    backrest_damper_3: float = 0.94e3
    backrest_damper_4: float = 0.94e3
    hip_torsional_damper: float = 0.30e3
    neck_torsional_damper: float = 0.20e3
    seat_pan_angle: float = math.radians(12.0)
    backrest_angle: float = math.radians(111.0)
    head_angle: float = math.radians(100.0)
    gravity: float = STANDARD_GRAVITY_MPS2
    contact_model: ContactModel = ContactModel.CLIPPED_FORCE
    backrest: Backrest = Backrest.MOVING
    seat_preload: SeatPreload = SeatPreload.EQUAL_COMPRESSION
    #: Where the values were read (file and key lines), for messages; not a parameter (never compared).
    source: ParameterSource | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        for spec in PARAMETER_TABLE:
            object.__setattr__(self, spec.name, spec.check(getattr(self, spec.name)))
        for key, enum_type in _ENUM_KEYS.items():
            object.__setattr__(self, key, _as_enum(key, getattr(self, key), enum_type))
        if not isinstance(self.name, str) or not self.name:
            msg = f"occupant parameter 'name': {_checks.describe(self.name)}, expected a non-empty string"
            raise ParameterError(msg, parameters=("name",))
        if (
            self.seat_spring_1_position >= self.lower_body_length
            or self.seat_spring_2_position > self.lower_body_length
        ):
            msg = (
                f"occupant parameters: seat springs at {self.seat_spring_1_position:g} m and "
                f"{self.seat_spring_2_position:g} m must lie on the lower body (length {self.lower_body_length:g} m)"
            )
            off = ("seat_spring_1_position" if self.seat_spring_1_position >= self.lower_body_length
                   else "seat_spring_2_position")
            raise ParameterError(msg, parameters=(off, "lower_body_length"))
        if self.seat_spring_1_position == self.seat_spring_2_position:
            msg = (f"occupant parameters: seat springs 1 and 2 are both at {self.seat_spring_1_position:g} m; they "
                   "must differ")
            raise ParameterError(msg, parameters=("seat_spring_1_position", "seat_spring_2_position"))
        if self.backrest_spring_3_position == self.backrest_spring_4_position:
            msg = (
                f"occupant parameters: backrest springs 3 and 4 are both at {self.backrest_spring_3_position:g} m; "
                "they must differ so that the backrest can carry a couple"
            )
            raise ParameterError(msg, parameters=("backrest_spring_3_position", "backrest_spring_4_position"))

    # Short aliases used by the equations, named as in the paper.
    @property
    def total_mass(self) -> float:
        """Mass of the whole occupant, kg."""
        return self.lower_body_mass + self.trunk_mass + self.head_mass

    @property
    def posture(self) -> tuple[float, float, float]:
        """Paper posture (seat pan, backrest, head) angles from the horizontal, rad."""
        return (self.seat_pan_angle, self.backrest_angle, self.head_angle)

    def replace(self, **changes: Any) -> OccupantParameters:  # Any: parameter values of mixed types
        """Return a copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def element_stiffness(self) -> tuple[float, ...]:
        """Stiffness of the six elements in equation order (N/m for 1-4, N m/rad for hip and neck)."""
        return tuple(getattr(self, name) for name in ELEMENT_STIFFNESS_FIELDS)

    @property
    def element_damping(self) -> tuple[float, ...]:
        """Damping of the six elements in equation order (N s/m for 1-4, N m s/rad for hip and neck)."""
        return tuple(getattr(self, name) for name in ELEMENT_DAMPER_FIELDS)

    def without_damping(self) -> OccupantParameters:
        """Return a copy with every damper set to zero (for energy checks)."""
        return self.replace(**dict.fromkeys(ELEMENT_DAMPER_FIELDS, 0.0))

    def to_mapping(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """Return the parameters as a plain mapping (enums as their file strings), the file format."""
        out: dict[str, Any] = {"name": self.name}
        out.update({spec.name: getattr(self, spec.name) for spec in PARAMETER_TABLE})
        out.update({key: getattr(self, key).value for key in _ENUM_KEYS})
        return out


def _as_enum(key: str, value: object, enum_type: type[Enum]) -> Any:  # Any: parameter values of mixed types
    if isinstance(value, enum_type):
        return value
    allowed = ", ".join(repr(m.value) for m in enum_type)
    try:
        return enum_type(value)
    except ValueError:
        msg = f"occupant parameter {key!r}: {_checks.describe(value)}, expected one of {allowed}"
        raise ParameterError(msg, parameters=(key,)) from None


@dataclass(frozen=True)
class ParameterSource:
    """Where a parameter set was read: the file and the line of each key (1-based)."""

    file: str
    lines: Mapping[str, int]
    first_line: int = 1

    def where(self, keys: tuple[str, ...] = ()) -> str:
        """``occupant file 'F' line N`` for the first of ``keys`` in the file (else the mapping's first line)."""
        known = [self.lines[k] for k in keys if k in self.lines]
        return f"occupant file {self.file!r} line {known[0] if known else self.first_line}"


def occupant_from_mapping(data: Mapping[str, Any], *, source: str | ParameterSource = "occupant mapping",
                          ) -> OccupantParameters:  # Any: JSON/YAML-ready values of mixed types
    """Build validated parameters from a mapping; every key of :data:`PARAMETER_TABLE` is required.

    ``source``: a name for messages, or the :class:`ParameterSource` of a file (messages then name the
    file and the line of the key concerned).

    Raises:
        ParameterError: a missing or unknown key, a wrong type or a value out of range; the message names
            ``source``, the key, the value and what is allowed.
    """
    def where(*keys: str) -> str:
        return source.where(keys) if isinstance(source, ParameterSource) else source

    if not isinstance(data, Mapping):
        msg = f"{where()}: {type(data).__name__}, expected a mapping of parameter names to values"
        raise ParameterError(msg)
    known = {spec.name for spec in PARAMETER_TABLE} | set(_ENUM_KEYS) | set(_TEXT_KEYS)
    unknown = [k for k in data if k not in known]
    if unknown:
        key = unknown[0]
        close = difflib.get_close_matches(str(key), sorted(known), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else f"; known parameters are {', '.join(sorted(known))}"
        msg = f"{where(key)}: unknown parameter {_checks.describe(key)}{hint}"
        raise ParameterError(msg, parameters=(str(key),))
    missing = (
        [k for k in _TEXT_KEYS if k not in data]
        + [spec.name for spec in PARAMETER_TABLE if spec.name not in data]
        + [k for k in _ENUM_KEYS if k not in data]
    )
    if missing:
        msg = f"{where()}: missing parameter {missing[0]!r} ({_describe(missing[0])})"
        raise ParameterError(msg, parameters=(missing[0],))
    try:
        return OccupantParameters(**dict(data), source=source if isinstance(source, ParameterSource) else None)
    except ParameterError as exc:
        raise ParameterError(f"{where(*exc.parameters)}: {exc}", parameters=exc.parameters) from None


def _describe(key: str) -> str:
    if key == "name":
        return "the occupant's name, a string"
    for spec in PARAMETER_TABLE:
        if spec.name == key:
            return f"{spec.description}, in {spec.unit}"
    enum_type = _ENUM_KEYS[key]
    return "one of " + ", ".join(repr(m.value) for m in enum_type)


def default_occupant_file() -> Path:
    """Path of the shipped default occupant file (``bae_kang_2018``), found without importing ROS where an
    install puts it (:func:`~seated_occupant.occupant.shipped.config_folders`)."""
    from seated_occupant.occupant.shipped import shipped_occupant_file

    return shipped_occupant_file()
