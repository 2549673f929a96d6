"""The CLI run in the test's own process (for the tests that look at its output line by line)."""


def cli(capsys, *args):
    """Runs `rockdrill ARGS` in this process: (exit code, stdout, stderr)."""
    from rockdrill.cli import main

    try:
        main([str(a) for a in args])
        code = 0
    except SystemExit as e:
        code = e.code or 0
    out, err = capsys.readouterr()
    return code, out, err
