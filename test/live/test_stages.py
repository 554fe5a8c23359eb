"""The stage table: documented as it is, every snapshot it produces has its messages in the emission step,
and the emission step is the only live module that chooses topics."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from seated_occupant.live import emission, stages
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.snapshots import OccupantRows, OccupantSample

REPO = Path(__file__).resolve().parents[2]
LIVE = REPO / "seated_occupant" / "live"


def test_docs_stage_table_equals_the_table() -> None:
    # Regenerate with: python -c "from seated_occupant.live.stages import markdown_table as t; print(t())"
    assert stages.markdown_table() in (REPO / "docs" / "architecture.md").read_text(encoding="utf-8")


def test_the_measured_stage_table_in_the_docs_is_the_code_s() -> None:
    from seated_occupant.live import measured_stages

    # Regenerate with: python -c "from seated_occupant.live.measured_stages import markdown_table as t; print(t())"
    assert measured_stages.markdown_table() in (REPO / "docs" / "architecture.md").read_text(encoding="utf-8")


def test_every_scheduled_stage_has_a_schedule_and_its_snapshots_have_messages() -> None:
    emitter = emission.Emitter(LiveSettings())
    for spec in stages.STAGES:
        assert spec.schedule in stages.Schedule and set(spec.requires) <= set(stages.Requires), spec.name
        if spec.build is None:  # the per-sample occupant stage, emitted by occupant_sample / occupant_blocks
            assert set(spec.produces) == {OccupantSample, OccupantRows}
            continue
        for kind in spec.produces:  # a snapshot type the emission step does not know raises TypeError
            assert kind.__name__ in ast.unparse(ast.parse(Path(emission.__file__).read_text())), kind
    with pytest.raises(TypeError, match="not a scheduled snapshot"):
        emitter.emit(object(), [], [])  # type: ignore[arg-type]


def test_only_the_emission_step_chooses_topics() -> None:
    # outputs.py only names the TopicSpec type an Emission carries.
    # the emission step: its modules
    allowed = {"emission.py", "measured_emission.py", "model_check_emission.py", "topics.py", "outputs.py"}
    for path in sorted(LIVE.glob("*.py")):
        if path.name in allowed:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            names += [f"{getattr(node, 'module', '')}.{a.name}" for a in getattr(node, "names", [])]
            assert not any(n.endswith("live.topics") or n == "seated_occupant.live.topics" for n in names), path.name
