"""``process``'s report.html, opened in headless Chromium (test/htmlpage/harness.py: network blocked):
written by a real run of the command on two make_bag recordings (70 s of road with both STH estimates, 12 s
of sine with neither), it opens without a console error or a request, every plot drew its points and
inked its plot area, every number carries the report.json path of the value it shows, every numeric value
of report.json is on the page, and the verdicts say in words what their colour says.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

# ISO 2631-1 C.2.3 and EU 2002/44/EC words and the colour they take on the page (docs/reports.md).
TONE_OF_WORDS = {"uncomfortable": "caution", "very uncomfortable": "bad", "at or above the exposure limit value": "bad",
                 "above the caution zone (health risks likely)": "bad"}


@pytest.fixture(scope="module")
def out(processed: dict[str, Any], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``process road_floor sine_short --out OUT --namespace car1``, as a user types it."""
    from seated_occupant.cli import process

    folder = tmp_path_factory.mktemp("report_page") / "out"
    bags = [str(processed[name].bag) for name in ("road_floor", "sine_short")]
    assert process.main([*bags, "--out", str(folder), "--namespace", "car1"]) == 0
    return folder


def _numeric_leaves(node: Any, key: str = "") -> set[str]:
    if isinstance(node, dict):
        return {leaf for k, v in node.items() for leaf in _numeric_leaves(v, f"{key}.{k}" if key else k)}
    if isinstance(node, list):
        return {leaf for i, v in enumerate(node) for leaf in _numeric_leaves(v, f"{key}.{i}")}
    return {key} if isinstance(node, (int, float)) and not isinstance(node, bool) else set()


def _opened(open_page: Any, folder: Path) -> tuple[Any, dict[str, Any]]:
    opened = open_page(folder / "report.html")
    return opened, json.loads((folder / "report.json").read_text())


def test_road_report_draws_every_curve_and_shows_report_json(open_page: Any, out: Path) -> None:
    opened, document = _opened(open_page, out / "road_floor")
    assert opened.problems() == []
    assert opened.wait_for_plots() == 6
    settings = document["provenance"]["settings"]
    band = round(settings["sth_band_high_hz"] / settings["sth_resolution_hz"])  # bins in (0, band high]
    # bins in (0, min(Nyquist, 100 Hz)]: the weighted spectra end at Wk's band limit
    spectrum = round(min(document["grid_rate_hz"] / 2, 100.0) / settings["sth_resolution_hz"])
    running = document["messages_written"]["/car1/comfort/floor/running_rms"]
    bins = 2000  # 14 000 samples in 2000 envelope bins: every bin holds some
    assert list(opened.plot_points().values()) == [[bins, bins]] * 3 + [[running] * 3, [band] * 3, [spectrum] * 2]
    for spec in opened.plot_specs():
        inked, area = opened.series_pixels(spec["id"], spec["series"][0]["colour"])
        assert inked > 0.002 * area and inked > 300, (spec["title"], inked, area)
    assert opened.key_mismatches(document) == []
    assert opened.unkeyed_numbers() == []
    shown = {key for key, _ in opened.keyed_values()}
    assert sorted(_numeric_leaves(document) - shown) == []
    assert opened.link_problems() == []
    assert sorted(p.name for p in opened.links() if p.suffix == ".png") == sorted(
        Path(p).name for p in document["plots"])


def test_verdicts_say_in_words_what_their_colour_says(open_page: Any, out: Path) -> None:
    opened, document = _opened(open_page, out / "road_floor")
    verdicts = opened.page.evaluate(
        "() => [...document.querySelectorAll('.verdict[data-key]')].map(e => [e.dataset.key, e.className,"
        " e.innerText, getComputedStyle(e).backgroundColor])")
    floor = document["locations"]["floor"]
    want = {"locations.floor.comfort.reactions.0": floor["comfort"]["reactions"][0],
            "locations.floor.comfort.reactions.1": floor["comfort"]["reactions"][1],
            "locations.floor.health.a8_eu_2002_44": floor["health"]["a8_eu_2002_44"],
            "locations.floor.health.vdv_eu_2002_44": floor["health"]["vdv_eu_2002_44"],
            "locations.floor.health.iso_caution_zone_rms.zone": floor["health"]["iso_caution_zone_rms"]["zone"],
            "locations.floor.health.iso_caution_zone_vdv.zone": floor["health"]["iso_caution_zone_vdv"]["zone"]}
    assert {key for key, *_ in verdicts} == set(want)
    colours = {}
    for key, classes, text, background in verdicts:
        assert want[key] in text, (key, text)
        assert f"v-{TONE_OF_WORDS[want[key]]}" in classes.split(), (key, classes)
        assert background not in ("rgba(0, 0, 0, 0)", "rgb(255, 255, 255)"), (key, background)
        colours.setdefault(TONE_OF_WORDS[want[key]], set()).add(background)
    assert len(colours["bad"]) == 1 and colours["bad"] != colours["caution"]


def test_short_report_says_why_it_has_no_transmissibility(open_page: Any, out: Path) -> None:
    opened, document = _opened(open_page, out / "sine_short")
    assert opened.problems() == []
    assert opened.wait_for_plots() == 4  # three envelopes and the running r.m.s.
    assert opened.key_mismatches(document) == [] and opened.unkeyed_numbers() == []
    assert "sth_whole_record_missing" in {key for key, _ in opened.keyed_values()}
    assert sorted(_numeric_leaves(document) - {key for key, _ in opened.keyed_values()}) == []


def test_no_plots_writes_report_json_without_the_page(processed: dict[str, Any], tmp_path: Path) -> None:
    from seated_occupant.cli import process

    assert process.main([str(processed["sine_short"].bag), "--out", str(tmp_path), "--no-plots"]) == 0
    assert sorted(p.name for p in (tmp_path / "sine_short").iterdir()) == [".seated_occupant_output", "outputs",
                                                                           "report.json"]
