"""Fixtures of the web view's tests: a built office world, a live server, headless Chromium.

The browser tests need Debian's ``chromium`` and ``chromium-driver`` (``make browser``)
and the ``selenium`` package; when one is missing they fail, saying what to install.
"""

from __future__ import annotations

import shutil
import threading
from pathlib import Path

import pytest

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser")
CHROMEDRIVER_CANDIDATES = ("/usr/bin/chromedriver",)


def _first(paths, name):
    for p in paths:
        if Path(p).is_file():
            return p
    return shutil.which(name)


@pytest.fixture(scope="session")
def office_template(tmp_path_factory) -> Path:
    """The bundled office example, built once per test session (copied per test)."""
    from semmap.cli_mapping import init_example

    path = tmp_path_factory.mktemp("template") / "office"
    init_example(path, "office")
    (path / ".lock").unlink(missing_ok=True)
    return path


@pytest.fixture
def office(office_template, tmp_path) -> Path:
    """A fresh copy of the built office world in this test's tmp_path."""
    dst = tmp_path / "world"
    shutil.copytree(office_template, dst)
    return dst


class LiveServer:
    """A :class:`semmap.web.WebServer` running on a thread, on a free port."""

    def __init__(self, world: Path, allow_prolog: bool = False):
        from semmap.web import make_server

        self.world = world
        self.server = make_server(world, port=0, allow_prolog=allow_prolog)
        self.url = self.server.url
        self.token = self.server.token
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()

    def stop(self) -> None:
        self.server.shutdown()
        self.thread.join(timeout=10)
        self.server.close()


@pytest.fixture
def live(office):
    server = LiveServer(office)
    yield server
    server.stop()


@pytest.fixture
def live_prolog(office):
    server = LiveServer(office, allow_prolog=True)
    yield server
    server.stop()


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    """Headless Chromium driven by selenium, one for the session."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.fail("the browser tests need selenium: `.venv/bin/pip install selenium` "
                    "(it is in the test extras: `pip install -e '.[test]'`)")
    chromium = _first(CHROMIUM_CANDIDATES, "chromium")
    driver_path = _first(CHROMEDRIVER_CANDIDATES, "chromedriver")
    if not chromium or not driver_path:
        pytest.fail("the browser tests need Chromium and ChromeDriver: run `make browser` "
                    "(apt-get install chromium chromium-driver); "
                    f"found chromium={chromium}, chromedriver={driver_path}")
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-dev-shm-usage", "--window-size=1400,900",
                f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}"):
        opts.add_argument(arg)
    drv = webdriver.Chrome(service=Service(executable_path=driver_path), options=opts)
    drv.set_page_load_timeout(30)
    yield drv
    drv.quit()


@pytest.fixture
def page(browser, live):
    """The page of a fresh office world, loaded and drawn."""
    open_page(browser, live.url)
    return browser


def open_page(browser, url: str):
    from selenium.webdriver.support.ui import WebDriverWait

    browser.get(url)
    WebDriverWait(browser, 20).until(
        lambda d: d.execute_script("return document.body.dataset.ready === 'true'"))
    return browser
