"""Modal analysis of the linear occupant (paper Section 2.3, Table 2 and Figure 3).

Undamped modes from ``K v = w^2 M v``; damping from the complex poles of the damped first-order system,
each paired with the undamped mode its shape resembles most (mass-weighted MAC, paired only where the MAC
is at least :data:`PAIRING_MAC`: the occupant's damping is far from proportional, and a damped pole that
mixes several undamped shapes belongs to none of them), plus the classical modal approximation
``zeta = v^T C v / (2 w)`` for comparison. Every oscillatory pole is listed as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.analysis.report import COORDINATE_NAMES, PAPER_TABLE_2_HZ
from seated_occupant.occupant.linear import LinearModel, Modes, linearize, natural_modes

if TYPE_CHECKING:
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["PAIRING_MAC", "ModalAnalysis", "damped_poles", "modal_analysis"]

#: Least mass-weighted MAC at which a damped pole is taken as the damped form of an undamped mode.
PAIRING_MAC = 0.8


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes of one occupant: undamped frequencies (5,) Hz, shapes (5, 5), damping of each mode.

    ``damped_frequencies_hz`` and ``damping_ratios`` come from the complex pole paired with each mode
    (NaN where no pole resembles the mode closely enough: an overdamped mode, or one whose damped form is
    mixed with others); ``modal_damping_ratios`` is the proportional-damping approximation;
    ``poles_hz_zeta`` (k, 2) lists every oscillatory pole as (damped frequency Hz, damping ratio).
    """

    linear: LinearModel
    modes: Modes
    damped_frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    modal_damping_ratios: np.ndarray
    pairing_mac: np.ndarray
    poles_hz_zeta: np.ndarray

    def damping_label(self, mode: int) -> str:
        """How the damping of ``mode`` (0-based) reads: its ratio, overdamped, or mixed."""
        if math.isfinite(self.damping_ratios[mode]):
            return f"zeta {self.damping_ratios[mode]:.2f}"
        if self.frequencies_hz[mode] == 0.0:
            return "rigid-body mode"
        return "overdamped" if self.modal_damping_ratios[mode] >= 1.0 else "mixed with other modes"

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies (5,), Hz."""
        return self.modes.frequencies_hz

    def dominant_coordinates(self) -> list[str]:
        """Name of the coordinate with the largest kinetic-energy share, per mode."""
        share = self.modes.kinetic_energy_share
        return [COORDINATE_NAMES[int(np.argmax(share[:, i]))] for i in range(share.shape[1])]

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready (Hz, unit-free ratios; shapes in m or rad per sqrt(kg))."""
        f = self.frequencies_hz
        return {
            "coordinates": list(COORDINATE_NAMES),
            "natural_frequencies_hz": f.tolist(),
            "paper_table_2_hz": list(PAPER_TABLE_2_HZ),
            "difference_from_paper_percent": [100 * (a - b) / b for a, b in zip(f, PAPER_TABLE_2_HZ, strict=True)],
            "damped_frequencies_hz": _nan_to_none(self.damped_frequencies_hz),
            "damping_ratios": _nan_to_none(self.damping_ratios),
            "modal_damping_ratios": _nan_to_none(self.modal_damping_ratios),
            "pole_pairing_mac": self.pairing_mac.tolist(),
            "pairing_mac_threshold": PAIRING_MAC,
            "damping": [self.damping_label(i) for i in range(f.size)],
            "oscillatory_poles": [{"damped_frequency_hz": float(p[0]), "damping_ratio": float(p[1])}
                                  for p in self.poles_hz_zeta],
            "kinetic_energy_share": self.modes.kinetic_energy_share.tolist(),
            "dominant_coordinate": self.dominant_coordinates(),
            "mode_shapes": self.modes.shapes.tolist(),
            "equilibrium_q": self.linear.q_ref.tolist(),
        }


def _nan_to_none(values: np.ndarray) -> list[float | None]:
    return [None if not math.isfinite(v) else float(v) for v in values]


def damped_poles(linear: LinearModel) -> tuple[np.ndarray, np.ndarray]:
    """Poles (10,) in 1/s of the damped system and their position eigenvectors (5, 10), complex."""
    a, _ = linear.state_space()
    poles, vectors = np.linalg.eig(a)
    return poles, vectors[: linear.mass.shape[0]]


def modal_analysis(model: OccupantModel) -> ModalAnalysis:
    """Undamped modes, damped poles paired to them, and modal damping of ``model`` at its equilibrium."""
    linear = linearize(model)
    modes = natural_modes(linear)
    n = modes.shapes.shape[1]
    omega = 2 * math.pi * modes.frequencies_hz
    modal_c = np.einsum("im,ij,jm->m", modes.shapes, linear.damping, modes.shapes)
    # A rigid-body mode (0 Hz, no backrest) has no damping ratio.
    modal_zeta = np.divide(modal_c, 2 * omega, out=np.full(n, np.nan), where=omega > 0)
    poles, vectors = damped_poles(linear)
    upper = np.flatnonzero(poles.imag > 1e-9 * np.abs(poles))
    m = linear.mass
    # MAC between each oscillatory pole's shape and each undamped shape, mass-weighted.
    mac = np.zeros((upper.size, n))
    for row, k in enumerate(upper):
        psi = vectors[:, k]
        for j in range(n):
            phi = modes.shapes[:, j]
            mac[row, j] = abs(phi @ m @ psi) ** 2 / ((phi @ m @ phi) * np.real(np.conj(psi) @ m @ psi))
    damped_f = np.full(n, np.nan)
    zeta = np.full(n, np.nan)
    paired_mac = np.zeros(n)
    taken: set[int] = set()
    # Greedy pairing, best match first.
    for flat in np.argsort(-mac, axis=None):
        row, j = divmod(int(flat), n)
        if mac[row, j] < PAIRING_MAC:
            break
        if row in taken or math.isfinite(zeta[j]):
            continue
        pole = poles[upper[row]]
        damped_f[j] = abs(pole.imag) / (2 * math.pi)
        zeta[j] = -pole.real / abs(pole)
        paired_mac[j] = mac[row, j]
        taken.add(row)
    # Best MAC of each mode with any oscillatory pole, paired or not (how close a pairing came).
    best = mac.max(axis=0) if upper.size else np.zeros(n)
    table = np.array([[abs(p.imag) / (2 * math.pi), -p.real / abs(p)] for p in poles[upper]]).reshape(-1, 2)
    return ModalAnalysis(linear=linear, modes=modes, damped_frequencies_hz=damped_f, damping_ratios=zeta,
                         modal_damping_ratios=modal_zeta, pairing_mac=np.where(np.isfinite(zeta), paired_mac, best),
                         poles_hz_zeta=table[np.argsort(table[:, 0])])
