"""Every tutorial runs (as `make docs` runs it) and draws its figures, so that none goes stale."""

import runpy
from pathlib import Path

import pytest

TUTORIALS = sorted((Path(__file__).parents[1] / "tutorials").glob("plot_*.py"))


def test_there_are_the_tutorials_the_docs_promise():
    assert len(TUTORIALS) >= 5


@pytest.mark.parametrize("script", TUTORIALS, ids=lambda p: p.stem)
def test_tutorial_runs_and_draws_its_figures(script, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if "fmu" in script.name:
        pytest.importorskip("fmpy")
    if "dask" in script.name:
        pytest.importorskip("distributed")
    monkeypatch.chdir(tmp_path)  # a tutorial writes its files into the folder it runs in
    plt.close("all")
    runpy.run_path(str(script), run_name="__main__")
    try:
        assert plt.get_fignums(), f"{script.name} drew no figure"
        for n in plt.get_fignums():
            assert plt.figure(n).axes, f"{script.name}: figure {n} is empty"
    finally:
        plt.close("all")
