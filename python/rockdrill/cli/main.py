"""The entry point and its exit codes: bad input 2, a failed simulation or study 1, each one line."""

import sys
from typing import List, Optional

import typer

from ..errors import ParameterError, SimulationError, StudyError
from .app import app

BAD_INPUT = 2
FAILED = 1


def fail(e: Exception, code: int) -> None:
    typer.echo(f"error: {_one_line(e)}", err=True)
    raise typer.Exit(code)


def _click_exceptions():
    """Click's exceptions as typer raises them (recent typer carries its own copy of click)."""
    try:
        from typer._click import exceptions
    except ImportError:
        from click import exceptions
    return exceptions


def _one_line(text: str) -> str:
    """One line of plain characters, whatever a file or the user put in the text (no line
    breaks, no terminal escapes)."""
    from ..errors import printable

    return printable(" ".join(str(text).split()))


def main(argv: Optional[List[str]] = None) -> None:
    """The entry point: every command's bad input (a bad value, and a usage error such as a missing
    option) ends here as one line and exit code 2, a failed simulation or study as one line and exit
    code 1. An unexpected exception is a bug: one line too, its traceback with ROCKDRILL_TRACEBACK=1."""
    import os

    import warnings

    click = _click_exceptions()
    try:
        with warnings.catch_warnings():
            if not os.environ.get("ROCKDRILL_TRACEBACK"):
                # a library's warning (numpy's overflow on a damaged recording, say) is not ours to
                # print: what matters ends in a warning line of ours or in the one error line
                warnings.simplefilter("ignore")
            code = app(args=argv, prog_name="rockdrill", standalone_mode=False)
    except click.NoArgsIsHelpError as e:
        typer.echo(e.ctx.get_help())
        sys.exit(0)
    except click.UsageError as e:
        command = e.ctx.command_path if e.ctx is not None else "rockdrill"
        typer.echo(f"error: {_one_line(e.format_message())} (see `{command} --help`)", err=True)
        sys.exit(BAD_INPUT)
    except click.ClickException as e:
        typer.echo(f"error: {_one_line(e.format_message())}", err=True)
        sys.exit(e.exit_code)
    except typer.Abort:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except ParameterError as e:
        typer.echo(f"error: {_one_line(e)}", err=True)
        sys.exit(BAD_INPUT)
    except (SimulationError, StudyError) as e:
        typer.echo(f"error: {_one_line(e)}", err=True)
        sys.exit(FAILED)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except BrokenPipeError:  # the reader left (`rockdrill params | head`): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
    except Exception as e:  # noqa: BLE001 - a bug, but the user gets one line and the way to see more
        if os.environ.get("ROCKDRILL_TRACEBACK"):
            raise
        typer.echo(f"error: internal error {type(e).__name__}: {_one_line(e)[:300]} "
                   "(a bug; ROCKDRILL_TRACEBACK=1 shows where)", err=True)
        sys.exit(FAILED)
    if isinstance(code, int) and code:
        sys.exit(code)

