"""Checks of sec. 4.3.1: the minimum contact pressure, isostatic and closed die."""

from __future__ import annotations

from powdercompact.paper.report.common import EARLY, _no_data, _row, pz_minimum

# -- isostatic and closed die (sec. 4.2, 4.3) ---------------------------------------------------

def _minima(iso, cd) -> list[dict]:
    sec = "4.3.1"
    rows = []
    m_iso = pz_minimum(iso) if iso is not None else None
    m_cd = pz_minimum(cd) if cd is not None else None
    for label, m, value, where, wtol in (("isostatic", m_iso, 1.92, 0.10, 0.03),
                                         ("closed-die", m_cd, None, 0.30, 0.07)):
        run = iso if label == "isostatic" else cd
        if value is not None:
            q, bound = "isostatic min pz_bar/sigma_y", "within 5 % of 1.92"
            if m is None or not m[2]:
                rows.append(_no_data(q, sec, "1.92", bound, _why(run, m, label)))
            else:
                d = m[0] / value - 1
                rows.append(_row(q, sec, "1.92", f"{m[0]:.3f}", f"{d:+.1%}", bound,
                                 bool(abs(d) <= 0.05), value=m[0]))
        else:
            q, bound = "closed-die min pz_bar below isostatic", "13 +- 4 points"
            if m is None or not m[2] or m_iso is None or not m_iso[2]:
                rows.append(_no_data(q, sec, "about 13 % lower", bound,
                                     _why(run, m, label) if m is None or not m[2]
                                     else "no isostatic minimum"))
            else:
                lower = 100 * (1 - m[0] / m_iso[0])
                rows.append(_row(q, sec, "about 13 % lower", f"{lower:.1f} % lower "
                                 f"({m[0]:.3f})", f"{lower - 13:+.1f} points", bound,
                                 bool(abs(lower - 13) <= 4), value=lower))
        q, bound = f"-Ez at {label} min pz_bar", f"{where:g} +- {wtol:g}"
        if m is None or not m[2]:
            rows.append(_no_data(q, sec, f"about {where:g}", bound, _why(run, m, label)))
        else:
            rows.append(_row(q, sec, f"about {where:g}", f"{m[1]:.3f}", f"{m[1] - where:+.3f}",
                             bound, bool(abs(m[1] - where) <= wtol), value=m[1]))
    return rows


def _why(run, m, label) -> str:
    if run is None:
        return f"no {label} run"
    if m is None:
        return f"{label} run has no pz past -Ez = {EARLY:g}"
    return (f"{label} pz_bar does not turn up by the end of the run (smallest, running "
            f"median: {m[0]:.3g} at -Ez = {m[1]:.3g}): no minimum reached")
