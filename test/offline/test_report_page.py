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


T0 = 1_767_225_600_000_000_000  # ns
RATE_HZ = 200
STEP_NS = 1_000_000_000 // RATE_HZ


def _interrupted_bag(folder: Path) -> tuple[Path, list[dict[str, Any]]]:
    """30 s of a 3 Hz sine at 200 Hz with a gap of 50 ms (bridged), a gap of 2 s (a restart) and another gap of
    80 ms (bridged); the gaps and restarts the input accounting must list, timed from the bag start. (No jump
    back in time: the output bag of ``process`` refuses stamps that go back.)"""
    import numpy as np

    from seated_occupant.io.bag_writer import BagWriter, TopicSpec

    n = 30 * RATE_HZ
    stamps = T0 + np.arange(n, dtype=np.int64) * STEP_NS
    keep = np.ones(n, dtype=bool)
    keep[1600:1609] = False  # 9 samples missing: 50 ms between two samples, within max_gap_s (0.1 s)
    keep[4400:4415] = False  # 15 missing: 80 ms
    stamps[3000:] += 2_000_000_000  # 2 s more: beyond max_gap_s, the stream restarts there
    z = 9.80665 + np.sin(2 * np.pi * 3.0 * np.arange(n) / RATE_HZ)
    stamps, z = stamps[keep], z[keep]
    log_times = T0 + np.arange(stamps.size, dtype=np.int64) * STEP_NS  # the bag's own (receive) order
    bag = folder / "interrupted"
    with BagWriter(bag) as writer:
        writer.add_topic(TopicSpec("/imu", "sensor_msgs/msg/Imu"))
        writer.write_columns("/imu", log_times, {"header.stamp": stamps, "linear_acceleration.z": z,
                                                 "orientation.w": 1.0}, strings={"header.frame_id": "imu"})
    after = [1600, 3000 - 9, 4400 - 9]  # the sample after each, in the kept arrays
    kinds = ["gap_bridged", "gap_restart", "gap_bridged"]
    want = [{"kind": kind, "stamp_ns": int(stamps[k]), "t_s": (int(stamps[k]) - T0) * 1e-9,
             "length_s": (int(stamps[k]) - int(stamps[k - 1])) * 1e-9} for kind, k in zip(kinds, after, strict=True)]
    return bag, want


def test_gaps_and_restarts_are_marked_on_the_time_axis_and_listed(open_page: Any, tmp_path: Path) -> None:
    from seated_occupant.cli import process

    bag, want = _interrupted_bag(tmp_path)
    assert process.main([str(bag), "--out", str(tmp_path / "out")]) == 0
    opened, document = _opened(open_page, tmp_path / "out" / "interrupted")
    block = document["accounting"]["interruptions"]
    assert (block["total"], block["listed_max"]) == (3, 1000)
    assert [i["kind"] for i in block["listed"]] == [w["kind"] for w in want]
    for got, expected in zip(block["listed"], want, strict=True):
        assert got["stamp_ns"] == expected["stamp_ns"]
        assert got["t_s"] == pytest.approx(expected["t_s"], abs=1e-9)
        assert got["length_s"] == pytest.approx(expected["length_s"], abs=1e-9)
    assert [w["length_s"] for w in want] == pytest.approx([0.05, 2.005, 0.08])
    assert opened.problems() == []
    # The listed ones are in the accounting's table, with their keys, like every number of report.json.
    assert opened.key_mismatches(document) == [] and opened.unkeyed_numbers() == []
    assert sorted(_numeric_leaves(document) - {key for key, _ in opened.keyed_values()}) == []
    # Every time history marks them, each from its start to the sample after it, one legend entry per kind.
    times = [s for s in opened.plot_specs() if s["group"] == "time"]
    assert len(times) == 4
    bridged, restart = [want[0], want[2]], [want[1]]
    for spec in times:
        spans = {s["label"]: s for s in spec["spans"]}
        assert list(spans) == ["gap bridged", "restart after a gap"]
        for span, expected in zip(spans.values(), (bridged, restart), strict=True):
            assert span["to"] == pytest.approx([e["t_s"] for e in expected], abs=1e-9)
            assert span["from"] == pytest.approx([e["t_s"] - e["length_s"] for e in expected], abs=1e-9)
    legend = opened.page.locator(".span-legend").first.inner_text()
    assert "gap bridged (2)" in legend and "restart after a gap (1)" in legend
    first = times[0]["id"]
    drawn, _ = opened.series_pixels(first, "#d62728", tolerance=30)  # the restart's line, in its colour
    assert drawn > 100
    # Hovering over the 2 s gap names it.
    middle = want[1]["t_s"] - 1.0
    x = opened.page.evaluate(f"() => reportPlots['{first}'].valToPos({middle}, 'x')")
    box = opened.page.locator(f"#{first} .u-over").bounding_box()
    opened.page.mouse.move(box["x"] + x, box["y"] + box["height"] / 2)
    hover = opened.page.locator(f"#{first}").locator("xpath=..").locator(".span-hover")
    assert hover.inner_text() == f"restart after a gap of 2.01 s, ending at {want[1]['t_s']:.4f} s"  # 6 digits
