"""The entry point and its exit codes: bad input 2, a failed simulation or study 1, each one line."""

import sys
from typing import List, Optional

import typer

from ..errors import ParameterError, SimulationError, StudyError
from .app import app
from .options import OptionValueError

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


def _reader_left() -> None:
    """`rockdrill outputs | head`: the reader has what it wanted; nothing more to say, exit 0."""
    import os

    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.__stdout__.fileno())
    sys.exit(0)


def _internal_error(e: Exception) -> None:
    """A bug: one line, and the way to see its traceback."""
    import os

    if os.environ.get("ROCKDRILL_TRACEBACK"):
        raise e
    typer.echo(f"error: internal error {type(e).__name__}: {_one_line(e)[:300]} "
               "(a bug; ROCKDRILL_TRACEBACK=1 shows where)", err=True)
    sys.exit(FAILED)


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
        sys.stdout.flush()  # a reader that left shows here, as a BrokenPipeError, not at exit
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
    except (ParameterError, OptionValueError) as e:
        typer.echo(f"error: {_one_line(e)}", err=True)
        sys.exit(BAD_INPUT)
    except (SimulationError, StudyError) as e:
        typer.echo(f"error: {_one_line(e)}", err=True)
        sys.exit(FAILED)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except ModuleNotFoundError as e:  # an optional part not installed: name the extra (rockdrill.extras)
        from ..extras import missing_extra

        message = missing_extra(e)
        if message is None:
            _internal_error(e)
        typer.echo(f"error: {message}", err=True)
        sys.exit(BAD_INPUT)
    except BrokenPipeError:  # the reader left (`rockdrill outputs | head`): it has what it wanted
        _reader_left()
    except SystemExit as e:
        # click answers a reader that left with exit 1, its stdout wrapped to stay quiet
        if e.code == 1 and type(sys.stdout).__name__ == "PacifyFlushWrapper":
            _reader_left()
        raise
    except Exception as e:  # noqa: BLE001 - a bug, but the user gets one line and the way to see more
        _internal_error(e)
    if isinstance(code, int) and code:
        sys.exit(code)

