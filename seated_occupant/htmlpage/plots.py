"""Interactive plots (uPlot): time histories from min/max envelopes, lines on linear or log axes, distributions.

A :class:`Plot` is data plus a description; the page embeds every plot's data once, as base64
little-endian float32 in a JSON element (5.3 characters a value against about 10 for JSON numbers of 6
digits, and written three times faster), and ``assets/plots.js`` draws them. Plots of one ``group`` (the
time histories) share the cursor and the x zoom: drag over a plot to zoom, double-click to zoom out.

Float32 keeps 7 significant digits: time to 4 ms at 10 h, which is finer than any envelope bin (an x
that float32 would coarsen, such as a clock time in Unix seconds, is refused). A NaN in
a series is a gap; on a log y axis values <= 0 are gaps too, and on a log x axis points with x <= 0 are
left out (a spectrum's 0 Hz bin). The exact numbers of a report are in its tables, never only in a plot.
"""

from __future__ import annotations

import base64
import re
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant import _checks
from seated_occupant.errors import ParameterError
from seated_occupant.htmlpage._text import attributes, escape
from seated_occupant.htmlpage.values import unit_text

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike, NDArray

    from seated_occupant.htmlpage._render import Render

__all__ = ["PALETTE", "Axis", "Band", "Line", "Mark", "Plot", "PlotKind", "Scale", "Spans", "distribution_plot",
           "min_max_envelope", "time_history"]

#: Series colours in order (Tableau 10), used where a series names none.
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
           "#17becf")
_COLOUR = re.compile(r"#[0-9a-fA-F]{6}")


class Scale(Enum):
    """How an axis maps values: evenly or by decades."""

    LINEAR = "linear"
    LOG = "log"


class PlotKind(Enum):
    """How the series are drawn: lines through the points, or bars at each x (histograms)."""

    LINES = "lines"
    BARS = "bars"


@dataclass(frozen=True)
class Axis:
    """One axis: what it shows, its unit, its scale and optionally fixed ``limits`` (low, high)."""

    label: str
    unit: str = ""
    scale: Scale = Scale.LINEAR
    limits: tuple[float, float] | None = None

    @property
    def title(self) -> str:
        """The label with its unit (``"time, s"``)."""
        return f"{self.label}, {unit_text(self.unit)}" if self.unit else self.label

    def spec(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """The axis as plots.js reads it."""
        return {"label": self.title, "log": self.scale is Scale.LOG,
                "limits": None if self.limits is None else [float(v) for v in self.limits]}


@dataclass(frozen=True, eq=False)
class Line:
    """A series drawn as a line (or as bars in a :attr:`PlotKind.BARS` plot); ``right_axis``: on the second
    y axis (the plot's ``y2_axis``), e.g. a coherence beside a transmissibility."""

    label: str
    y: ArrayLike
    colour: str | None = None
    dashed: bool = False
    right_axis: bool = False


@dataclass(frozen=True, eq=False)
class Band:
    """A min/max envelope: the area between ``low`` and ``high`` filled, both edges drawn."""

    label: str
    low: ArrayLike
    high: ArrayLike
    colour: str | None = None


@dataclass(frozen=True)
class Mark:
    """A dashed reference line with a label: at a y value of the left axis (of the right one with
    ``right_axis``), or at an x value (``on_x``)."""

    value: float
    label: str
    on_x: bool = False
    right_axis: bool = False
    colour: str = "#555555"


@dataclass(frozen=True, eq=False)
class Spans:
    """Intervals of x marked on a plot (e.g. the gaps and restarts of a recording's input): each from
    ``starts[i]`` to ``ends[i]`` shaded, a solid line at its end (an interval of no length is the line only),
    and ``texts[i]`` shown when the cursor is on it; ``label`` is their one legend entry."""

    label: str
    starts: Sequence[float]
    ends: Sequence[float]
    texts: Sequence[str]
    colour: str = "#7f7f7f"

    def spec(self, where: str) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """The intervals as plots.js reads them (checked: as many of each, finite, none ending before it starts)."""
        what = f"{where}: spans {self.label!r}"
        starts, ends = _column(f"{what}: starts", self.starts), _column(f"{what}: ends", self.ends)
        if not (starts.size == ends.size == len(self.texts)):
            raise ParameterError(f"{what}: {starts.size} starts, {ends.size} ends and {len(self.texts)} texts, "
                                 "expected as many of each")
        if not (np.all(np.isfinite(starts)) and np.all(np.isfinite(ends)) and np.all(ends >= starts)):
            raise ParameterError(f"{what}: expected finite intervals, none ending before it starts")
        if not _COLOUR.fullmatch(self.colour):
            raise ParameterError(f"{what}: colour {self.colour!r}, expected '#rrggbb'")
        return {"label": self.label, "colour": self.colour.lower(), "from": starts.tolist(), "to": ends.tolist(),
                "texts": [str(t) for t in self.texts]}


@dataclass(frozen=True, eq=False)
class Plot:
    """One interactive plot: ``x`` (ascending) and its series, described by its axes.

    ``group``: plots of one group share the cursor and the x zoom; ``caption`` is shown under the plot.
    Every series has as many points as ``x``; arrays are checked and encoded when the page is written.
    """

    title: str
    x: ArrayLike
    series: Sequence[Line | Band]
    x_axis: Axis
    y_axis: Axis
    y2_axis: Axis | None = None
    marks: Sequence[Mark] = ()
    group: str | None = None
    kind: PlotKind = PlotKind.LINES
    caption: str = ""
    height_px: int = 260
    spans: Sequence[Spans] = ()

    def write(self, out: Render) -> None:
        """The plot's figure (plots.js draws into it), its legend of spans and its data."""
        plot_id = out.new_id("plot")
        out.add_plot(self.spec(plot_id))
        caption = f"<figcaption>{escape(self.caption)}</figcaption>" if self.caption else ""
        box = attributes(class_="plot", id=plot_id, data_plot=plot_id, role="img", aria_label=self.title,
                         style=f"min-height:{self.height_px}px")
        legend = ""
        if self.spans:
            entries = "".join(f'<span class="span-key"><span class="swatch"{attributes(style=f"background:{s.colour}")}'
                              f"></span> {escape(s.label)} ({len(s.texts)})</span>" for s in self.spans)
            legend = (f'<div class="span-legend" data-words>{entries} <output class="span-hover" '
                      f'aria-live="polite"></output></div>')
        out.add(f'<figure class="plot-figure"><div{box}></div>{legend}{caption}</figure>')

    def spec(self, plot_id: str) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """Checked, encoded data and description, as plots.js reads them (``plot_id``: the element's id)."""
        where = f"plot {self.title!r}"
        if not self.series:
            raise ParameterError(f"{where}: no series to draw")
        _checks.integer(f"{where}: height in px", self.height_px, minimum=80)
        x = _column(f"{where}: x", self.x)
        if x.size == 0 or not np.all(np.isfinite(x)) or np.any(np.diff(x) < 0):
            raise ParameterError(f"{where}: x has {x.size} values, expected at least one, all finite and ascending")
        span, largest = float(x[-1] - x[0]), float(np.max(np.abs(x)))
        if span > 0 and float(np.spacing(np.float32(largest))) > 1e-4 * span:
            raise ParameterError(f"{where}: x from {x[0]!r} to {x[-1]!r} loses its resolution in float32; give x "
                                 "relative to its start (time from the record start, not a clock time)")
        keep = x > 0 if self.x_axis.scale is Scale.LOG else np.ones(x.size, bool)
        if not keep.any():
            raise ParameterError(f"{where}: no x value above 0 for its log x axis")
        columns, series, bands = [x[keep]], [], []
        for index, item in enumerate(self.series):
            colour = item.colour or PALETTE[index % len(PALETTE)]
            if not _COLOUR.fullmatch(colour):
                raise ParameterError(f"{where}: series {item.label!r} colour {colour!r}, expected '#rrggbb'")
            right = isinstance(item, Line) and item.right_axis
            if right and self.y2_axis is None:
                raise ParameterError(f"{where}: series {item.label!r} is on the right axis, but the plot has none")
            axis = self.y2_axis if right and self.y2_axis is not None else self.y_axis
            arrays = (("", item.y),) if isinstance(item, Line) else ((" min", item.low), (" max", item.high))
            for suffix, values in arrays:
                y = _column(f"{where}: series {item.label + suffix!r}", values, size=x.size)
                if axis.scale is Scale.LOG:
                    y = np.where(y > 0, y, np.nan)
                if not np.isfinite(y[keep]).any():
                    raise ParameterError(f"{where}: series {item.label + suffix!r} holds no value to draw")
                columns.append(y[keep])
                series.append({"label": item.label + suffix, "colour": colour.lower(),
                               "dash": isinstance(item, Line) and item.dashed, "scale": "y2" if right else "y"})
            if isinstance(item, Band):
                bands.append([len(series), len(series) - 1])  # uPlot series indices (x is 0): high, low
        for mark in self.marks:
            if mark.right_axis and self.y2_axis is None:
                raise ParameterError(f"{where}: mark {mark.label!r} is on the right axis, but the plot has none")
            if not _COLOUR.fullmatch(mark.colour):
                raise ParameterError(f"{where}: mark {mark.label!r} colour {mark.colour!r}, expected '#rrggbb'")
        return {"id": plot_id, "title": self.title, "kind": self.kind.value, "group": self.group,
                "height": self.height_px, "x": self.x_axis.spec(), "y": self.y_axis.spec(),
                "y2": None if self.y2_axis is None else self.y2_axis.spec(), "series": series, "bands": bands,
                "marks": [{"value": _checks.number(f"{where}: mark {m.label!r}", m.value), "label": m.label,
                           "scale": "x" if m.on_x else "y2" if m.right_axis else "y", "colour": m.colour}
                          for m in self.marks],
                "spans": [group.spec(where) for group in self.spans],
                "data": [_base64_f32(c) for c in columns]}


def _column(what: str, values: ArrayLike, size: int | None = None) -> NDArray[np.float64]:
    array = _checks.as_float_array(what, values, error=ParameterError)
    if array.ndim != 1 or (size is not None and array.size != size):
        expected = "one dimension" if size is None else f"{size} values (as many as x)"
        raise ParameterError(f"{what}: shape {array.shape}, expected {expected}")
    return array


def _base64_f32(values: NDArray[np.float64]) -> str:
    with np.errstate(over="ignore"):  # beyond float32's range becomes inf, drawn as a gap like NaN
        data = values.astype("<f4")  # a copy: the caller's array is never changed
    data[~np.isfinite(data)] = np.nan
    return base64.b64encode(data.tobytes()).decode("ascii")


def min_max_envelope(t: ArrayLike, values: ArrayLike, bins: int,
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(bin centres, minima, maxima) of ``values`` sampled at ascending ``t``, in ``bins`` equal time bins
    over ``t[0]..t[-1]``; only the bins that hold a sample are returned, so a record of any length plots in
    constant size. NaN samples are ignored; a bin of NaN only gives NaN (a gap)."""
    time = _column("envelope: t", t)
    y = _column("envelope: values", values, size=time.size)
    _checks.integer("envelope bins", bins, minimum=1)
    if time.size == 0 or not np.all(np.isfinite(time)) or np.any(np.diff(time) < 0):
        raise ParameterError(f"envelope: t has {time.size} values, expected at least one, all finite and ascending")
    width = max(float(time[-1] - time[0]), np.finfo(float).tiny) / bins
    index = np.minimum(((time - time[0]) / width).astype(np.int64), bins - 1)
    starts = np.flatnonzero(np.diff(index, prepend=-1))  # t ascends, so each bin's samples are contiguous
    with np.errstate(invalid="ignore"):
        low, high = np.fmin.reduceat(y, starts), np.fmax.reduceat(y, starts)  # fmin/fmax skip NaN
    return time[0] + (index[starts] + 0.5) * width, low, high


def time_history(title: str, t: ArrayLike, series: Sequence[Line | Band], y_axis: Axis, *, group: str = "time",
                 caption: str = "", time_label: str = "time", spans: Sequence[Spans] = ()) -> Plot:
    """A plot against time in seconds, zoomed together with the other plots of ``group``; ``spans`` marks
    intervals of time on it."""
    return Plot(title, t, series, Axis(time_label, "s"), y_axis, group=group, caption=caption, spans=spans)


def distribution_plot(title: str, values: ArrayLike, axis: Axis, *, marks: Sequence[Mark] = (), bins: int = 30,
                      cumulative: bool = False, what: str = "recordings", caption: str = "") -> Plot:
    """The distribution of ``values`` (NaN left out) against reference ``marks`` (e.g. EU action and limit
    values): a histogram of ``bins`` bins, or with ``cumulative`` the share of ``what`` at or below each value."""
    data = _column(f"distribution {title!r}", values)
    data = np.sort(data[np.isfinite(data)])
    if data.size == 0:
        raise ParameterError(f"distribution {title!r}: no finite value among {np.size(values)}")
    if cumulative:
        share = np.arange(1, data.size + 1) / data.size
        return Plot(title, data, [Line(f"share of {what}", share)], axis, Axis(f"share of {what}", limits=(0, 1)),
                    marks=marks, caption=caption)
    _checks.integer(f"distribution {title!r}: bins", bins, minimum=1)
    counts, edges = np.histogram(data, bins=bins)
    centres = 0.5 * (edges[:-1] + edges[1:])
    return Plot(title, centres, [Line(what, counts)], axis, Axis(what), marks=marks, kind=PlotKind.BARS,
                caption=caption)
