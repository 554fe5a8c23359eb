/* Draws a page's plots with uPlot from the JSON in #plot-data (written by seated_occupant.htmlpage.plots).
 * window.reportPlots maps each plot id to its uPlot instance (the tests read the points from it); a plot's
 * element gets data-drawn once uPlot has drawn it. Plots of one group share the cursor and the x zoom. */
(function () {
  "use strict";
  window.reportPlots = {};
  const holder = document.getElementById("plot-data");
  if (!holder) return;
  const groups = {};
  let syncing = false;

  // base64 little-endian float32 -> Float32Array; a series with NaN becomes an Array with null (a gap).
  function decode(text) {
    const bytes = atob(text), raw = new Uint8Array(bytes.length);
    for (let i = 0; i < bytes.length; i++) raw[i] = bytes.charCodeAt(i);
    const values = new Float32Array(raw.buffer);
    return values.some(Number.isNaN) ? Array.from(values, v => (Number.isNaN(v) ? null : v)) : values;
  }

  function rgba(hex, alpha) {
    const n = parseInt(hex.slice(1), 16);
    return `rgba(${n >> 16},${(n >> 8) & 255},${n & 255},${alpha})`;
  }

  // Log axes: plain numbers from 0.001 to 10000, powers of ten beyond (uPlot's default shows 1e-5 as "0").
  function logValues(u, splits) {
    return splits.map(v => (v === null ? "" : v >= 1e-3 && v < 1e4 ? String(+v.toPrecision(3)) : v.toExponential(0)));
  }

  function axis(spec, extra) {
    return Object.assign({label: spec.label}, spec.log ? {values: logValues} : {}, extra);
  }

  function scale(a) {
    const s = {time: false, distr: a.log ? 3 : 1};
    if (a.limits) s.range = a.limits;
    return s;
  }

  function drawMarks(u, marks) {  // dashed reference lines with their labels
    if (!marks.length) return;
    const ctx = u.ctx, box = u.bbox, px = devicePixelRatio || 1;
    ctx.save();
    ctx.lineWidth = px;
    ctx.setLineDash([6 * px, 4 * px]);
    ctx.font = `${11 * px}px sans-serif`;
    for (const m of marks) {
      const onX = m.scale === "x", at = u.valToPos(m.value, m.scale, true);
      const inside = onX ? at >= box.left && at <= box.left + box.width : at >= box.top && at <= box.top + box.height;
      if (!inside) continue;
      ctx.strokeStyle = ctx.fillStyle = m.colour;
      ctx.beginPath();
      if (onX) {
        ctx.moveTo(at, box.top);
        ctx.lineTo(at, box.top + box.height);
        ctx.fillText(m.label, at + 3 * px, box.top + 12 * px);
      } else {
        ctx.moveTo(box.left, at);
        ctx.lineTo(box.left + box.width, at);
        ctx.fillText(m.label, box.left + 3 * px, at - 3 * px);
      }
      ctx.stroke();
    }
    ctx.restore();
  }

  // Intervals of x (spans): shaded from start to end, a solid line at the end (a restart is the line only).
  function drawSpans(u, groups) {
    if (!groups.length) return;
    const ctx = u.ctx, box = u.bbox, px = devicePixelRatio || 1, right = box.left + box.width;
    ctx.save();
    ctx.lineWidth = 1.5 * px;
    for (const g of groups) {
      ctx.fillStyle = rgba(g.colour, 0.22);
      ctx.strokeStyle = g.colour;
      ctx.beginPath();
      for (let i = 0; i < g.from.length; i++) {
        const a = u.valToPos(g.from[i], "x", true), b = u.valToPos(g.to[i], "x", true);
        if (b < box.left || a > right) continue;
        const left = Math.max(a, box.left), width = Math.min(b, right) - left;
        if (width > 0) ctx.fillRect(left, box.top, width, box.height);
        if (b <= right) { ctx.moveTo(b, box.top); ctx.lineTo(b, box.top + box.height); }
      }
      ctx.stroke();
    }
    ctx.restore();
  }

  // The hover text of the span under the cursor (within 3 px of it) in the plot's legend of spans.
  function hoverSpans(u, groups, out) {
    if (!out) return;
    const left = u.cursor.left, texts = [];
    if (left !== undefined && left >= 0) {
      for (const g of groups) {
        for (let i = 0; i < g.from.length; i++) {
          const a = u.valToPos(g.from[i], "x"), b = u.valToPos(g.to[i], "x");
          if (left >= a - 3 && left <= b + 3) texts.push(g.texts[i]);
        }
      }
    }
    const text = texts.slice(0, 3).join("; ") + (texts.length > 3 ? `; and ${texts.length - 3} more` : "");
    if (out.value !== text) out.value = text;
  }

  function syncZoom(u, key) {  // a user's zoom (or its reset) on one plot of a group applies to the others
    if (key !== "x" || syncing || u.status !== 1 || !u.group) return;
    syncing = true;
    for (const other of groups[u.group]) {
      if (other !== u) other.setScale("x", {min: u.scales.x.min, max: u.scales.x.max});
    }
    syncing = false;
  }

  function make(spec) {
    const el = document.getElementById(spec.id);
    const spans = spec.spans || [], hover = el.parentElement.querySelector(".span-hover");
    const bars = spec.kind === "bars";
    const opts = {
      title: spec.title,
      width: Math.max(320, el.clientWidth),
      height: spec.height,
      scales: {x: scale(spec.x), y: scale(spec.y)},
      axes: [axis(spec.x, {}), axis(spec.y, {})],
      series: [{label: spec.x.label}],
      bands: spec.bands.map(([high, low]) => ({series: [high, low], fill: rgba(spec.series[high - 1].colour, 0.25)})),
      cursor: {sync: {key: spec.group || spec.id}, drag: {x: true, y: false}},
      hooks: {
        draw: [u => { drawSpans(u, spans); drawMarks(u, spec.marks); el.dataset.drawn = "1"; }],
        setScale: [syncZoom],
        setCursor: [u => hoverSpans(u, spans, hover)],
      },
    };
    if (spec.y2) {
      opts.scales.y2 = scale(spec.y2);
      opts.axes.push(axis(spec.y2, {scale: "y2", side: 1, grid: {show: false}}));
    }
    for (const s of spec.series) {
      const series = {label: s.label, stroke: s.colour, width: 1.5, scale: s.scale};
      if (s.dash) series.dash = [6, 4];
      if (bars) Object.assign(series, {paths: uPlot.paths.bars({size: [0.9, Infinity]}), fill: rgba(s.colour, 0.5),
                                       points: {show: false}});
      opts.series.push(series);
    }
    const u = new uPlot(opts, spec.data.map(decode), el);
    u.group = spec.group;
    if (spec.group) (groups[spec.group] = groups[spec.group] || []).push(u);
    window.reportPlots[spec.id] = u;
    new ResizeObserver(() => {
      const width = Math.max(320, el.clientWidth);
      if (width !== u.width) u.setSize({width, height: spec.height});
    }).observe(el);
  }

  for (const spec of JSON.parse(holder.textContent)) make(spec);
})();
