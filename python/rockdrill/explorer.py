"""The explorer page: the drill in a web browser (the core compiled to WebAssembly, run in a Web
Worker). Its static site is built from `web/` by `make setup` and carried in this package
(`explorer_site/`, as the FMU binary is); `write_site` adds the built-in sets this package ships,
`serve` shows it on 127.0.0.1."""

from __future__ import annotations

import json
import shutil
import threading
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path

from .errors import ParameterError
from .params import builtin_names

SITE = "explorer_site"
_FILES = ("index.html", "app.js", "worker.js", "app.css", "rockdrill_wasm_bg.wasm")


class ExplorerSiteMissing(RuntimeError):
    """The explorer's site has not been built into the package."""


def site_dir() -> Path:
    path = Path(__file__).parent / SITE
    if not all((path / f).is_file() for f in _FILES):
        raise ExplorerSiteMissing(f"the explorer's site {path} is not built: run `make setup` (it builds crates/rockdrill-wasm and web/)")
    return path


def builtin_sets() -> dict[str, str]:
    """The built-in sets as the page reads them: name -> TOML text."""
    data = resources.files("rockdrill.data")
    return {n: (data / f"{n}.toml").read_text(encoding="utf-8") for n in builtin_names()}


def write_site(out: str | Path) -> list[Path]:
    """The static site in `out` (made if missing): the page, its scripts, the core's WebAssembly
    and `sets.json`. Any static web server can serve it; nothing is fetched from elsewhere."""
    src = site_dir()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError("--build", str(out), "is a file: give a folder for the site")
    try:
        out.mkdir(parents=True, exist_ok=True)
        written = [Path(shutil.copyfile(src / f, out / f)) for f in _FILES]
        sets = out / "sets.json"
        sets.write_text(json.dumps(builtin_sets()), encoding="utf-8")
    except OSError as e:
        raise ParameterError("--build", str(out), f"cannot be written: {e.strerror or e}") from None
    return written + [sets]


class _Handler(SimpleHTTPRequestHandler):
    """Static files with the types a module worker and WebAssembly need, not cached (a rebuilt
    site shows at the next load), and no request log on the terminal."""

    extensions_map = {**SimpleHTTPRequestHandler.extensions_map, ".js": "text/javascript", ".wasm": "application/wasm",
                      ".json": "application/json"}

    def end_headers(self) -> None:
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def log_message(self, format: str, *args) -> None:  # noqa: A002 - the base class's name
        pass


def server(site: str | Path, port: int = 0) -> ThreadingHTTPServer:
    """An HTTP server of `site` on 127.0.0.1:`port` (0: a free port), not yet serving."""
    try:
        return ThreadingHTTPServer(("127.0.0.1", port), partial(_Handler, directory=str(site)))
    except OverflowError:
        raise ParameterError("--port", port, "must be in 0..65535") from None
    except OSError as e:
        raise ParameterError("--port", port, f"cannot be listened on at 127.0.0.1: {e.strerror or e}") from None


def serve_in_background(site: str | Path, port: int = 0) -> tuple[ThreadingHTTPServer, str]:
    """`server` answering in a daemon thread (for tests and scripts): (server, its URL)."""
    httpd = server(site, port)
    threading.Thread(target=httpd.serve_forever, name="rockdrill-explorer", daemon=True).start()
    return httpd, f"http://127.0.0.1:{httpd.server_address[1]}/"
