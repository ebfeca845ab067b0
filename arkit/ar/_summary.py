"""``Summary``: the table object that ``ARFit.summary()`` and ``VARFit.summary()`` return.

Like statsmodels' ``Summary``: a title, a block of ``key: value`` facts and
tables (coefficients with standard errors, the criteria by order), rendered as
text (``as_text``, ``str``) or HTML (``as_html``, ``_repr_html_`` in Jupyter).
It is also a ``str`` holding the text, so that code which printed, searched or
split the former plain-string summary keeps working.
"""

from __future__ import annotations

import html

import pandas as pd

__all__ = ["Summary"]


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


class Summary(str):
    """A fit summary: ``title``, ``info`` (ordered facts) and named ``tables`` (DataFrames).

    Examples
    --------
    >>> import pandas as pd
    >>> s = Summary.build("AR(1) fit by burg", {"nobs": 100, "sigma2": 0.98},
    ...                   {"coefficients": pd.DataFrame({"coef": [0.5]}, index=["ar.L1"])})
    >>> print(s.as_text().splitlines()[0])
    AR(1) fit by burg
    >>> "<table" in s.as_html() and "0.98" in s._repr_html_()
    True
    """

    title: str
    info: dict
    tables: dict

    @classmethod
    def build(cls, title: str, info: dict, tables: dict[str, pd.DataFrame],
              notes: tuple[str, ...] = ()) -> "Summary":
        text = cls._text(title, info, tables, notes)
        obj = super().__new__(cls, text)
        obj.title, obj.info, obj.tables, obj.notes = title, dict(info), dict(tables), tuple(notes)
        return obj

    @staticmethod
    def _text(title: str, info: dict, tables: dict, notes) -> str:
        lines = [title, "=" * max(len(title), 20)]
        keys = list(info)
        width = max((len(k) for k in keys), default=0)
        for k in keys:
            lines.append(f"  {k:<{width}}  {_fmt(info[k])}")
        for name, table in tables.items():
            lines += ["", name, "-" * len(name),
                      table.to_string(float_format=lambda v: f"{v:.6g}")]
        for note in notes:
            lines += ["", note]
        return "\n".join(lines)

    def as_text(self) -> str:
        """The summary as plain text."""
        return str.__str__(self)

    def as_html(self) -> str:
        """The summary as an HTML fragment (a facts table, then each table)."""
        rows = "".join(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th>"
                       f"<td style='text-align:left'>{html.escape(_fmt(v))}</td></tr>" for k, v in self.info.items())
        parts = [f"<div class='arkit-summary'><h4>{html.escape(self.title)}</h4>",
                 f"<table class='arkit-info'>{rows}</table>"]
        for name, table in self.tables.items():
            parts.append(f"<h5>{html.escape(name)}</h5>")
            parts.append(table.to_html(float_format=lambda v: f"{v:.6g}", border=0))
        for note in self.notes:
            parts.append(f"<p>{html.escape(note)}</p>")
        parts.append("</div>")
        return "".join(parts)

    def _repr_html_(self) -> str:
        return self.as_html()

    def __repr__(self) -> str:
        return self.as_text()
