"""OrbitResult's HTML repr for Jupyter (kinkmap/solvers/point.py): a small table of the
method and its options, regime, omega, period, s_kink and the method's summary fields,
with the registry's units, every cell escaped; the text repr stays the dataclass's."""

from __future__ import annotations

import math
import re

import pytest

import kinkmap
from kinkmap.solvers import OrbitResult

SUMMARY = {"exact": "rel_error", "rk4": "rk4_status", "ebm": "ebm_status"}   # written out


def _rows(html: str) -> dict[str, tuple[str, str]]:
    """{field: (value, units)} of the table."""
    return {name: (value, units) for name, value, units in re.findall(
        r"<tr><th[^>]*>([^<]*)</th><td[^>]*>([^<]*)</td><td[^>]*>([^<]*)</td></tr>", html)}


@pytest.mark.parametrize("method", ["exact", "rk4", "ebm"])
def test_html_repr_has_the_fields_with_units(method):
    res = kinkmap.orbit(0.8, 1e-5, c=0.01, method=method)
    html = res._repr_html_()
    assert html.startswith("<table") and html.endswith("</table>")
    rows = _rows(html)
    assert list(rows) == ["method", "regime", "omega", "period", "s_kink", SUMMARY[method]]
    assert rows["method"][0].startswith(method)
    assert rows["regime"] == ("oscillation", "")
    assert rows["omega"] == (f"{res.omega:.10g}", "1/l")
    assert rows["period"][1] == "l" and rows["s_kink"] == ("nan", "l")
    assert rows[SUMMARY[method]][0] == str(getattr(res, SUMMARY[method])) or \
        math.isclose(float(rows[SUMMARY[method]][0]), getattr(res, SUMMARY[method]),
                     rel_tol=1e-9)
    assert repr(res).startswith("OrbitResult(regime='oscillation', omega=")   # text repr kept


def test_html_repr_escapes_every_cell():
    res = OrbitResult(regime="<b>kink</b>", omega=math.nan, period=math.nan, s_kink=0.5,
                      kappa_max=1.0, kappa_min=0.0, method="ebm",
                      options={"variant": "a&b<script>"}, ebm_status="<i>")
    html = res._repr_html_()
    assert "<b>" not in html and "<script>" not in html and "<i>" not in html
    assert "&lt;b&gt;kink&lt;/b&gt;" in html and "a&amp;b&lt;script&gt;" in html
    assert _rows(html)["ebm_status"] == ("&lt;i&gt;", "")
    # a method this kinkmap does not know: the common fields only
    other = OrbitResult("kink", math.nan, math.nan, 0.5, 1.0, 0.0, method="mine")
    assert list(_rows(other._repr_html_())) == ["method", "regime", "omega", "period", "s_kink"]
