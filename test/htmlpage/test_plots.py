"""Plot data: min/max envelopes against a brute-force reference, float32 encoding, log axes, refusals."""

from __future__ import annotations

import base64

import numpy as np
import pytest

from seated_occupant.errors import ParameterError
from seated_occupant.htmlpage import (
    Axis,
    Band,
    Line,
    Mark,
    Plot,
    PlotKind,
    Scale,
    Spans,
    distribution_plot,
    min_max_envelope,
    time_history,
)


def _decode(text: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype="<f4")


def test_envelope_equals_a_loop_over_the_bins() -> None:
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 100.0, 5000))
    y = rng.normal(size=t.size)
    y[100:140] = np.nan
    centres, low, high = min_max_envelope(t, y, 64)
    width = (t[-1] - t[0]) / 64
    bins = np.minimum(((t - t[0]) // width).astype(int), 63)
    want = [(k, np.nanmin(y[bins == k]), np.nanmax(y[bins == k])) for k in range(64) if np.any(bins == k)]
    assert centres == pytest.approx([t[0] + (k + 0.5) * width for k, _, _ in want])
    assert low == pytest.approx([lo for _, lo, _ in want]) and high == pytest.approx([hi for _, _, hi in want])


def test_envelope_leaves_out_empty_bins_and_gaps_nan_bins() -> None:
    t = np.array([0.0, 1.0, 2.0, 9.0, 10.0])
    centres, low, high = min_max_envelope(t, [1.0, np.nan, 3.0, np.nan, np.nan], 5)
    assert centres.tolist() == [1.0, 3.0, 9.0]  # bins of 2 s: [0, 2) and [2, 4) hold samples, then [8, 10]
    assert low[:2].tolist() == high[:2].tolist() == [1.0, 3.0]
    assert np.isnan(low[2]) and np.isnan(high[2])  # the last bin holds samples, all NaN: a gap


def test_envelope_of_an_hour_at_a_kilohertz_keeps_the_shock() -> None:
    t = np.arange(3_600_000) / 1000.0
    y = np.zeros(t.size)
    y[1_234_567] = 9.5
    centres, low, high = min_max_envelope(t, y, 2000)
    assert centres.size == 2000 and high.max() == 9.5
    assert abs(centres[np.argmax(high)] - 1234.567) <= 0.5 * 3600 / 2000


def test_envelope_refuses_unsorted_time() -> None:
    with pytest.raises(ParameterError, match="ascending"):
        min_max_envelope([0.0, 2.0, 1.0], [1.0, 2.0, 3.0], 2)


def test_spec_encodes_float32_with_bands_and_the_right_axis() -> None:
    x = np.linspace(0.0, 10.0, 11)
    plot = Plot("p", x, [Band("floor", -x, x), Line("coherence", x / 10, right_axis=True)], Axis("time", "s"),
                Axis("a", "m/s^2"), y2_axis=Axis("coherence", limits=(0, 1)), marks=[Mark(0.8, "threshold",
                                                                                            right_axis=True)])
    spec = plot.spec("plot-1")
    assert [_decode(d).tolist() for d in spec["data"]] == [x.tolist(), (-x).tolist(), x.tolist(),
                                                           (x / 10).astype("f4").tolist()]
    assert [s["label"] for s in spec["series"]] == ["floor min", "floor max", "coherence"]
    assert spec["bands"] == [[2, 1]] and spec["series"][2]["scale"] == "y2" and spec["marks"][0]["scale"] == "y2"
    assert spec["y"]["label"] == "a, m/s\u00b2" and spec["y2"]["limits"] == [0.0, 1.0]


def test_log_axes_drop_x_at_zero_and_gap_non_positive_values() -> None:
    f = np.array([0.0, 1.0, 2.0, 4.0])
    spec = Plot("spectrum", f, [Line("psd", [5.0, 1.0, 0.0, 0.25])], Axis("f", "Hz", Scale.LOG),
                Axis("psd", scale=Scale.LOG)).spec("p")
    assert _decode(spec["data"][0]).tolist() == [1.0, 2.0, 4.0]
    y = _decode(spec["data"][1])
    assert y[0] == 1.0 and np.isnan(y[1]) and y[2] == 0.25


@pytest.mark.parametrize(("plot", "message"), [
    (Plot("p", [0, 1], [], Axis("x"), Axis("y")), "no series"),
    (Plot("p", [1, 0], [Line("a", [1, 2])], Axis("x"), Axis("y")), "ascending"),
    (Plot("p", [0, 1], [Line("a", [1, 2, 3])], Axis("x"), Axis("y")), "expected 2 values"),
    (Plot("p", [0, 1], [Line("a", [np.nan, np.nan])], Axis("x"), Axis("y")), "holds no value"),
    (Plot("p", [0, 1], [Line("a", [1, 2], colour="red")], Axis("x"), Axis("y")), "expected '#rrggbb'"),
    (Plot("p", [0, 1], [Line("a", [1, 2], right_axis=True)], Axis("x"), Axis("y")), "has none"),
    (Plot("p", [-1, 0], [Line("a", [1, 2])], Axis("x", scale=Scale.LOG), Axis("y")), "log x axis"),
    (Plot("p", [1.7e9, 1.7e9 + 3600], [Line("a", [1, 2])], Axis("x"), Axis("y")), "relative to its start"),
])
def test_bad_plot_data_is_refused_naming_the_plot(plot: Plot, message: str) -> None:
    with pytest.raises(ParameterError, match=message) as raised:
        plot.spec("p")
    assert "plot 'p'" in str(raised.value)


def test_time_histories_share_a_group() -> None:
    plot = time_history("floor", [0.0, 1.0], [Line("z", [0.0, 1.0])], Axis("a", "m/s^2"))
    assert plot.group == "time" and plot.x_axis.title == "time, s"


def test_distribution_counts_and_shares() -> None:
    values = [0.1, 0.2, 0.2, 0.9, np.nan]
    histogram = distribution_plot("A(8)", values, Axis("A(8)", "m/s^2"), bins=4)
    spec = histogram.spec("h")
    assert histogram.kind is PlotKind.BARS and _decode(spec["data"][1]).sum() == 4
    cumulative = distribution_plot("A(8)", values, Axis("A(8)", "m/s^2"), cumulative=True).spec("c")
    assert _decode(cumulative["data"][1]).tolist() == [0.25, 0.5, 0.75, 1.0]
    with pytest.raises(ParameterError, match="no finite value among 2"):
        distribution_plot("A(8)", [np.nan, np.nan], Axis("A(8)"))


def test_spans_go_into_the_spec_exactly_and_bad_ones_are_refused() -> None:
    gaps = Spans("gap", [1.25, 7.0], [1.5, 7.0], ["gap of 0.25 s", "restart"], colour="#D62728")
    plot = time_history("floor", [0.0, 10.0], [Line("z", [0.0, 1.0])], Axis("a"), spans=[gaps])
    spec = plot.spec("plot-1")["spans"]
    assert spec == [{"label": "gap", "colour": "#d62728", "from": [1.25, 7.0], "to": [1.5, 7.0],
                     "texts": ["gap of 0.25 s", "restart"]}]
    for bad, message in ((Spans("gap", [2.0], [1.0], ["x"]), "none ending before it starts"),
                         (Spans("gap", [1.0], [2.0], []), "1 starts, 1 ends and 0 texts"),
                         (Spans("gap", [1.0], [2.0], ["x"], colour="red"), "colour 'red'")):
        with pytest.raises(ParameterError, match=message):
            time_history("floor", [0.0, 10.0], [Line("z", [0.0, 1.0])], Axis("a"), spans=[bad]).spec("plot-1")
