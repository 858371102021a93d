"""The real store on loopback: Oxigraph's own server on a free port, in a temporary folder."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

VENV_BIN = Path(sys.executable).parent


def oxigraph_binary() -> str:
    """The oxigraph CLI that `make install` puts beside the venv's python."""
    found = VENV_BIN / "oxigraph"
    if found.exists():
        return str(found)
    other = shutil.which("oxigraph")
    if other is None:
        pytest.fail("the oxigraph server is missing: run `make install` (it installs the oxigraph package)")
    return other


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class OxigraphServer:
    """One `oxigraph serve` process; kill() is kill -9, start() brings it back on the same port and folder."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen | None = None

    def start(self) -> None:
        log = open(self.folder.parent / "oxigraph.log", "ab")
        self.proc = subprocess.Popen([oxigraph_binary(), "serve", "--location", str(self.folder),
                                      "--bind", f"127.0.0.1:{self.port}"], stdout=log, stderr=log)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                req = urllib.request.Request(self.url + "/query", data=b"ASK {}", method="POST",
                                             headers={"Content-Type": "application/sparql-query"})
                urllib.request.urlopen(req, timeout=2).read()
                return
            except OSError:
                if self.proc.poll() is not None:
                    raise RuntimeError(f"oxigraph exited with {self.proc.returncode}")
                time.sleep(0.05)
        raise RuntimeError("oxigraph did not start within 30 s")

    def kill(self) -> None:
        """kill -9: no shutdown, no flush."""
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
            self.proc.wait()

    def update(self, text: str) -> None:
        req = urllib.request.Request(self.url + "/update", data=text.encode(), method="POST",
                                     headers={"Content-Type": "application/sparql-update"})
        urllib.request.urlopen(req, timeout=10).read()


@pytest.fixture
def oxigraph(tmp_path):
    server = OxigraphServer(tmp_path / "store")
    server.start()
    yield server
    server.kill()


def semmap_env() -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    return env
