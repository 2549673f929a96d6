"""`rockdrill explore`: the explorer page in a browser, or its static site written out."""

import tempfile
import webbrowser
from pathlib import Path
from typing import Optional

import typer

from ..errors import ParameterError
from .app import app
from .main import FAILED, fail


@app.command()
def explore(
    port: int = typer.Option(8765, "--port", help="Port on 127.0.0.1 to serve the page on (0: any free port)."),
    no_browser: bool = typer.Option(False, "--no-browser", help="Serve without opening a browser."),
    build: Optional[Path] = typer.Option(None, "--build", help="Write the static site to this folder (for any static web server) instead of serving it."),
) -> None:
    """Explore a drill in the web browser: change parameters, run, compare, share the link."""
    from ..explorer import ExplorerSiteMissing, server, write_site

    if build is not None and (port != 8765 or no_browser):
        raise ParameterError("--build", str(build), "writes the site and serves nothing: leave out --port and --no-browser")
    try:
        if build is not None:
            files = write_site(build)
            typer.echo(f"wrote the explorer's static site to {build} ({len(files)} files): serve the folder with any static web server")
            return
        with tempfile.TemporaryDirectory(prefix="rockdrill-explorer-") as site:
            write_site(site)
            httpd = server(site, port)
            url = f"http://127.0.0.1:{httpd.server_address[1]}/"
            typer.echo(f"the explorer is at {url} (Ctrl-C stops it)")
            if not no_browser and not webbrowser.open(url):
                typer.echo("no browser could be opened here: open the address above in one", err=True)
            try:
                httpd.serve_forever()
            except KeyboardInterrupt:
                typer.echo("stopped", err=True)
            finally:
                httpd.server_close()
    except ExplorerSiteMissing as e:
        fail(e, FAILED)

