"""The colour of a verdict's words, one table for every HTML page (a recording's, the fleet's, the exposure
sheet): EU 2002/44/EC exposure zones, ISO 2631-1 Annex B caution zones and C.2.3 comfort reactions.

The words stay on the page beside the colour (``htmlpage.Verdict``), so the colour is never alone.
"""

from __future__ import annotations

from seated_occupant.comfort.assessment import CautionZone, ComfortReaction, ExposureZone
from seated_occupant.htmlpage import Tone

__all__ = ["verdict_tone"]

_TONES = {
    **{z.value: t for z, t in ((ExposureZone.BELOW_ACTION, Tone.GOOD), (ExposureZone.ABOVE_ACTION, Tone.CAUTION),
                               (ExposureZone.ABOVE_LIMIT, Tone.BAD))},
    **{z.value: t for z, t in ((CautionZone.BELOW, Tone.GOOD), (CautionZone.WITHIN, Tone.CAUTION),
                               (CautionZone.ABOVE, Tone.BAD))},
    # ISO 2631-1 C.2.3 likely reactions: the two mildest good, the middle two caution, the two worst bad.
    **{r.label: Tone.GOOD for r in (ComfortReaction.NOT_UNCOMFORTABLE, ComfortReaction.A_LITTLE_UNCOMFORTABLE)},
    **{r.label: Tone.CAUTION for r in (ComfortReaction.FAIRLY_UNCOMFORTABLE, ComfortReaction.UNCOMFORTABLE)},
    **{r.label: Tone.BAD for r in (ComfortReaction.VERY_UNCOMFORTABLE, ComfortReaction.EXTREMELY_UNCOMFORTABLE)},
}


def verdict_tone(words: str) -> Tone:
    """The tone of an EU 2002/44/EC zone, an ISO 2631-1 Annex B caution zone or a C.2.3 comfort reaction
    (neutral for any other words)."""
    return _TONES.get(words, Tone.NEUTRAL)
