"""Where an ISO 2631-5 dose was taken, in words: one text per sensor location for diagnostics and report.json.

Light (no numpy), so that reading a report needs none.
"""

from __future__ import annotations

__all__ = ["SPINAL_LOCATION_NOTES", "spinal_location_note"]

#: What the dose at each sensor location means, written once for diagnostics and report.json (ISO 2631-5
#: defines the dose at the seat surface).
SPINAL_LOCATION_NOTES = {
    "seat": "seat-surface input, as ISO 2631-5 defines the dose",
    "floor": "seat-floor input: ISO 2631-5 defines the dose at the seat surface; this is the floor's dose, not the "
             "operator's",
}


def spinal_location_note(location: str | None) -> str:
    """The note of :data:`SPINAL_LOCATION_NOTES` for a sensor location (``seat``; anything else, or none
    recorded, is the floor)."""
    return SPINAL_LOCATION_NOTES["seat" if location == "seat" else "floor"]
