/* Sorts and filters the page's interactive tables (written by seated_occupant.htmlpage.table).
 * A heading's button sorts by its column (numbers by their exact data-v, empty cells last); the filters
 * above a table keep the rows whose status, words (data-f) or number range match every filter set. */
(function () {
  "use strict";
  const collator = new Intl.Collator(undefined, {numeric: true, sensitivity: "base"});

  function number(row, col) {
    const el = row.cells[col].querySelector("[data-v]");
    const v = el ? JSON.parse(el.dataset.v) : null;
    return typeof v === "number" ? v : null;
  }

  function words(row, col) {
    const cell = row.cells[col];
    return cell.dataset.f !== undefined ? cell.dataset.f : cell.textContent.trim();
  }

  function setUp(table) {
    const body = table.tBodies[0], rows = Array.from(body.rows), headings = Array.from(table.tHead.rows[0].cells);
    for (const th of headings) {
      th.querySelector("button").addEventListener("click", () => {
        const col = th.cellIndex, numeric = th.dataset.type === "number";
        const dir = th.getAttribute("aria-sort") === "ascending" ? -1 : 1;
        for (const h of headings) h.removeAttribute("aria-sort");
        th.setAttribute("aria-sort", dir > 0 ? "ascending" : "descending");
        const keyed = rows.map(row => [numeric ? number(row, col) : words(row, col), row]);
        keyed.sort(([a], [b]) => (a === null || b === null ? (a === null) - (b === null)
          : (numeric ? a - b : collator.compare(a, b)) * dir));
        body.append(...keyed.map(([, row]) => row));
      });
    }
    const panel = document.querySelector(`.filters[data-table="${table.id}"]`);
    if (!panel) return;
    const controls = Array.from(panel.querySelectorAll("[data-filter]"));
    const shown = panel.querySelector("output");

    function keeps(row, control) {
      const want = control.value.trim(), kind = control.dataset.filter, col = +control.dataset.col;
      if (!want) return true;
      if (kind === "status") return row.dataset.status === want;
      if (kind === "equals") return words(row, col) === want;
      if (kind === "contains") return words(row, col).toLowerCase().includes(want.toLowerCase());
      const bound = parseFloat(want), v = number(row, col);
      if (Number.isNaN(bound)) return true;
      return v !== null && (kind === "min" ? v >= bound : v <= bound);
    }

    function apply() {
      let count = 0;
      for (const row of rows) {
        const hide = !controls.every(control => keeps(row, control));
        if (row.hidden !== hide) row.hidden = hide;  // untouched rows cost no style work
        count += hide ? 0 : 1;
      }
      shown.value = `${count} of ${rows.length} rows`;
    }
    for (const control of controls) control.addEventListener("input", apply);
  }

  for (const table of document.querySelectorAll("table[data-interactive]")) setUp(table);
})();
