"""A session reaches the live viewer from its first run on, and its footer-less file makes no noise.

The viewer's part (rerun's web viewer drawing the runs whoever connects first) is the browser test
tests/browser/test_rerun_viewer_browser.py; here the server side: what a session sends, and when.
"""

from __future__ import annotations

import os
import subprocess
import sys

from app.rerun_session import SessionLog
from maglev.models.lift import LiftParams
from maglev.recording import read_recording
from maglev.recording.live import serve_viewer
from maglev.studies import lift


def test_a_session_streams_to_the_viewer_from_its_first_run(tmp_path):
    viewer = serve_viewer(grpc_port=0, web_port=0, memory_limit="32MiB")
    log = SessionLog(viewer, 7, folder=str(tmp_path))
    try:
        f = log.recording.file
        assert not f.live and len(f.segments) == 1  # connected, no run: nothing for the viewer yet
        first_segment = f.segments[0][0]
        p = LiftParams()
        sol = lift.periodic_solution(p, 1.0, harmonics=3)
        log.log("lift-check", sol, lift.time_simulation(p, sol.f, periods=5))
        log.wait()
        assert f.live and log.runs == 1
        # the name-only segment gave way to one streamed to the viewer too; the file still has the whole run
        assert [seg for seg, _ in f.segments] != [first_segment] and not first_segment.exists()
        ents = read_recording(log.export())
        assert "/runs/0/info/run" in ents and "/session/runs" in ents
        assert f.written() == sum(seg.stat().st_size for seg, _ in f.segments)
    finally:
        log.close()
        viewer.close()


def test_footerless_session_files_print_no_rerun_warning(tmp_path):
    """rerun warns at every footer-less file (one per browser): that message's source is quietened, unless the
    user's RUST_LOG names it."""
    code = ("import maglev.recording, rerun as rr\n"
            "rec = rr.RecordingStream('t', recording_id='r', send_properties=False)\n"
            f"rec.set_sinks(rr.FileSink({str(tmp_path / 'a.rrd')!r}, write_footer=False))\n"
            "rec.log('x', rr.TextLog('hello')); rec.flush(); rec.disconnect()\n")
    env = {k: v for k, v in os.environ.items() if k != "RUST_LOG"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "write_footer" not in out.stderr
    # a user's own RUST_LOG naming the source is left alone: the warning is back
    env["RUST_LOG"] = "re_log_encoding=warn"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert "write_footer" in out.stderr
