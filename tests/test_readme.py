"""The README's parameter table is generated from the shipped reference set."""

from pathlib import Path

import rockdrill as rd


def test_readme_parameter_table_is_current():
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    table = readme.split("<!-- parameter-table:start -->\n", 1)[1].split("\n<!-- parameter-table:end -->", 1)[0]
    assert table == rd.load_params("reference").markdown(), "run: rockdrill params --markdown, and paste it"
