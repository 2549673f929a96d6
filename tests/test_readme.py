"""The README's parameter and output tables are generated from their declarations; its examples run."""

from pathlib import Path

import rockdrill as rd


def test_readme_parameter_table_is_current():
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    table = readme.split("<!-- parameter-table:start -->\n", 1)[1].split("\n<!-- parameter-table:end -->", 1)[0]
    assert table == rd.load_params("reference").markdown(), "run: rockdrill params --markdown, and paste it"


def test_readme_output_table_is_current():
    from rockdrill.outputs import markdown

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    table = readme.split("<!-- output-table:start -->\n", 1)[1].split("\n<!-- output-table:end -->", 1)[0]
    assert table == markdown(), "run: rockdrill outputs --markdown, and paste it"


def test_readme_fmu_example_runs_and_writes_its_plot(tmp_path, monkeypatch, reference):
    import pytest

    pytest.importorskip("fmpy")
    from rockdrill.fmu import export

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    code = readme.split("<!-- fmu-example:start -->\n```python\n", 1)[1].split("```\n<!-- fmu-example:end -->", 1)[0]
    assert len(code.strip().splitlines()) <= 5
    export(reference, tmp_path / "drill.fmu")
    monkeypatch.chdir(tmp_path)
    import matplotlib

    matplotlib.use("Agg")
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "fmu.png").stat().st_size > 10_000


def test_readme_three_line_drill_loads(tmp_path):
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = readme.split("**Writing a new drill**", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    assert block.count("\n") == 3, "three lines"
    f = tmp_path / "longer-stroke.toml"
    f.write_text(block)
    p = rd.load_params(f)
    ref = rd.load_params("reference")
    assert p.name == "longer-stroke" and p["S_R"] == 0.0305 and p["P_H"] == 7e6
    assert p.entries["return_signal_position_m"].provenance == "user"
    assert sorted(n for n in ref if p[n] != ref[n]) == ["hp_precharge_Pa", "return_signal_position_m"]
