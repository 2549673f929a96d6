"""How a parameter set, a simulation's result and a study show themselves: a short `repr` for a
terminal, an HTML table for Jupyter (`_repr_html_`). The labels, units and formats are the
declarations' (rockdrill.outputs, rockdrill.params)."""

from __future__ import annotations

from collections import Counter
from html import escape

# the metrics a study's table and a result's header show first
HEADLINE = ("impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "stroke_mm")


def _metric(key: str):
    from .outputs import by_key, summary_metrics

    return by_key(summary_metrics()).get(key)


def _shown(key: str, value) -> str:
    o = _metric(key)
    if value is None or o is None:
        return "n/a" if value is None else str(value)
    return o.shown(value)


def _table(header: list[str], rows: list[list[str]], caption: str) -> str:
    head = "".join(f"<th style='text-align:left'>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td style='text-align:left'>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><caption style='text-align:left'>{caption}</caption><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def parameter_set_repr(p) -> str:
    counts = Counter(e.provenance for e in p.entries.values())
    kinds = ", ".join(f"{k} {n}" for k, n in sorted(counts.items()))
    return f"<ParameterSet {p.name!r}: {len(p.entries)} parameters ({kinds})>"


def parameter_set_html(p) -> str:
    rows = []
    for _, r in p.table().iterrows():
        value = r["value"] if isinstance(r["value"], str) else f"{r['value']:.6g}"
        rows.append([f"<code>{escape(r['name'])}</code>", escape(r["symbol"] or ""), escape(value), escape(r["unit"] or ""),
                     escape(r["provenance"]), f"<span title='{escape(r['note'], quote=True)}'>{escape(r['description'])}</span>"])
    caption = f"{escape(parameter_set_repr(p))} {escape(p.title)}"
    return _table(["name", "symbol", "value", "unit", "provenance", "meaning (hover: note)"], rows, caption)


def result_repr(r) -> str:
    m = r.metrics()
    state = f"steady (period {m['period']})" if m["steady_state"] else "NOT steady"
    head = ", ".join(f"{_metric(k).label} {_shown(k, m[k])} {_metric(k).display_unit}" for k in HEADLINE[:3])
    return f"<Result {r.params.name!r}: {m['blows']} blows in {m['simulated_s']:.3g} s, {state}; {head}>"


def result_html(r) -> str:
    from .outputs import summary_metrics

    m = r.metrics()
    rows = [[escape(o.label), escape(_shown(o.key, m.get(o.key))), escape(o.display_unit or "-"), f"<code>{o.key}</code>"]
            for o in summary_metrics()]
    rows.append(["energy balance error", f"{m['energy_balance_error']:.1e}", "-", "<code>energy_balance_error</code>"])
    caption = escape(result_repr(r)) + "".join(f"<br>warning: {escape(w)}" for w in m["warnings"])
    return _table(["metric", "value", "unit", "key"], rows, caption)


def _counts(study) -> tuple[int, int, int]:
    from .studies.steadiness import is_steady

    t = study.table
    ok = int((t.status == "ok").sum()) if len(t) else 0
    not_steady = sum(1 for _, row in t.iterrows() if row["status"] == "ok" and not is_steady(row))
    return ok, not_steady, len(t) - ok


def study_repr(study) -> str:
    ok, not_steady, failed = _counts(study)
    over = ", ".join(study.names) or "no parameter"
    return f"<Study over {over}: {len(study.table)} designs ({ok} ok, {not_steady} not steady, {failed} failed)>"


def study_html(study) -> str:
    from .labels import parameter_label
    from .studies.steadiness import NOT_STEADY, is_steady

    shown = [k for k in HEADLINE if k in study.table.columns]
    header = [parameter_label(n) for n in study.names] + [f"{_metric(k).label} [{_metric(k).display_unit}]" for k in shown] + ["status"]
    rows = []
    for _, row in study.table.iterrows():
        cells = [escape(f"{row[n]:g}" if isinstance(row[n], float) else str(row[n])) for n in study.names]
        cells += [escape(_shown(k, row[k])) if row["status"] == "ok" else "" for k in shown]
        status = row["status"] if row["status"] != "ok" or is_steady(row) else f"ok, {NOT_STEADY}"
        cells.append(escape(status if status != "failed" else f"failed: {row['error']}"))
        rows.append(cells)
    return _table(header, rows, escape(study_repr(study)))
