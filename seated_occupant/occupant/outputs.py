"""Readable output kinematics: segment centres of mass and every column of the simulation output table.

Paper Eq. (1): the centre of mass of each segment is the hip joint plus a chain of lever arms, each of a
length ``L`` along one segment angle ``theta``, contributing ``L (cos theta, sin theta)`` to ``(x, z)``
(x forward, z up, m). Differentiating the chain gives the velocity ``G q'`` and the acceleration
``G q'' + sum L (-cos theta, -sin theta) theta'^2``, with ``G`` (2, 5) the centre of mass's velocity
Jacobian (the ``G_i`` of :mod:`.equations`).

This module is the readable statement of the outputs: :func:`output_values` computes each column of
:data:`~seated_occupant.occupant.integration.OUTPUT_COLUMNS` by name, and :mod:`.linear` takes its output
rows from :func:`centre_of_mass_jacobian`. The compiled kernel (``integration._write_outputs``) writes the
same formulas out by hand for speed; ``test/occupant/test_model_consistency.py`` keeps the two equal.
"""

from __future__ import annotations

import math
from enum import Enum

import numpy as np

from seated_occupant.occupant.equations import P_LH, P_LTH, P_LTR, element_state

__all__ = ["Segment", "centre_of_mass_jacobian", "centre_of_mass_motion", "output_values"]

#: Generalised coordinate, velocity and acceleration output names, in the order of ``q``.
COORDINATE_NAMES = ("hip_fore_aft", "hip_vertical", "lower_body_angle", "trunk_angle", "head_angle")
VELOCITY_NAMES = ("hip_fore_aft_velocity", "hip_vertical_velocity", "lower_body_angular_velocity",
                  "trunk_angular_velocity", "head_angular_velocity")
ACCELERATION_NAMES = ("hip_fore_aft_accel", "hip_vertical_accel", "lower_body_angular_accel", "trunk_angular_accel",
                      "head_angular_accel")


class Segment(str, Enum):
    """Rigid segments of the model, by the name their outputs carry."""

    LOWER_BODY = "lower_body"
    TRUNK = "trunk"
    HEAD = "head"


def _lever_chain(segment: Segment, lengths: tuple[float, float, float]) -> tuple[tuple[int, float], ...]:
    """Lever arms (index of the angle in ``q``, length in m) from the hip joint to the centre of mass."""
    lower_body, trunk, head = lengths
    chains = {
        Segment.LOWER_BODY: ((2, 0.5 * lower_body),),
        Segment.TRUNK: ((3, 0.5 * trunk),),
        Segment.HEAD: ((3, trunk), (4, 0.5 * head)),  # along the whole trunk to the neck, then half the head
    }
    return chains[Segment(segment)]


def centre_of_mass_jacobian(segment: Segment | str, q: np.ndarray, lengths: tuple[float, float, float]
                            ) -> np.ndarray:
    """Velocity Jacobian ``G`` (2, 5) of a segment's centre of mass: ``(x', z') = G q'``.

    Args:
        segment: which centre of mass.
        q: configuration (5,), m and rad.
        lengths: (lower body, trunk, head) lengths, m.

    Returns:
        Rows fore-aft and vertical; unit-free for the hip coordinates, m/rad for the angles.
    """
    g = np.zeros((2, 5))
    g[0, 0] = g[1, 1] = 1.0
    for j, length in _lever_chain(Segment(segment), lengths):
        g[0, j] -= length * math.sin(q[j])
        g[1, j] += length * math.cos(q[j])
    return g


def centre_of_mass_motion(segment: Segment | str, q: np.ndarray, v: np.ndarray, qdd: np.ndarray,
                          lengths: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position (m), velocity (m/s) and acceleration (m/s^2) of a segment's centre of mass, each (2,) = (x, z).

    Args:
        q, v, qdd: generalised coordinates, velocities and accelerations (5,), SI.
        lengths: (lower body, trunk, head) lengths, m.
    """
    chain = _lever_chain(Segment(segment), lengths)
    position = np.array([q[0], q[1]], dtype=float)
    centripetal = np.zeros(2)
    for j, length in chain:
        position += length * np.array([math.cos(q[j]), math.sin(q[j])])
        centripetal -= length * v[j] ** 2 * np.array([math.cos(q[j]), math.sin(q[j])])
    g = centre_of_mass_jacobian(segment, q, lengths)
    return position, g @ v, g @ qdd + centripetal


def output_values(packed: np.ndarray, q: np.ndarray, v: np.ndarray, qdd: np.ndarray, zb: float, zbd: float,
                  zbdd: float) -> dict[str, float]:
    """Every output column, by name, of one state: what the integrator writes per sample.

    Args:
        packed: the kernels' parameter vector (``equations.pack_parameters``).
        q, v, qdd: generalised coordinates, velocities and accelerations (5,), SI.
        zb, zbd, zbdd: seat-floor vertical displacement (m), velocity (m/s) and acceleration (m/s^2; NaN
            where the input is a displacement and the acceleration is not known).

    Returns:
        Mapping from each name of ``integration.OUTPUT_COLUMNS`` to its value (SI; seat forces in N,
        compression positive; contact flags 1.0 or 0.0).
    """
    q, v, qdd = (np.asarray(x, dtype=float) for x in (q, v, qdd))
    values: dict[str, float] = {}
    for names, x in ((COORDINATE_NAMES, q), (VELOCITY_NAMES, v), (ACCELERATION_NAMES, qdd)):
        values.update(zip(names, x.tolist(), strict=True))
    lengths = (float(packed[P_LTH]), float(packed[P_LTR]), float(packed[P_LH]))
    for segment in (Segment.HEAD, Segment.TRUNK):
        position, velocity, acceleration = centre_of_mass_motion(segment, q, v, qdd, lengths)
        for axis, i in (("fore_aft", 0), ("vertical", 1)):
            values[f"{segment.value}_{axis}"] = float(position[i])
            values[f"{segment.value}_{axis}_velocity"] = float(velocity[i])
            values[f"{segment.value}_{axis}_accel"] = float(acceleration[i])
    *_, force, contact = element_state(q, v, zb, zbd, packed)
    for e in range(2):
        values[f"seat_{e + 1}_force"] = float(-force[e])  # element forces are tension-positive
        values[f"seat_{e + 1}_contact"] = float(contact[e])
    values["base_displacement"] = float(zb)
    values["base_velocity"] = float(zbd)
    values["base_accel"] = float(zbdd)
    return values
