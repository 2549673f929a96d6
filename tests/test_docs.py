"""The docs' tables are generated from the declarations, every law page is in the navigation, no
page points outside the repository, and the examples on the pages run."""

import importlib.util
import re
from pathlib import Path

import pytest

import rockdrill as rd

ROOT = Path(__file__).parents[1]
DOCS = ROOT / "docs"


def _hooks():
    spec = importlib.util.spec_from_file_location("docs_hooks", DOCS / "hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_tables_are_generated_from_the_declarations():
    from rockdrill.outputs import markdown

    hooks = _hooks()
    page = "a\n<!-- rockdrill:parameter-table -->\nb\n<!-- rockdrill:output-table -->\n"
    assert hooks.expand(page) == f"a\n{rd.load_params('reference').markdown()}\nb\n{markdown()}\n"
    for marker in ("<!-- rockdrill:parameter-table -->", "<!-- rockdrill:output-table -->"):
        assert any(marker in p.read_text() for p in DOCS.rglob("*.md")), marker


def test_the_cli_reference_holds_every_command():
    import typer

    from rockdrill.cli import app

    text = _hooks().expand("<!-- rockdrill:cli -->")
    commands = typer.main.get_command(app).list_commands(None)
    assert len(commands) > 15
    for name in commands:
        assert f"## `rockdrill {name}`" in text and f"Usage: rockdrill {name}" in text, name


def test_every_page_is_in_the_nav_and_nothing_points_outside_the_repository():
    nav = (ROOT / "mkdocs.yml").read_text()
    pages = [p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md") if "tutorials" not in p.parts]
    for page in pages:
        assert f" {page}" in nav, f"{page} is not in mkdocs.yml's nav"
    for path in [*DOCS.rglob("*.md"), ROOT / "README.md", *(ROOT / "tutorials").glob("*.py")]:
        text = path.read_text()
        assert not re.search(r"\.\./shared|physics-notes|reference-numbers", text), path


def _block(page: str, start: str, end: str) -> str:
    return (DOCS / page).read_text().split(start, 1)[1].split(end, 1)[0]


def test_fmu_example_runs_and_writes_its_plot(tmp_path, monkeypatch, reference):
    pytest.importorskip("fmpy")
    from rockdrill.fmu import export

    code = _block("fmu.md", "<!-- fmu-example:start -->\n```python\n", "```\n<!-- fmu-example:end -->")
    assert len(code.strip().splitlines()) <= 5
    export(reference, tmp_path / "drill.fmu")
    monkeypatch.chdir(tmp_path)
    import matplotlib

    matplotlib.use("Agg")
    exec(compile(code, "docs/fmu.md", "exec"), {})
    assert (tmp_path / "fmu.png").stat().st_size > 10_000


def test_three_line_drill_loads(tmp_path):
    block = _block("getting-started.md", "**Writing a new drill**", "```\n\n").split("```toml\n", 1)[1]
    assert block.count("\n") == 3, "three lines"
    f = tmp_path / "longer-stroke.toml"
    f.write_text(block)
    p = rd.load_params(f)
    ref = rd.load_params("reference")
    assert p.name == "longer-stroke" and p["S_R"] == 0.0305 and p["P_H"] == 7e6
    assert p.entries["return_signal_position_m"].provenance == "user"
    assert sorted(n for n in ref if p[n] != ref[n]) == ["hp_precharge_Pa", "return_signal_position_m"]


def test_readme_is_a_front_page():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 250
    for needed in ("make demo", "make test", "docs/"):
        assert needed in readme, needed


def test_the_site_builds_with_warnings_as_errors(tmp_path):
    """`mkdocs build --strict` on a copy of the sources (links, anchors, the API from the
    docstrings, the generated tables), the tutorials shown but not run: test_tutorials runs them."""
    pytest.importorskip("mkdocs_gallery")
    import os
    import shutil
    import subprocess
    import sys

    for name in ("mkdocs.yml", "CHANGELOG.md"):
        shutil.copy(ROOT / name, tmp_path / name)
    shutil.copytree(DOCS, tmp_path / "docs", ignore=shutil.ignore_patterns("tutorials"))
    for name in ("tutorials", "python"):
        (tmp_path / name).symlink_to(ROOT / name)
    env = {**os.environ, "ROCKDRILL_DOCS_RUN_TUTORIALS": "false", "NO_MKDOCS_2_WARNING": "1", "MPLBACKEND": "Agg"}
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(tmp_path / "site")],
                         cwd=tmp_path, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-3000:]
    for page in ("index.html", "model/fluid/index.html", "reference/cli/index.html", "reference/api/index.html",
                 "tutorials/plot_1_paper_sr_study/index.html", "parameters/index.html", "outputs/index.html"):
        assert (tmp_path / "site" / page).stat().st_size > 5_000, page
    api = (tmp_path / "site" / "reference" / "api" / "index.html").read_text()
    assert "rockdrill.simulation.simulate" in api and "rockdrill.studies.sweep.sweep" in api
