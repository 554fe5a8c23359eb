"""The occupant an analysis runs on, and where its numbers came from.

Every analysis output carries a provenance block: package version, the occupant file and its SHA-256,
the occupant's name and options (backrest, contact law, free lengths) and the options of the run, so a
figure or JSON found later can be traced to what made it.
"""

from __future__ import annotations

import platform
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import TYPE_CHECKING, Any

from seated_occupant.io.digest import file_sha256
from seated_occupant.io.occupant_file import load_occupant
from seated_occupant.occupant.parameters import Backrest, OccupantParameters
from seated_occupant.occupant.shipped import resolve_occupant_file

if TYPE_CHECKING:
    from pathlib import Path

__all__ = ["AnalysisOccupant", "json_ready", "load_analysis_occupant", "provenance"]


@dataclass(frozen=True)
class AnalysisOccupant:
    """Parameters of the occupant under analysis and the file they came from (SHA-256 of its bytes)."""

    params: OccupantParameters
    source: str
    sha256: str | None
    overrides: dict[str, str] = field(default_factory=dict)

    def describe(self) -> str:
        """One line for the top of every output."""
        p = self.params
        changed = f" ({', '.join(self.overrides)} set by option)" if self.overrides else ""
        return (f"occupant {p.name!r} from {self.source}: backrest {p.backrest.value}, contact "
                f"{p.contact_model.value}, free lengths {p.seat_preload.value}{changed}")

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: file, hash, overrides and the full parameter mapping (SI units)."""
        return {"file": self.source, "sha256": self.sha256, "overrides": dict(self.overrides),
                "parameters": self.params.to_mapping()}


def load_analysis_occupant(occupant: str | Path | None = None, *, backrest: Backrest | str | None = None,
                           **overrides: Any) -> AnalysisOccupant:  # Any: occupant parameter overrides of mixed types
    """Load the occupant for an analysis: a file or a shipped occupant's name (``iso5982_mean``).

    Default: the shipped occupant file with a fixed backrest, the paper's model as in its figures. With
    ``occupant`` its own options apply unless ``backrest`` (or another option in ``overrides``, e.g.
    ``seat_preload``, ``contact_model``) is given.
    """
    file = resolve_occupant_file(occupant)
    params = load_occupant(file)
    changes: dict[str, Any] = {}
    if backrest is not None:
        changes["backrest"] = Backrest(backrest)
    elif not occupant:
        changes["backrest"] = Backrest.FIXED
    changes.update({k: v for k, v in overrides.items() if v is not None})
    if changes:
        params = params.replace(**changes)
    digest = file_sha256(file)
    shown = {k: getattr(v, "value", v) for k, v in changes.items()}
    return AnalysisOccupant(params=params, source=str(file), sha256=digest, overrides=shown)


# Any: JSON/YAML-ready values of mixed types
def provenance(command: str, occupant: AnalysisOccupant | None, options: dict[str, Any]) -> dict[str, Any]:
    """Provenance block of one run: package version, command, occupant file and hash, options, time."""
    from seated_occupant import __version__

    return {
        "package": "seated_occupant",
        "version": __version__,
        "command": command,
        "occupant": None if occupant is None else occupant.as_dict(),
        "options": options,
        "python": platform.python_version(),
        "created_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }


def json_ready(value: Any) -> Any:  # Any: any value to make JSON-ready
    """``value`` with numpy arrays and scalars as plain lists and numbers, NaN and infinities as None."""
    import math

    import numpy as np

    if isinstance(value, dict):
        return {str(getattr(k, "value", k)): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        number = float(value)
        return number if math.isfinite(number) else None
    if hasattr(value, "value") and isinstance(value.value, str):
        return value.value
    return value
