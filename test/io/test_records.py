"""CSV acceleration records: column detection, units, stamps, and errors naming file, line and column."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from seated_occupant.comfort.assessment import Axis
from seated_occupant.errors import ParameterError, RecordFormatError
from seated_occupant.io.records import (
    STANDARD_GRAVITY,
    AccelerationUnit,
    TimeUnit,
    read_acceleration_csv,
    remove_offsets,
)


def _write(tmp_path: Path, text: str, name: str = "ride.csv") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _uniform(n: int = 50, fs: float = 100.0) -> str:
    rows = [f"{i / fs:.6f},{0.1 * i:.3f},{-0.2 * i:.3f},{9.81 + 0.01 * i:.4f}" for i in range(n)]
    return "time,acc_x,acc_y,acc_z\n" + "\n".join(rows) + "\n"


def test_reads_time_and_three_axes(tmp_path: Path) -> None:
    record = read_acceleration_csv(_write(tmp_path, _uniform()))
    assert record.sample_rate_hz == pytest.approx(100.0)
    assert record.columns == {Axis.X: "acc_x", Axis.Y: "acc_y", Axis.Z: "acc_z"}
    assert record.time_column == "time" and record.n_samples == 50 and not record.resampled
    np.testing.assert_allclose(record.axes[Axis.Y], -0.2 * np.arange(50))
    assert record.duration_s == pytest.approx(0.5)


def test_unit_g_and_fixed_rate_without_time_column(tmp_path: Path) -> None:
    path = _write(tmp_path, "# logged in g\nz\n1.0\n1.5\n0.5\n")
    record = read_acceleration_csv(path, sample_rate_hz=200.0, unit="g")
    assert record.unit is AccelerationUnit.G and record.time_column is None
    np.testing.assert_allclose(record.axes[Axis.Z], np.array([1.0, 1.5, 0.5]) * 9.80665)
    assert STANDARD_GRAVITY == 9.80665


@pytest.mark.parametrize(("header", "time_name", "axes"), [
    ("t,x,y,z", "t", {Axis.X: "x", Axis.Y: "y", Axis.Z: "z"}),
    ("Time [s];Seat_Z (m/s^2)", "Time [s]", {Axis.Z: "Seat_Z (m/s^2)"}),
    ("timestamp\tax\taz\tgyro_x\tlabel", "timestamp", {Axis.X: "ax", Axis.Z: "az"}),
    ("stamp  linear_acceleration.x  linear_acceleration.z", "stamp",
     {Axis.X: "linear_acceleration.x", Axis.Z: "linear_acceleration.z"}),
])
def test_column_detection_and_delimiters(tmp_path: Path, header: str, time_name: str, axes: dict[Axis, str]) -> None:
    delimiter = ";" if ";" in header else "\t" if "\t" in header else "  " if "  " in header else ","
    names = header.split(delimiter)
    rows = [delimiter.join("seat" if n == "label" else f"{0.01 * i if k == 0 else i + k}" for k, n in enumerate(names))
            for i in range(5)]
    record = read_acceleration_csv(_write(tmp_path, header + "\n" + "\n".join(rows) + "\n"))
    assert record.time_column == time_name and record.columns == axes
    assert record.sample_rate_hz == pytest.approx(100.0)


def test_explicit_mapping(tmp_path: Path) -> None:
    path = _write(tmp_path, "sec,front,side,up\n0,1,2,3\n0.01,1,2,3\n0.02,1,2,3\n")
    record = read_acceleration_csv(path, axis_columns={Axis.X: "front", Axis.Z: "up"})
    assert record.columns == {Axis.X: "front", Axis.Z: "up"}
    np.testing.assert_array_equal(record.axes[Axis.Z], [3, 3, 3])


def _error(path: Path, **kwargs: object) -> str:
    with pytest.raises(RecordFormatError) as caught:
        read_acceleration_csv(path, **kwargs)  # type: ignore[arg-type]
    return str(caught.value)


def test_non_numeric_cell_names_file_line_and_column(tmp_path: Path) -> None:
    text = "# header comment\ntime,acc_x,acc_z\n0.00,1,2\n\n# a note\n0.01,1,oops\n0.02,1,2\n"
    message = _error(_write(tmp_path, text))
    assert message.startswith(f"{tmp_path / 'ride.csv'}:6:") and "'acc_z'" in message and "'oops'" in message


@pytest.mark.parametrize(("cell", "what"), [("nan", "finite"), ("inf", "finite"), ("", "not a number")])
def test_non_finite_or_empty_cell(tmp_path: Path, cell: str, what: str) -> None:
    message = _error(_write(tmp_path, f"t,z\n0,1\n0.01,{cell}\n0.02,1\n"))
    assert ":3:" in message and "'z'" in message and what in message


def test_wrong_field_count(tmp_path: Path) -> None:
    message = _error(_write(tmp_path, "t,x,z\n0,1,2\n0.01,1\n0.02,1,2\n"))
    assert "ride.csv:3:" in message and "2 fields" in message


def test_missing_and_unrecognised_columns(tmp_path: Path) -> None:
    path = _write(tmp_path, "time,foo\n0,1\n0.01,2\n")
    assert "no axis column" in _error(path) and ":1:" in _error(path)
    missing = _error(path, axis_columns={Axis.Z: "az"})
    assert "no column 'az'" in missing and "axis z" in missing
    no_time = _error(_write(tmp_path, "x,z\n1,2\n1,2\n", "notime.csv"))
    assert "no time column" in no_time and "give the sample rate" in no_time and "--" not in no_time
    ambiguous = _error(_write(tmp_path, "t,seat_z,floor_z\n0,1,2\n0.01,1,2\n", "two.csv"))
    assert "ambiguous" in ambiguous


@pytest.mark.parametrize(("text", "what"), [("", "no header"), ("# only a comment\n", "no header"),
                                            ("t,z\n", "0 data rows"), ("0,1\n0.01,2\n", "not a header")])
def test_empty_or_headerless(tmp_path: Path, text: str, what: str) -> None:
    assert what in _error(_write(tmp_path, text))


def test_stamps_must_increase(tmp_path: Path) -> None:
    message = _error(_write(tmp_path, "t,z\n0,1\n0.01,1\n# gap comment\n0.01,1\n0.03,1\n"))
    assert "ride.csv:5:" in message and "strictly increasing" in message and "'t'" in message


def test_irregular_stamps_are_resampled_linearly(tmp_path: Path) -> None:
    rng = np.random.default_rng(4)
    stamps = np.round(np.cumsum(0.01 * (1 + 0.2 * rng.uniform(-1, 1, size=400))), 6)
    rows = "\n".join(f"{t:.6f},{3.0 * t - 1.0:.9f}" for t in stamps)
    record = read_acceleration_csv(_write(tmp_path, "t,z\n" + rows + "\n"))
    median = np.median(np.diff(stamps))
    assert record.resampled and record.stamp_spread > 0.01
    assert record.sample_rate_hz == pytest.approx(1 / median)
    grid = stamps[0] + np.arange(record.n_samples) / record.sample_rate_hz
    np.testing.assert_allclose(record.axes[Axis.Z], 3.0 * grid - 1.0, atol=1e-8)  # linear data: exact


def test_small_jitter_is_not_resampled(tmp_path: Path) -> None:
    stamps = np.arange(100) * 0.01 + np.tile([0.0, 2e-5], 50)
    record = read_acceleration_csv(_write(tmp_path, "t,z\n" + "\n".join(f"{t:.6f},1" for t in stamps) + "\n"))
    assert not record.resampled and record.sample_rate_hz == pytest.approx(99 / (stamps[-1] - stamps[0]))


def test_drop_out_is_rejected(tmp_path: Path) -> None:
    stamps = list(np.arange(20) * 0.01) + list(1.0 + np.arange(20) * 0.01)
    message = _error(_write(tmp_path, "t,z\n" + "\n".join(f"{t:.4f},1" for t in stamps) + "\n"))
    assert "ride.csv:22:" in message and "gap" in message


def test_text_in_an_ignored_column_is_fine(tmp_path: Path) -> None:
    record = read_acceleration_csv(_write(tmp_path, "t,z,frame\n0,1,base\n0.01,2,base\n0.02,3,base\n"))
    np.testing.assert_array_equal(record.axes[Axis.Z], [1, 2, 3])


def test_remove_offsets(tmp_path: Path) -> None:
    record = read_acceleration_csv(_write(tmp_path, _uniform()))
    centred = remove_offsets(record, mean=True)
    for values in centred.axes.values():
        assert abs(values.mean()) < 1e-12
    shifted = remove_offsets(record, constants={Axis.Z: 9.81})
    np.testing.assert_allclose(shifted.axes[Axis.Z], 0.01 * np.arange(50), atol=1e-12)
    assert shifted.source == record.source and shifted.sample_rate_hz == record.sample_rate_hz
    with pytest.raises(ParameterError, match="does not have"):
        remove_offsets(read_acceleration_csv(_write(tmp_path, "t,z\n0,1\n0.01,1\n", "z.csv")),
                       constants={Axis.X: 1.0})


def test_bad_options(tmp_path: Path) -> None:
    path = _write(tmp_path, _uniform())
    with pytest.raises(ParameterError, match="unit"):
        read_acceleration_csv(path, unit="ft/s^2")
    with pytest.raises(ParameterError, match="sample rate"):
        read_acceleration_csv(path, sample_rate_hz=0.0)
    with pytest.raises(RecordFormatError, match="cannot read"):
        read_acceleration_csv(tmp_path / "absent.csv")


# --- units in the header ---------------------------------------------------------------------------------

def _rows(values: np.ndarray, *, step: float, scale: float = 1.0) -> str:
    return "\n".join(f"{i * step:.6f},{v / scale:.9f}" for i, v in enumerate(values)) + "\n"


def test_header_units_g_and_ms_are_applied(tmp_path: Path) -> None:
    values = 9.81 + np.sin(np.arange(400) / 7.0)
    plain = read_acceleration_csv(_write(tmp_path, "time [s],az [m/s^2]\n" + _rows(values, step=0.01), "mps2.csv"))
    in_g = read_acceleration_csv(_write(tmp_path, "time [s],az [g]\n" + _rows(values, step=0.01, scale=9.80665),
                                        "g.csv"))
    assert in_g.units == {Axis.Z: AccelerationUnit.G} and in_g.units_from_header == {Axis.Z: True}
    assert plain.unit is AccelerationUnit.MPS2 and in_g.unit is AccelerationUnit.G
    np.testing.assert_allclose(in_g.axes[Axis.Z], values, rtol=1e-8)
    np.testing.assert_allclose(plain.axes[Axis.Z], values, rtol=1e-8)
    in_ms = read_acceleration_csv(_write(tmp_path, "time [ms],az [g]\n" + _rows(values, step=10.0, scale=9.80665),
                                         "ms.csv"))
    assert in_ms.sample_rate_hz == pytest.approx(100.0) and in_ms.time_unit is TimeUnit.MS
    np.testing.assert_allclose(in_ms.axes[Axis.Z], values, rtol=1e-8)
    named = read_acceleration_csv(_write(tmp_path, "time_ms,z\n" + _rows(values, step=10.0), "named.csv"))
    assert named.sample_rate_hz == pytest.approx(100.0) and named.time_unit is TimeUnit.MS
    seconds = read_acceleration_csv(_write(tmp_path, "t,z\n" + _rows(values, step=0.01), "s.csv"))
    assert seconds.time_unit is TimeUnit.S and seconds.units_from_header == {Axis.Z: False}


def test_mixed_units_per_column_and_spellings(tmp_path: Path) -> None:
    text = "t;acc_x [m/s2];acc_y (m/s²);acc_z [G];gyro_x [rad/s]\n" + "".join(
        f"{i / 100:.2f};1.0;2.0;1.0;0.5\n" for i in range(10))
    record = read_acceleration_csv(_write(tmp_path, text))
    assert record.units == {Axis.X: AccelerationUnit.MPS2, Axis.Y: AccelerationUnit.MPS2, Axis.Z: AccelerationUnit.G}
    assert record.unit is None  # mixed
    np.testing.assert_allclose(record.axes[Axis.Z], STANDARD_GRAVITY)
    np.testing.assert_allclose(record.axes[Axis.Y], 2.0)


@pytest.mark.parametrize(("header", "fragments"), [
    ("time [s],az [ft/s^2]", ["ride.csv:1:", "column 'az [ft/s^2]'", "field 2", "'ft/s^2'", "m/s^2 or g"]),
    ("time [us],az", ["ride.csv:1:", "column 'time [us]'", "field 1", "'us'", "s or ms"]),
    ("# comment\ntimestamp_ns,az", ["ride.csv:2:", "column 'timestamp_ns'", "'ns'"]),
])
def test_unknown_header_unit_is_an_error(tmp_path: Path, header: str, fragments: list[str]) -> None:
    message = _error(_write(tmp_path, header + "\n0,1\n1,1\n2,1\n"))
    for fragment in fragments:
        assert fragment in message, message


def test_header_unit_conflicting_with_an_explicit_unit(tmp_path: Path) -> None:
    path = _write(tmp_path, "time [s],az [g]\n0,1\n0.01,1\n0.02,1\n")
    message = _error(path, unit="m/s^2")
    assert "ride.csv:1:" in message and "'az [g]'" in message and "header says g" in message and "m/s^2" in message
    np.testing.assert_allclose(read_acceleration_csv(path, unit="g").axes[Axis.Z], STANDARD_GRAVITY)
    # Without a header unit the explicit unit applies (and the default is m/s^2).
    plain = _write(tmp_path, "t,z\n0,1\n0.01,1\n", "plain.csv")
    assert read_acceleration_csv(plain, unit="g").units == {Axis.Z: AccelerationUnit.G}
    assert read_acceleration_csv(plain).units == {Axis.Z: AccelerationUnit.MPS2}


def test_unit_of_an_ignored_time_column_is_not_read(tmp_path: Path) -> None:
    record = read_acceleration_csv(_write(tmp_path, "time [fortnights],z\n0,1\n1,2\n"), sample_rate_hz=50.0)
    assert record.time_column is None and record.time_unit is None


# --- messages with plain numbers, unreadable files -------------------------------------------------------

def test_stamp_errors_show_plain_numbers(tmp_path: Path) -> None:
    message = _error(_write(tmp_path, "t,z\n0,1\n0.1,1\n0.1,1\n0.2,1\n"))
    assert "time 0.1 s does not increase (previous 0.1 s)" in message and "np." not in message
    stamps = [i * 0.01 for i in range(10)] + [1.5 + i * 0.01 for i in range(10)]
    gap = _error(_write(tmp_path, "t,z\n" + "".join(f"{t:.2f},1\n" for t in stamps), "gap.csv"))
    assert "before time 1.5 s" in gap and "np." not in gap


def test_not_a_text_file(tmp_path: Path) -> None:
    binary = tmp_path / "data.bin"
    binary.write_bytes(b"\x7fELF\x02\x01\x01\x00\x00" + bytes(range(256)))
    message = _error(binary)
    assert message.startswith(str(binary)) and "not a UTF-8 text file" in message and "\n" not in message
    latin = tmp_path / "latin.csv"
    latin.write_bytes("t,z [m/s²]\n0,1\n".encode("latin-1"))
    assert "not UTF-8 text (byte 0xb2 at offset 8)" in _error(latin)
    assert "Is a directory" in _error(tmp_path)
    assert "No such file or directory" in _error(tmp_path / "absent.csv")


def test_unreadable_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = _write(tmp_path, _uniform())

    def denied(self: Path) -> bytes:
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", denied)  # chmod 000 does not stop root
    message = _error(path)
    assert message == f"{path}: cannot read the file: Permission denied"


@pytest.mark.parametrize(("kwargs", "message"), [({"stamp_tolerance": -0.1}, "stamp tolerance: -0.1"),
                                                 ({"stamp_tolerance": np.float64("nan")}, "stamp tolerance: nan"),
                                                 ({"sample_rate_hz": np.float64(-5.0)}, "sample rate: -5.0 Hz"),
                                                 ({"max_gap_factor": 1.0}, "max gap factor: 1.0")])
def test_bad_numeric_options(tmp_path: Path, kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ParameterError) as caught:
        read_acceleration_csv(_write(tmp_path, _uniform()), **kwargs)  # type: ignore[arg-type]
    assert message in str(caught.value) and "np." not in str(caught.value)


# --- values and mappings that make no sense ----------------------------------------------------------------

@pytest.mark.parametrize(("cell", "fragment"), [
    ("1e80", "1e+80 m/s^2, expected at most 1e+06 m/s^2"),
    ("1e155", "1e+155 m/s^2, expected at most 1e+06 m/s^2"),
    ("-2e6", "-2000000.0 m/s^2, expected at most 1e+06 m/s^2"),
])
def test_acceleration_beyond_the_physical_limit_names_the_cell(tmp_path: Path, cell: str, fragment: str) -> None:
    message = _error(_write(tmp_path, f"t,x,z\n0,1,1\n0.01,1,{cell}\n0.02,1,1\n"))
    assert ":3:" in message and "column 'z' (field 3)" in message and fragment in message


def test_the_limit_applies_in_m_s2_whatever_the_file_unit(tmp_path: Path) -> None:
    path = _write(tmp_path, "t,z [g]\n0,1\n0.01,2e5\n0.02,1\n")  # 2e5 g is about 2e6 m/s^2
    assert ":3:" in _error(path) and "m/s^2, expected at most" in _error(path)
    read_acceleration_csv(_write(tmp_path, "t,z [g]\n0,1\n0.01,1e4\n0.02,1\n", "ok.csv"))


@pytest.mark.parametrize(("mapping", "fragment"), [
    ({Axis.X: "az", Axis.Y: "az", Axis.Z: "az"}, "column 'az' is given for axes x, y, z, expected one column per axis"),
    ({Axis.X: "ax", Axis.Z: "ax"}, "column 'ax' is given for axes x, z"),
    ({Axis.Z: "time"}, "column 'time' is the time column and axis z"),
])
def test_nonsense_column_mappings_are_refused(tmp_path: Path, mapping: dict[Axis, str], fragment: str) -> None:
    path = _write(tmp_path, "time,ax,az\n0,1,2\n0.01,1,2\n0.02,1,2\n")
    with pytest.raises(RecordFormatError, match=fragment) as caught:
        read_acceleration_csv(path, axis_columns=mapping)
    assert "axis_columns" in caught.value.parameters


@pytest.mark.parametrize(("step", "unit"), [(1e-9, "s"), (1e-8, "s"), (1e-6, "ms")])
def test_stamps_too_close_for_a_measurement_are_refused(tmp_path: Path, step: float, unit: str) -> None:
    header = "t [ms]" if unit == "ms" else "t"
    rows = "".join(f"{i * step!r},1\n" for i in range(20))
    message = _error(_write(tmp_path, f"{header},z\n{rows}"))
    assert "apart (a sample rate of" in message and "expected at most 1e+06 Hz" in message


def test_one_bad_cell_deep_in_a_file_is_found_on_the_fast_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from seated_occupant.io import records

    def no_slow_scan(*args: object) -> None:
        raise AssertionError("the exact Python scan ran")

    monkeypatch.setattr(records, "_scan", no_slow_scan)
    n = 20_000
    lines = [f"{i / 1000:.3f},{i % 7},{i % 5}" for i in range(n)]
    lines[12_345] = "12.345,1,oops"
    lines.insert(500, "# a comment")
    lines.insert(9000, "")
    message = _error(_write(tmp_path, "t,x,z\n" + "\n".join(lines) + "\n"))
    assert message.endswith(":12349: column 'z' (field 3): 'oops' is not a number, expected a number"), message
    lines[12_346] = "12.345,1,2,3"  # now the field count goes wrong first
    message = _error(_write(tmp_path, "t,x,z\n" + "\n".join(lines) + "\n", "wide.csv"))
    assert ":12348:" in message and "4 fields, expected 3" in message


def test_text_in_an_ignored_column_deep_in_the_file(tmp_path: Path) -> None:
    rows = [f"{i / 100:.2f},{i},{'a' if i == 300 else i}" for i in range(500)]
    record = read_acceleration_csv(_write(tmp_path, "t,z,note\n" + "\n".join(rows) + "\n"))
    assert record.n_samples == 500
    rows[400] = "4.00,400"
    assert "2 fields, expected 3" in _error(_write(tmp_path, "t,z,note\n" + "\n".join(rows) + "\n", "short.csv"))


def test_parse_from_memory_names_the_source() -> None:
    from seated_occupant.io.records import parse_acceleration_csv

    record = parse_acceleration_csv(b"t,z\n0,1\n0.01,2\n0.02,3\n", source="<stdin>")
    assert str(record.source) == "<stdin>" and record.n_samples == 3
    with pytest.raises(RecordFormatError, match="^<stdin>:3: column 'z'"):
        parse_acceleration_csv("t,z\n0,1\n0.01,x\n", source="<stdin>")
