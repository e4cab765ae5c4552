"""``maglev ... record --serve``: the recording streamed to a served web viewer until Ctrl-C."""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from maglev.cli import main
from maglev.recording import read_recording

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_serve_streams_until_ctrl_c_and_still_writes_the_file(tmp_path):
    out = tmp_path / "run.rrd"
    proc = subprocess.Popen([sys.executable, "-m", "maglev", "guideway", "record", "--t-end", "0.6", "--out", str(out),
                             "--serve", "--grpc-port", "0", "--web-port", "0"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        deadline = time.monotonic() + 120
        while url is None and time.monotonic() < deadline:
            line = proc.stderr.readline()
            if not line and proc.poll() is not None:
                break
            if line.startswith("rerun web viewer: "):
                url = line.split()[3]
        assert url is not None, proc.stderr.read()
        with urllib.request.urlopen(url, timeout=30) as page:  # rerun's own viewer page, served offline
            assert page.status == 200 and b"<html" in page.read(4096).lower()
        assert proc.poll() is None  # still serving
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert "/series/gap/gap" in read_recording(out)


def test_serve_on_a_taken_port_is_one_line_and_exit_non_zero(tmp_path, capsys):
    with socket.socket() as held:
        held.bind(("0.0.0.0", 0))
        held.listen()
        port = held.getsockname()[1]
        code = main(["guideway", "record", "--t-end", "0.3", "--out", str(tmp_path / "x.rrd"), "--serve",
                     "--grpc-port", str(port), "--web-port", "0"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0
    assert len(err) == 1 and f"port {port}" in err[0] and "--grpc-port" in err[0]
