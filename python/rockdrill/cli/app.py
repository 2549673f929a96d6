"""The `rockdrill` Typer application; each command group's module adds its commands to it."""

import typer

from . import coercion  # noqa: F401 - the parameters' values converted without pydantic

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, rich_markup_mode=None,
                  help="Simulate and study hydraulic rock-drill impact mechanisms.")


def _show_version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"rockdrill {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_show_version, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """Simulate and study hydraulic rock-drill impact mechanisms."""
