"""``maglev dashboard`` -> ``app.main.serve``: the server starts, serves the viser client, stops."""

from __future__ import annotations

import re
import threading
import urllib.request

from app.browser import wait_until
from app.main import serve
from maglev.cli import build_parser


def test_serve_prints_its_address_serves_the_page_and_stops(capsys):
    stop = threading.Event()
    th = threading.Thread(target=serve, kwargs={"host": "127.0.0.1", "port": 0, "stop": stop}, daemon=True)
    th.start()
    seen = []

    def printed():
        seen.append(capsys.readouterr().out)
        return re.search(r"Maglev Studio dashboard: http://127\.0\.0\.1:(\d+)", "".join(seen))

    assert wait_until(printed, 30)
    port = int(printed().group(1))
    html = urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10).read().decode("utf-8", "replace")
    assert "<html" in html.lower()
    stop.set()
    th.join(15)
    assert not th.is_alive()


def test_cli_dashboard_defaults_to_port_8080_on_all_interfaces():
    args = build_parser().parse_args(["dashboard"])
    assert (args.host, args.port) == ("0.0.0.0", 8080)
    args = build_parser().parse_args(["dashboard", "--host", "127.0.0.1", "--port", "9001"])
    assert (args.host, args.port) == ("127.0.0.1", 9001)
