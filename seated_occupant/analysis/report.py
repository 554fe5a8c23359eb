"""The model report: static equilibrium, natural frequencies and mode shapes, STH curve."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from seated_occupant.occupant.linear import (
    LinearModel,
    Modes,
    Output,
    frequency_response,
    linearize,
    natural_modes,
    response_peak,
)
from seated_occupant.occupant.model import OccupantModel, build_model
from seated_occupant.occupant.parameters import Backrest

__all__ = ["COORDINATE_NAMES", "PAPER_TABLE_2_HZ", "ModelReport", "make_report"]

COORDINATE_NAMES = ("hip fore-aft", "hip vertical", "lower-body angle", "trunk angle", "head angle")
#: Bae & Kang 2018, Table 2 (proposed model), Hz.
PAPER_TABLE_2_HZ = (4.20, 7.50, 9.99, 19.70, 21.35)
#: Frequencies of the STH curve, Hz.
STH_FREQUENCIES_HZ = np.round(np.arange(0.25, 20.0001, 0.05), 6)


@dataclass(frozen=True)
class ModelReport:
    """Everything the model report shows; ``sth`` maps a backrest option to the complex STH curve."""

    model: OccupantModel
    linear: LinearModel
    modes: Modes
    frequencies_hz: np.ndarray
    sth: dict[Backrest, np.ndarray]
    peaks: dict[Backrest, tuple[float, float]]

    def sth_peak(self, backrest: Backrest) -> tuple[float, float]:
        """(frequency Hz, gain) of the STH maximum for ``backrest`` (refined, not the plot grid's)."""
        return self.peaks[backrest]

    def text(self) -> str:
        """Report for people (SI units, mm and deg where easier to read)."""
        p = self.model.params
        lines = [f"seated_occupant model report: occupant {p.name!r}",
                 f"  contact model {p.contact_model.value}, backrest {p.backrest.value}, "
                 f"free lengths {p.seat_preload.value}", "", "Static equilibrium"]
        lines += ["  " + line for line in self.model.equilibrium.report().splitlines()]
        lines += ["", "Natural frequencies (undamped linear model at the equilibrium)",
                  "  mode   model Hz   paper Table 2 Hz   difference   dominant coordinate (kinetic-energy share)"]
        share = self.modes.kinetic_energy_share
        for i, f in enumerate(self.modes.frequencies_hz):
            j = int(np.argmax(share[:, i]))
            paper = PAPER_TABLE_2_HZ[i]
            lines.append(f"  {i + 1:>4}   {f:8.3f}   {paper:16.2f}   {100 * (f - paper) / paper:+9.2f} %   "
                         f"{COORDINATE_NAMES[j]} ({share[j, i]:.2f})")
        if np.any(self.modes.frequencies_hz == 0.0):
            lines.append("  note: a 0 Hz mode is a rigid-body mode: without backrest elements nothing holds the hip "
                         "fore-aft (the seat-pan elements act vertically)")
        if not np.all(self.model.equilibrium.seat_contact):
            lines.append("  note: a seat-pan element is out of contact at rest, so these are not the paper's modes "
                         "(its Table 2 assumes both in contact)")
        lines += ["", "Mass-normalised mode shapes (columns; m or rad per sqrt(kg))",
                  "  coordinate        " + "".join(f"   mode {i + 1:<3}" for i in range(5))]
        for j, name in enumerate(COORDINATE_NAMES):
            lines.append(f"  {name:<18}" + "".join(f"{self.modes.shapes[j, i]:+11.4f}" for i in range(5)))
        lines += ["", "Seat-to-head vertical transmissibility |head CoM z / floor z| (linear model)"]
        header = "  Hz      " + "".join(f"{b.value:>10}" for b in self.sth)
        lines.append(header)
        for f in (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0, 20.0):
            i = int(np.argmin(np.abs(self.frequencies_hz - f)))
            lines.append(f"  {f:5.1f}   " + "".join(f"{abs(self.sth[b][i]):10.4f}" for b in self.sth))
        for b in self.sth:
            f, g = self.sth_peak(b)
            lines.append(f"  peak with {b.value} backrest: {g:.3f} at {f:.3f} Hz")
        return "\n".join(lines)

    def reference_dict(self, reference: str) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """The reference STH ``reference`` (``iso5982``) on the report's frequencies, and how far the
        occupant's STH is from it per band, for each backrest option."""
        from seated_occupant.analysis.iso5982 import reference_document

        return reference_document(reference, self.frequencies_hz,
                                  {f"{b.value} backrest": curve for b, curve in self.sth.items()})

    def reference_text(self, reference: str) -> str:
        """Lines for the text report: the reference STH beside the occupant's, per band."""
        document = self.reference_dict(reference)
        lines = [f"Against the {document['label']}: |STH| relative difference per band, largest (r.m.s.)"]
        for label, bands in document["errors_per_band"].items():
            lines.append(f"  {label:<16}" + "".join(
                f"   {band} {100 * e['largest_relative_error']:+.0f} % ({100 * e['rms_relative_error']:.0f} %)"
                for band, e in bands.items()))
        return "\n".join(lines)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready content (SI units)."""
        return {
            "occupant": self.model.params.to_mapping(),
            "equilibrium": self.model.equilibrium.as_dict(),
            "natural_frequencies_hz": self.modes.frequencies_hz.tolist(),
            "paper_table_2_hz": list(PAPER_TABLE_2_HZ),
            "mode_shapes": self.modes.shapes.tolist(),
            "kinetic_energy_share": self.modes.kinetic_energy_share.tolist(),
            "coordinates": list(COORDINATE_NAMES),
            "sth": {b.value: {"frequencies_hz": self.frequencies_hz.tolist(),
                              "gain": np.abs(self.sth[b]).tolist(),
                              "phase_deg": np.degrees(np.angle(self.sth[b])).tolist(),
                              "peak_hz": self.sth_peak(b)[0], "peak_gain": self.sth_peak(b)[1]}
                    for b in self.sth},
        }


def make_report(model: OccupantModel) -> ModelReport:
    """Compute the report of ``model``; the STH is shown for both backrest options."""
    linear = linearize(model)
    modes = natural_modes(linear)
    f = STH_FREQUENCIES_HZ
    sth = {}
    peaks = {}
    for backrest in Backrest:
        same = model.params.backrest is backrest
        variant_linear = linear if same else linearize(build_model(model.params.replace(backrest=backrest)))
        sth[backrest] = frequency_response(variant_linear, f, Output.HEAD_VERTICAL)
        peaks[backrest] = response_peak(variant_linear, Output.HEAD_VERTICAL)
    return ModelReport(model=model, linear=linear, modes=modes, frequencies_hz=f, sth=sth, peaks=peaks)


def segment_points(q: np.ndarray, lengths: tuple[float, float, float]) -> np.ndarray:
    """Stick-figure points (4, 2): knee end, hip, neck, head top, for plotting a configuration (m)."""
    lth, ltr, lh = lengths
    hip = np.array([q[0], q[1]])
    knee = hip + lth * np.array([math.cos(q[2]), math.sin(q[2])])
    neck = hip + ltr * np.array([math.cos(q[3]), math.sin(q[3])])
    top = neck + lh * np.array([math.cos(q[4]), math.sin(q[4])])
    return np.array([knee, hip, neck, top])
