"""MkDocs hooks: the tables a page declares once in the code are generated at build time.

A page asks for a table with a marker on a line of its own:
  <!-- rockdrill:parameter-table -->   the reference set's parameters (rockdrill params --markdown)
  <!-- rockdrill:output-table -->      every output and energy term (rockdrill outputs --markdown)
  <!-- rockdrill:cli -->               every command's --help, from the Typer application
(Written here rather than with a macros plugin: three substitutions need no template language.)"""

import io
from contextlib import redirect_stdout


def _parameter_table() -> str:
    import rockdrill as rd

    return rd.load_params("reference").markdown()


def _output_table() -> str:
    from rockdrill.outputs import markdown

    return markdown()


def _help(args: list[str]) -> str:
    from rockdrill.cli import app

    out = io.StringIO()
    with redirect_stdout(out):
        try:
            app(args=[*args, "--help"], prog_name="rockdrill", standalone_mode=False)
        except SystemExit:
            pass
    return out.getvalue().rstrip()


def _cli() -> str:
    import typer

    from rockdrill.cli import app

    group = typer.main.get_command(app)
    parts = ["```text", _help([]), "```", ""]
    for name in group.list_commands(None):
        parts += [f"## `rockdrill {name}`", "", "```text", _help([name]), "```", ""]
    return "\n".join(parts)


MARKERS = {
    "<!-- rockdrill:parameter-table -->": _parameter_table,
    "<!-- rockdrill:output-table -->": _output_table,
    "<!-- rockdrill:cli -->": _cli,
}


def expand(markdown: str) -> str:
    """The page with each marker replaced by its generated table."""
    for marker, make in MARKERS.items():
        if marker in markdown:
            markdown = markdown.replace(marker, make())
    return markdown


def on_page_markdown(markdown, page, config, files):
    return expand(markdown)
