"""``OrderSelection``: what :func:`arkit.select_order` returns.

A DataFrame of the criterion by order (the table it always was, so that
indexing, plotting and ``.attrs["selected"]`` keep working), with the
statsmodels-like accessors ``.table``, ``.selected``, ``.at_max`` and an HTML
repr that states the chosen orders and flags those at the search maximum.
"""

from __future__ import annotations

import html

import pandas as pd

__all__ = ["OrderSelection"]


class OrderSelection(pd.DataFrame):
    """The criterion by order (index ``order``; a column per method, or per ``(channel, method)``).

    ``.attrs["selected"]`` holds the chosen orders as before; it stays for one
    release, ``.selected`` is the name to use.

    Examples
    --------
    >>> from arkit import ARModel, select_order
    >>> sel = select_order(ARModel([0.5, 0.3], 1.0).simulate(3000, seed=2), max_order=6)
    >>> sel.selected["burg"], sel.at_max["burg"], sel.criterion
    (2, False, 'aic')
    """

    @classmethod
    def of(cls, table: pd.DataFrame) -> "OrderSelection":
        """Wrap a criterion table whose ``attrs`` hold ``selected`` and ``criterion``."""
        out = cls(table)
        out.attrs = dict(table.attrs)
        return out

    @property
    def _constructor(self):
        return pd.DataFrame  # slices and arithmetic give plain DataFrames

    @property
    def table(self) -> pd.DataFrame:
        """The criterion by order as a plain DataFrame."""
        out = pd.DataFrame(self, copy=True)
        out.attrs = dict(self.attrs)
        return out

    @property
    def selected(self) -> dict:
        """Column key (method, or ``(channel, method)``) -> the order at the criterion's minimum."""
        return dict(self.attrs["selected"])

    @property
    def criterion(self) -> str:
        return self.attrs["criterion"]

    @property
    def max_order(self) -> int:
        """The largest order searched."""
        return int(self.index.max())

    @property
    def at_max(self) -> dict:
        """Column key -> whether its chosen order is the search maximum (then try a larger max_order)."""
        M = self.max_order
        return {key: order == M and M > 0 for key, order in self.attrs["selected"].items()}

    def _footer(self) -> str:
        flagged = [k for k, v in self.at_max.items() if v]
        text = f"selected by {self.criterion.upper()} over 0..{self.max_order}: " + ", ".join(
            f"{k}={v}" for k, v in self.selected.items())
        if flagged:
            text += f"; at the search maximum (try a larger max_order): {', '.join(map(str, flagged))}"
        return text

    def __repr__(self) -> str:
        return pd.DataFrame.__repr__(self.table) + "\n" + self._footer()

    def _repr_html_(self) -> str:
        return (f"<p>{html.escape(self._footer())}</p>"
                + self.table.to_html(float_format=lambda v: f"{v:.6g}", max_rows=30, border=0))
