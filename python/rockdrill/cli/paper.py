"""`rockdrill paper`: every study of the paper on a parameter set, with a report."""

import json

import typer

from .app import app
from .options import (DesignDuration, ExecutorName, JsonOutput, PoolWorkers, Progress, Sets, StopAtSteady, check_options,
                      load_with, open_executor, out_option, writing)


@app.command()
def paper(
    params: str = typer.Argument("paper-calibrated", help="The parameter set to run the paper's studies on: a built-in name or a TOML file."),
    set_: Sets = [],
    out: out_option("Folder for the report (report.md or report.html, report.json) and its figures (PNG).") = None,
    html: bool = typer.Option(False, "--html", help="Write the report as HTML (report.html) instead of Markdown."),
    duration: DesignDuration = 3.0,
    stop_at_steady: StopAtSteady = True,
    json_out: JsonOutput = False,
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    progress: Progress = True,
) -> None:
    """The paper's studies on a set: the S_R study beside the paper's table, the HP pre-charge
    study (6, 7, 8 MPa), the drill as built against the improved design, and the paper's
    statements on the cycle (rebound, secondary impact, the signal chamber), each checked."""
    from ..errors import ParameterError
    from ..files import check_writable_dir
    from ..studies import paper as studies

    p = load_with(params, set_)
    options = {"duration": duration, "stop_at_steady": stop_at_steady}
    check_options(p, options)
    if html and out is None:
        raise ParameterError("--html", True, "goes with --out (the report is written there)")
    if out is not None:
        check_writable_dir(out)
    ex = open_executor(executor, workers, None)
    try:
        st = studies.run(p, ex, options, progress=progress and not json_out)
    finally:
        ex.close()
    if out is not None:
        from ..studies import paper_report

        with writing("--out", out):
            paper_report.write(st, out, html=html)
    if json_out:
        typer.echo(json.dumps(st.to_dict(), default=str))
        return
    from ..studies.paper_report import markdown

    typer.echo(markdown(st).split("\n## The paper's statements")[0].rstrip())
    typer.echo("\nthe paper's statements:")
    for c in st.checks:
        mark = {True: "holds", False: "DOES NOT HOLD", None: "shown"}[c["holds"]]
        typer.echo(f"  [{mark}] {c['check']}: {c['model']} (paper: {c['paper']})")
    if out is not None:
        typer.echo(f"report written to {out}")
