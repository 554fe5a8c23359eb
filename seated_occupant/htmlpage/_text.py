"""Escaping for the three places text goes in a page: element text and attributes, inline scripts, JSON data.

Private to the htmlpage package. Everything that reaches the page from outside (titles, labels, metadata,
error messages) passes through one of these, so a recording named ``</script>`` cannot change the page.
"""

from __future__ import annotations

import html
import json
import re
from typing import Any

__all__ = ["attributes", "escape", "inline_script", "inline_style", "json_script"]

_SCRIPT_END = re.compile(r"</(script)", re.IGNORECASE)
_STYLE_END = re.compile(r"</(style)", re.IGNORECASE)
_TAG_OPEN = re.compile(r"<(?=[/!])")


def escape(text: object) -> str:
    """``text`` as element text or an attribute value (``& < > " '`` escaped)."""
    return html.escape(str(text), quote=True)


def attributes(**values: object) -> str:
    """`` name="value"`` pairs for the non-None values; ``data_key`` becomes ``data-key``; True is a bare name."""
    parts = []
    for name, value in values.items():
        if value is None or value is False:
            continue
        attribute = name.rstrip("_").replace("_", "-")
        parts.append(f" {attribute}" if value is True else f' {attribute}="{escape(value)}"')
    return "".join(parts)


def inline_script(source: str, *, preamble: str = "") -> str:
    """A ``<script>`` element holding ``source`` (with an optional leading ``/*! ... */`` comment).

    ``</script`` cannot end the element early (written ``<\\/script``, the same string to JavaScript);
    ``<!--`` would switch the HTML parser into its escaped script state, so a source holding it is refused.
    """
    if "<!--" in source or "<!--" in preamble:
        raise ValueError("inline script holds '<!--', which changes how HTML parses a script element")
    body = _SCRIPT_END.sub(r"<\\/\1", (preamble + "\n" if preamble else "") + source)
    return f"<script>{body}</script>"


def inline_style(source: str) -> str:
    """A ``<style>`` element holding ``source`` (``</style`` cannot end it early)."""
    return "<style>" + _STYLE_END.sub(r"<\\/\1", source) + "</style>"


def json_script(element_id: str, data: Any) -> str:  # Any: any JSON-ready value
    """``data`` as JSON in a ``<script type="application/json">`` element, read back with ``JSON.parse``.

    ``<`` before ``/`` or ``!`` is written ``\\u003c`` (the same string to JSON.parse): only ``</`` (an end
    tag) and ``<!`` (``<!--``) change how HTML parses a script element, so no text in the data can close the
    element, and the rows of a table's HTML stay short; NaN and infinities are refused (JSON has none:
    encode such arrays as binary, see plots.py).
    """
    text = _TAG_OPEN.sub(r"\\u003c", json.dumps(data, separators=(",", ":"), allow_nan=False, ensure_ascii=False))
    return f'<script type="application/json"{attributes(id=element_id)}>{text}</script>'
