"""The session recording: runs below /runs/{n}, read back with rerun's reader; the per-browser log."""

from __future__ import annotations

import json
import socket
import types
import warnings

import numpy as np
import pytest

from maglev.models.guideway import GuidewayParams
from maglev.models.lift import LiftParams
from maglev.recording import read_recording
from maglev.recording.live import ViewerPortError, check_memory_limit, serve_viewer
from maglev.recording.session import SessionRecording
from maglev.studies import guideway, lift


@pytest.fixture(scope="module")
def runs():
    """A curve, a solution with its time integration (Study A) and a closed-loop run (Study B)."""
    lp = LiftParams(kd=70.0)
    curve = lift.frequency_response(lp, 0.5, 3.0, harmonics=3, h_check=False, agreement=False)
    sol = curve.points[len(curve.points) // 2]
    sim = lift.time_simulation(lp, float(sol.f), periods=4, initial=sol, harmonics=3)
    gp = GuidewayParams()
    return lp, curve, sol, sim, gp, guideway.simulate(gp, "K1", t_end=0.6)


def _store_ids(data: bytes, tmp_path) -> list[str]:
    from rerun.chunk import RrdReader

    p = tmp_path / "s.rrd"
    p.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return [s.recording_id for s in RrdReader(str(p)).recordings()]


def test_three_runs_read_back_below_runs_0_1_2(runs, tmp_path):
    lp, curve, sol, sim, gp, gsim = runs
    s = SessionRecording("unit session", "unit-session-1", folder=str(tmp_path))
    s.log_lift("lift-curve", "a curve", sol, lp, curve=curve)
    s.log_lift("lift-check", "a check", sol, lp, sim=sim)
    s.log_guideway("guideway-run", "a lift-off", gsim, gp)
    data = s.export()
    ents = read_recording(data)
    # run 0: the curve's numbers and its 2D picture, the picked solution over one time axis
    np.testing.assert_allclose(ents["/runs/0/curve/amplitude1/s"].scalars(), curve.amplitude1[:, 2])
    np.testing.assert_allclose(ents["/runs/0/curve/parameter"].scalars(), curve.values)
    assert "LineStrips2D:strips" in ents["/runs/0/curve2d/s/stable"].static
    t0 = ents["/runs/0/series/displacement/periodic/s"].times["t"]
    y0 = ents["/runs/0/series/displacement/periodic/s"].scalars()
    np.testing.assert_allclose(y0, sol.displacement(t0)[2], atol=1e-9)  # t is stored in ns
    # run 1: the time integration on its own time axis, with the solution overlaid
    e = ents["/runs/1/series/displacement/simulation/s"]
    np.testing.assert_allclose(e.times["t"], sim.t)
    np.testing.assert_allclose(e.scalars(), sim.q[2])
    assert "/runs/1/curve/parameter" not in ents
    # run 2: Study B at full resolution
    g = ents["/runs/2/series/gap/gap"]
    np.testing.assert_allclose(g.times["t"], gsim.t)
    np.testing.assert_allclose(g.scalars(), gsim.gap)
    # parameters with units and origins, per run
    for n, params in ((0, lp), (1, lp), (2, gp)):
        doc = json.loads(str(ents[f"/runs/{n}/info/parameters_json"].static["TextDocument:text"][0]))
        for name, inf in params.info().items():
            assert doc["parameters"][name]["value"] == pytest.approx(getattr(params, name))
            assert doc["parameters"][name]["unit"] == inf.unit and doc["parameters"][name]["origin"] == inf.origin
        assert "| origin |" in str(ents[f"/runs/{n}/info/parameters"].static["TextDocument:text"][0])
    # the run timeline: one log line per run, numbered 0..2
    log = ents["/session/runs"]
    np.testing.assert_array_equal(log.times["run"], [0, 1, 2])
    assert [str(x) for x in log.components["TextLog:text"]] == ["run 0: a curve", "run 1: a check", "run 2: a lift-off"]
    assert _store_ids(data, tmp_path) == ["unit-session-1"]
    s.close()
    assert not s.path.exists()


def test_a_session_layout_opens_on_the_latest_run_and_compares_runs(runs, tmp_path):
    lp, curve, sol, sim, gp, gsim = runs
    s = SessionRecording("layout", "layout-1", folder=str(tmp_path))
    s.log_guideway("guideway-run", "first", gsim, gp)
    s.log_lift("lift-check", "second", sol, lp, sim=sim)
    tabs = s.blueprint().root_container
    latest, compare = tabs.contents[0], tabs.contents[1]
    assert tabs.active_tab is not None
    origins = [str(v.origin) for v in _views(latest)]
    assert origins and all(o.startswith("/runs/1/") for o in origins)
    compared = [str(c) for v in _views(compare) for c in v.contents]
    assert "+ /runs/0/compare/gap" in compared and "+ /runs/1/compare/simulation_s" in compared
    s.close()


def _views(node):
    if hasattr(node, "origin"):
        yield node
        return
    for child in getattr(node, "contents", None) or []:
        yield from _views(child)


def test_the_browser_log_writes_queued_runs_and_two_browsers_get_two_recordings(runs, tmp_path):
    from app.rerun_session import NO_LOG, SessionLog

    lp, curve, sol, sim, gp, gsim = runs
    a, b = SessionLog(None, 1, folder=str(tmp_path)), SessionLog(None, 2, folder=str(tmp_path))
    try:
        assert a.recording_id != b.recording_id and a.recording_id.startswith("maglev-session-")
        req = types.SimpleNamespace(params=lp, fmin=0.5, fmax=3.0, force="taylor3", harmonics=3)
        a.log("lift-curve", types.SimpleNamespace(curve=curve, request=req), sol)
        a.log("lift-check", sol, sim)
        b.log("guideway-run", types.SimpleNamespace(sim=gsim, loop=None, params=gp))
        ea, eb = read_recording(a.export()), read_recording(b.export())
        assert a.runs == 2 and b.runs == 1 and a.failures == b.failures == 0
        assert "/runs/1/series/displacement/simulation/s" in ea and "/runs/1" not in {k[:7] for k in eb}
        np.testing.assert_allclose(eb["/runs/0/series/gap/gap"].scalars(), gsim.gap)
        assert _store_ids(a.export(), tmp_path) == [a.recording_id]
        with pytest.raises(KeyError):
            a.log("no-such-run")
    finally:
        a.close()
        b.close()
    NO_LOG.log("lift-check", sol, sim)  # off: nothing happens


def test_an_unstable_loop_is_logged_as_its_poles(tmp_path):
    from app.rerun_session import SessionLog

    gp = GuidewayParams()
    loop = guideway.closed_loop(gp, np.array([4835.6, 80.0, 900.0, -97.4]))
    assert not loop.stable
    res = types.SimpleNamespace(sim=None, loop=loop, params=gp, request=types.SimpleNamespace(K=None))
    log = SessionLog(None, 3, folder=str(tmp_path))
    try:
        log.log("guideway-run", res)
        ents = read_recording(log.export())
        poles = np.asarray(loop.poles, dtype=complex)
        np.testing.assert_allclose(np.sort(ents["/runs/0/table/Re"].scalars()), np.sort(poles.real))
        assert ents["/runs/0/table/Re"].scalars().max() > 0
        assert "/runs/0/info/parameters" in ents
    finally:
        log.close()


def test_memory_limits_are_checked():
    assert check_memory_limit("256MiB") == "256MiB" and check_memory_limit("10%") == "10%"
    from maglev.errors import ParameterError

    for bad in ("lots", "0MiB", "-5MiB", ""):
        with pytest.raises(ParameterError):
            check_memory_limit(bad)


def test_a_taken_port_is_one_clear_error_and_the_dashboard_starts_without_rerun(capsys):
    from app.main import start_rerun

    with socket.socket() as held:
        held.bind(("0.0.0.0", 0))
        held.listen()
        port = held.getsockname()[1]
        with pytest.raises(ViewerPortError, match=f"port {port} is already in use.*--rerun-grpc-port"):
            serve_viewer(grpc_port=port, web_port=0)
        with pytest.raises(ViewerPortError, match="--rerun-web-port"):
            serve_viewer(grpc_port=0, web_port=port)
        viewer, note = start_rerun("127.0.0.1", port, 0, "64MiB")
    assert viewer is None and "without rerun logging" in note
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and out[0].startswith("rerun logging off:")


def test_a_shared_dashboard_links_the_viewer_by_a_reachable_address(monkeypatch):
    """``--host 0.0.0.0``: rerun's servers are asked to listen on every interface, the links name this machine.

    (rerun's servers are replaced by stand-ins that record what they were asked: tests listen on 127.0.0.1 only.)
    """
    import rerun as rr

    from maglev.recording.live import link_host

    assert link_host("127.0.0.1") == "127.0.0.1" and link_host("10.1.2.3") == "10.1.2.3"
    shared = link_host("0.0.0.0")
    assert shared not in ("0.0.0.0", "") and socket.inet_aton(shared)
    asked = {}
    monkeypatch.setattr(rr, "serve_relay", lambda **kw: asked.update(relay=kw) or f"rerun+http://0.0.0.0:{4321}/proxy")
    monkeypatch.setattr(rr, "serve_web_viewer", lambda **kw: asked.update(web=kw))
    monkeypatch.setattr("maglev.recording.live.port_free", lambda host, port: True)
    viewer = serve_viewer("0.0.0.0", grpc_port=0, web_port=5678)
    assert asked["relay"]["bind_ip"] == asked["web"]["bind_ip"] == "0.0.0.0" == viewer.bind
    assert asked["relay"]["cors_allow_origin"] == [f"http://{shared}:5678"]
    assert viewer.host == shared and viewer.grpc_url == f"rerun+http://{shared}:4321/proxy"
    assert asked["web"]["connect_to"] == viewer.grpc_url and f"{shared}%3A4321" in viewer.web_url


def test_the_compare_tab_names_each_run(runs, tmp_path):
    """Each run's compared series is logged once more, decimated, named ``run n`` in its own colour."""
    from maglev.recording.session import COMPARE_POINTS, PALETTE

    lp, curve, sol, sim, gp, gsim = runs
    s = SessionRecording("compare", "compare-1", folder=str(tmp_path))
    for _ in range(3):
        s.log_guideway("guideway-run", "run", gsim, gp)
    views = list(_views(s.blueprint().root_container.contents[1]))
    assert [str(c) for c in views[0].contents] == [f"+ /runs/{n}/compare/gap" for n in range(3)]
    assert not getattr(views[0], "overrides", None)  # no per-run overrides: the layout stays small
    ents = read_recording(s.export())
    for n in range(3):
        e = ents[f"/runs/{n}/compare/gap"]
        y = e.scalars()
        assert y.size <= COMPARE_POINTS < gsim.gap.size
        assert y.max() == gsim.gap.max() and y.min() == gsim.gap.min()  # the extremes are kept
        np.testing.assert_allclose(y, np.interp(e.times["t"], gsim.t, gsim.gap))  # samples of the run's own gap
        style = e.static
        assert [str(x) for x in style["SeriesLines:names"]] == [f"run {n}"]
        assert int(np.asarray(style["SeriesLines:colors"]).ravel()[0]) >> 8 == (
            PALETTE[n][0] << 16 | PALETTE[n][1] << 8 | PALETTE[n][2])
    s.close()


def test_sweeps_are_logged_as_runs(tmp_path):
    from app.rerun_session import SessionLog
    from maglev.models.guideway import PRESETS

    lp, gp = LiftParams(kd=70.0), GuidewayParams()
    psweep = lift.parameter_sweep(lp, "C_L", -0.4, 0.4, f=2.0, harmonics=3, stability=True, h_check=False,
                                  agreement=False)
    gsweep = guideway.gain_sweep(gp, np.asarray(PRESETS["K1"], dtype=float), 0, 3000.0, 4000.0, 5)
    log = SessionLog(None, 4, folder=str(tmp_path))
    try:
        log.log("lift-sweep", psweep)
        log.log("guideway-sweep", gsweep)
        ents = read_recording(log.export())
        assert log.failures == 0 and log.runs == 2
        np.testing.assert_allclose(ents["/runs/0/curve/parameter"].scalars(), psweep.values)
        assert "/runs/0/curve2d/s/stable" in ents
        table = ents["/runs/1/table/alpha"]
        np.testing.assert_array_equal(table.times["sweep_point"], np.arange(5))
        np.testing.assert_allclose(table.scalars(), np.ma.filled(np.ma.asarray(gsweep.alpha, dtype=float), np.nan))
        np.testing.assert_allclose(ents["/runs/1/table/f1"].scalars(), gsweep.values)
    finally:
        log.close()


class _FakeGui:
    """Records what a panel adds (the viser GUI calls add_controls makes)."""

    def __init__(self):
        self.added = []

    def add_folder(self, label, **_kw):
        import contextlib

        self.added.append(("folder", label))
        return contextlib.nullcontext()

    def add_markdown(self, text):
        self.added.append(("markdown", text))

    def add_html(self, html):
        self.added.append(("html", html))

    def add_button(self, label, **_kw):
        self.added.append(("button", label))
        return types.SimpleNamespace(on_click=lambda fn: fn)


def test_the_dashboard_says_when_rerun_logging_is_off_and_links_the_viewer_when_on(tmp_path):
    from app.rerun_session import NO_LOG, SessionLog, add_controls

    off = _FakeGui()
    add_controls(off, NO_LOG, None, None, "rerun viewer: port 9876 is already in use")
    kinds = [k for k, _ in off.added]
    assert kinds == ["folder", "markdown"] and "port 9876" in off.added[1][1]
    viewer = serve_viewer(grpc_port=0, web_port=0)
    log = SessionLog(viewer, 5, folder=str(tmp_path))
    try:
        on = _FakeGui()
        add_controls(on, log, viewer, lambda name, data: None, None)
        html = next(v for k, v in on.added if k == "html")
        assert f'href="{viewer.web_url}"' in html and 'target="_blank"' in html and log.recording_id in html
        assert ("button", "Export session (.rrd)") in on.added
    finally:
        log.close()
        viewer.close()


def test_a_study_c_run_is_logged_like_the_others(tmp_path):
    from app.rerun_session import SessionLog
    from maglev.models.coupled import CoupledParams
    from maglev.studies.coupled import travel

    cp = CoupledParams(n_spans=3.0)
    run = travel(cp, 250.0)
    log = SessionLog(None, 6, folder=str(tmp_path))
    try:
        log.log("coupled-run", cp, run, None)
        ents = read_recording(log.export())
        assert log.failures == 0
        s = ents["/runs/0/series/gap/s"]
        np.testing.assert_allclose(s.times["t"], run.t)
        np.testing.assert_allclose(s.scalars(), run.gap)
        assert "/runs/0/info/parameters_json" in ents
        compared = [str(c) for v in _views(log.recording.blueprint().root_container.contents[1]) for c in v.contents]
        assert compared == ["+ /runs/0/compare/gap_s"]
    finally:
        log.close()
