"""The outputs as the core declares them: each display factor is its units' conversion, keys are
unique, and what a run reports is what the declaration lists."""

from pathlib import Path

import pytest

from rockdrill.outputs import blow_fields, energy_terms, series_columns, summary_metrics
from rockdrill.result import METRIC_KEYS, METRIC_NAMES
from rockdrill.units import registry


@pytest.mark.parametrize("outputs", [summary_metrics(), blow_fields(), series_columns()], ids=["summary", "blow", "series"])
def test_each_display_factor_is_the_unit_conversion(outputs):
    ureg = registry()
    for o in outputs:
        if o.unit and o.display_unit:
            assert o.factor == pytest.approx(ureg.Quantity(1.0, o.unit).to(o.display_unit).magnitude, rel=1e-12), o.key
        else:
            assert o.factor == 1.0 and o.unit == o.display_unit, o.key
    assert len({o.key for o in outputs}) == len(outputs) and len({o.name for o in outputs}) == len(outputs)


def test_a_run_reports_what_is_declared(reference_run):
    m = reference_run.metrics()
    assert set(METRIC_KEYS) <= set(METRIC_NAMES) <= set(m)
    assert {o.key for o in summary_metrics()} <= set(m)
    # the keys that say how the run went are each named on the docs' Outputs page, after its table
    page = (Path(__file__).parents[1] / "docs" / "outputs.md").read_text()
    after_table = page.split("<!-- rockdrill:output-table -->")[1].split("\n## ")[0]
    for key in set(m) - {o.key for o in summary_metrics()}:
        assert f"`{key}`" in after_table, key
    assert list(reference_run.blows.columns) == [o.key for o in blow_fields()] + ["steady"]
    assert list(reference_run.series.columns[-len(series_columns()):]) == [o.key for o in series_columns()]
    audit = reference_run.audit
    assert list(audit.losses) == [n for n, kind, _ in energy_terms() if kind == "loss"]
    assert [n for n, kind, _ in energy_terms() if kind == "storage"] == list(audit.storage)[:1]
    # the efficiency is a fraction however the table shows it (the JSON contract)
    assert 0 < m["efficiency"] < 1
