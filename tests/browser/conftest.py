"""Fixtures for the end-to-end tests: Debian's chromium driven by playwright, one dashboard per module."""

from __future__ import annotations

import pytest

from tests.support import browser as B


@pytest.fixture(scope="session")
def playwright_driver():
    sync_api = pytest.importorskip("playwright.sync_api", reason="pip install playwright (the [test] extra)")
    with sync_api.sync_playwright() as p:
        yield p


@pytest.fixture(scope="session")
def chromium(playwright_driver):
    browser = B.launch(playwright_driver)
    yield browser
    browser.close()


@pytest.fixture(scope="module")
def dashboard():
    """A dashboard server on a free port (shared by the tests of one module)."""
    with B.running_dashboard() as dash:
        yield dash


@pytest.fixture(scope="module")
def url(dashboard):
    return f"http://127.0.0.1:{dashboard.port}"


@pytest.fixture
def page(chromium, url):
    """A fresh browser tab (a new client: its own state) with the dashboard loaded."""
    pg = B.open_dashboard(chromium, url)
    yield pg
    pg.close()
