/* Sorts, filters and pages the page's interactive tables (written by seated_occupant.htmlpage.table).
 * A table's rows are data (the JSON element TABLE-ID-rows: per row its HTML, its status and a sort key per
 * column, the exact number or the words); only one page of them is in the DOM. A heading's button sorts
 * the data by its column (numbers by their exact value, empty cells last); the filters above a table keep
 * the rows whose status, words or number range match every filter set; the pager below it moves through
 * the rows that are kept. Each change draws the page again from the data. The table element says what it
 * shows: data-first (0-based), data-shown and data-matching (data-rows: the rows in all, from the page). */
(function () {
  "use strict";
  const collator = new Intl.Collator(undefined, {numeric: true, sensitivity: "base"});

  function setUp(table) {
    // The data is parsed at the first sort, filter or page change, not when the page opens: the first page
    // is in the HTML already (the same rows as drawn from the data), and opening is what the reader waits for.
    let all = null, order = null, matching = null, first = 0;
    const total = +table.dataset.rows;
    function load() {
      if (all === null) {
        all = JSON.parse(document.getElementById(`${table.id}-rows`).textContent);
        order = all.slice();
        matching = order;
      }
    }
    const body = table.tBodies[0], headings = Array.from(table.tHead.rows[0].cells);
    const panel = document.querySelector(`.filters[data-table="${table.id}"]`);
    const pager = document.querySelector(`.pager[data-table="${table.id}"]`);
    const controls = panel ? Array.from(panel.querySelectorAll("[data-filter]")) : [];
    const size = pager.querySelector("select[data-page-rows]"), shown = pager.querySelector("output");
    const buttons = Object.fromEntries(Array.from(pager.querySelectorAll("button[data-page]"), b => [b.dataset.page, b]));
    const key = (row, col) => row[2 + col];  // [html, status, key of column 0, key of column 1, ...]
    const perPage = () => (+size.value > 0 ? +size.value : Math.max(1, matching === null ? total : matching.length));

    function keeps(row, control) {
      const want = control.value.trim(), kind = control.dataset.filter, col = +control.dataset.col;
      if (!want) return true;
      if (kind === "status") return row[1] === want;
      if (kind === "equals") return key(row, col) === want;
      if (kind === "contains") return key(row, col).toLowerCase().includes(want.toLowerCase());
      const bound = parseFloat(want), v = key(row, col);
      if (Number.isNaN(bound)) return true;
      return v !== null && (kind === "min" ? v >= bound : v <= bound);
    }

    function draw() {
      load();
      const n = perPage(), kept = matching.length;
      first = Math.max(0, Math.min(first, Math.floor((kept - 1) / n) * n));
      const page = matching.slice(first, first + n);
      body.innerHTML = page.map(row => row[0]).join("");
      const out = page.length ? `rows ${first + 1}\u2013${first + page.length} of ${kept}`
        : `no row of ${total} matches the filters`;
      shown.value = out + (kept < total && page.length ? `, ${total - kept} filtered out` : "");
      Object.assign(table.dataset, {first, shown: page.length, matching: kept});
      buttons.first.disabled = buttons.previous.disabled = first === 0;
      buttons.next.disabled = buttons.last.disabled = first + n >= kept;
    }

    function filter() {
      load();
      matching = controls.some(c => c.value.trim()) ? order.filter(row => controls.every(c => keeps(row, c))) : order;
      first = 0;
      draw();
    }

    for (const th of headings) {
      th.querySelector("button").addEventListener("click", () => {
        const col = th.cellIndex, numeric = th.dataset.type === "number";
        const dir = th.getAttribute("aria-sort") === "ascending" ? -1 : 1;
        for (const h of headings) h.removeAttribute("aria-sort");
        th.setAttribute("aria-sort", dir > 0 ? "ascending" : "descending");
        load();
        order.sort((x, y) => {
          const a = key(x, col), b = key(y, col);
          return a === null || b === null ? (a === null) - (b === null)
            : (numeric ? a - b : collator.compare(a, b)) * dir;
        });
        filter();
      });
    }
    for (const control of controls) control.addEventListener("input", filter);
    size.addEventListener("change", () => { first = 0; draw(); });
    buttons.first.addEventListener("click", () => { first = 0; draw(); });
    buttons.previous.addEventListener("click", () => { first -= perPage(); draw(); });
    buttons.next.addEventListener("click", () => { first += perPage(); draw(); });
    buttons.last.addEventListener("click", () => { first = total; draw(); });
    // The first page is in the HTML already: only the pager's state.
    Object.assign(table.dataset, {first: 0, shown: body.rows.length, matching: total});
    buttons.first.disabled = buttons.previous.disabled = true;
    buttons.next.disabled = buttons.last.disabled = body.rows.length >= total;
  }

  for (const table of document.querySelectorAll("table[data-interactive]")) setUp(table);
})();
