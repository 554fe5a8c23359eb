"""The one parameter table drives config/occupant_node.yaml, the tables of docs/ros_interface.md and the shipped
layouts."""

from __future__ import annotations

import json
import re
from pathlib import Path
from xml.etree import ElementTree

import pytest
import yaml

from seated_occupant.errors import ParameterError
from seated_occupant.live import parameters, topics
from seated_occupant.live.parameters import PARAMETER_TABLE, LiveSettings

REPO = Path(__file__).resolve().parents[2]


def test_params_file_has_every_parameter_at_its_default() -> None:
    data = yaml.safe_load((REPO / "config" / "occupant_node.yaml").read_text())
    values = data["/**"]["ros__parameters"]
    assert list(values) == [s.name for s in PARAMETER_TABLE]
    for spec in PARAMETER_TABLE:
        assert values[spec.name] == spec.default and type(values[spec.name]) is type(spec.default), spec.name


def test_docs_tables_equal_the_tables() -> None:
    reference = (REPO / "docs" / "ros_interface.md").read_text(encoding="utf-8")
    assert parameters.markdown_table() in reference
    assert topics.markdown_table() in reference


def test_layouts_plot_only_published_topics() -> None:
    published = {"/" + t.name.lstrip("/") for t in topics.output_topics("seat_floor")}
    fox = json.loads((REPO / "config" / "occupant_node.foxglove.json").read_text())
    paths = [p["value"] for c in fox["configById"].values() for p in c.get("paths", [])]
    paths += [c["topicPath"] for c in fox["configById"].values() if "topicPath" in c]
    paths += [t for c in fox["configById"].values() for t in c.get("topics", {})]
    assert paths and all(re.match(r"(/[a-z_/]+)", p)[1].split(".")[0] in published for p in paths)  # type: ignore[index]
    tree = ElementTree.parse(REPO / "config" / "occupant_node.plotjuggler.xml")
    curves = [c.get("name", "") for c in tree.iter("curve")]
    selected = [t.get("name") for t in tree.iter("topic")]
    assert curves and set(selected) <= published
    assert all(any(c.startswith(t + "/") for t in selected) for c in curves)


@pytest.mark.parametrize(("name", "value", "match"), [
    ("metrics_period_s", 0.0, "out of range"), ("publish_every_n_samples", 1.5, "not an integer"),
    ("input_kind", "g", "not allowed"), ("max_gap_s", "0.1", "not a number"), ("frame_id", " ", "empty"),
    ("sth_band_low_hz", 30.0, "not below")])
def test_bad_settings_are_refused_naming_them(name: str, value: object, match: str) -> None:
    with pytest.raises(ParameterError, match=f"{name}.*{match}"):
        LiveSettings.from_mapping({name: value})


def _bad_values(spec: parameters.ParameterSpec) -> list[object]:
    if spec.type is parameters.ParameterType.STRING:
        return [3, True] + (["not_a_choice"] if spec.choices else [])
    values: list[object] = [True, "1", float("nan")]
    values += [spec.low - 1] if spec.low is not None else []
    values += [spec.high + 1] if spec.high is not None else []
    return values + ([1.5] if spec.type is parameters.ParameterType.INTEGER else [])


@pytest.mark.parametrize("spec", PARAMETER_TABLE, ids=[s.name for s in PARAMETER_TABLE])
def test_every_setting_is_checked_in_the_package_style(spec: parameters.ParameterSpec) -> None:
    # The one argument-check style (seated_occupant._checks): "what: value, expected ...", one short line.
    for value in _bad_values(spec):
        with pytest.raises(ParameterError) as caught:
            spec.check(value)
        message = str(caught.value)
        assert re.match(rf"^parameter '{spec.name}': .+, expected .+$", message) and "\n" not in message, message
        assert len(message) < 200 and ("(a bool)" in message) == isinstance(value, bool), message
    assert spec.check(spec.default) == spec.default


def test_unknown_parameter_is_refused() -> None:
    with pytest.raises(ParameterError, match="'metric_period_s'"):
        LiveSettings.from_mapping({"metric_period_s": 1.0})


@pytest.mark.parametrize(("values", "named"), [
    ({"sth_window_s": 10, "sth_resolution_hz": 0.05}, "sth_window_s.*8 Welch segments.*90 s"),
    ({"sth_window_s": 10.0}, "sth_window_s.*shorter"),  # 4 s segments at the default 0.25 Hz
    ({"sth_band_low_hz": 10.1, "sth_band_high_hz": 10.2}, "sth_band_low_hz.*holds no STH bin"),
    ({"sth_coherence_threshold": 1.0}, "sth_coherence_threshold.*never"),
    ({"metrics_rate_hz": 30.0}, "metrics_rate_hz.*below 50 Hz"),
    ({"metrics_rate_hz": 100.0, "sth_band_high_hz": 60.0}, "sth_band_high_hz.*Nyquist frequency 50 Hz"),
    ({"metrics_rate_hz": 333.3, "sth_window_s": 18.0}, "sth_window_s.*18.0.*shorter"),  # odd segments: 18.01 s
])
def test_settings_that_can_never_work_together_are_refused_naming_them(values: dict[str, object],
                                                                       named: str) -> None:
    with pytest.raises(ParameterError, match=named):
        LiveSettings.from_mapping(values)
    with pytest.raises(ParameterError, match=named.split(".*", maxsplit=1)[0]):  # also as a run-time change would be
        LiveSettings().replace(**values)


def test_combinations_that_work_at_their_limits_are_taken() -> None:
    assert LiveSettings(sth_window_s=18.0).sth_window_s == 18.0  # exactly 8 segments of 4 s at 50 %
    assert LiveSettings(sth_window_s=10.0, sth_resolution_hz=0.45, metrics_rate_hz=1000.0).sth_window_s == 10.0
    # No STH without the occupant model: its settings do not matter on the seat surface.
    assert LiveSettings(sensor_location="seat_surface", sth_window_s=10.0).sth_window_s == 10.0


def test_an_integer_is_taken_where_a_double_is_declared() -> None:
    settings = LiveSettings.from_mapping({"sth_window_s": 30, "metrics_period_s": 1})
    assert settings.sth_window_s == 30.0 and type(settings.sth_window_s) is float
    assert type(settings.metrics_period_s) is float


def test_a_seat_sensor_beside_a_main_sensor_on_the_seat_surface_is_refused_in_one_line_naming_both() -> None:
    with pytest.raises(ParameterError) as caught:
        LiveSettings.from_mapping({"sensor_location": "seat_surface", "seat_input_type": "imu"})
    message = str(caught.value)
    assert "seat_input_type" in message and "sensor_location" in message and "\n" not in message
    # Other extra sensors beside a seat-surface main sensor are fine.
    assert LiveSettings(sensor_location="seat_surface", head_input_type="imu").extra_sensors[0].value == "head"


def test_extra_sensors_are_the_configured_ones_with_their_own_mounting() -> None:
    from seated_occupant.live.measured_block import Sensor

    assert LiveSettings().extra_sensors == ()
    settings = LiveSettings(feet_input_type="accel_stamped", seat_input_type="imu", seat_mounting_pitch=0.2,
                            seat_input_kind="acceleration")
    assert settings.extra_sensors == (Sensor.SEAT, Sensor.FEET)
    assert settings.sensor_input(Sensor.SEAT) == ("imu", "acceleration", 0.0, 0.2, 0.0)
    assert settings.sensor_input(Sensor.FLOOR) == ("imu", "specific_force", 0.0, 0.0, 0.0)
    assert [s.name for s in PARAMETER_TABLE][-1] == "sensor_timeout_s"
