"""A live rerun viewer: rerun's gRPC server and its web viewer, served from this process.

:func:`serve_viewer` starts ``rr.serve_relay`` (rerun's gRPC server, which
buffers what is logged for viewers that connect late, up to its memory limit,
dropping the oldest data beyond it) and ``rr.serve_web_viewer`` (rerun's own
web viewer, whose assets ship inside rerun-sdk, so it works offline) and
returns a :class:`LiveViewer` with the two addresses. Both listen on the
address they are given (rerun-sdk >= 0.47 binds to it; the dashboard passes
its own ``--host``, ``127.0.0.1`` by default), never on every interface unless
told so. Any number of recordings can stream into one server
(:func:`live_stream`); the viewer lists each one.

What the server still holds is estimated by the viewer's :class:`ServerLedger`:
the recordings report the bytes of each run they send, and the ledger says
which runs, oldest first, the memory limit has pushed out, so that a session
can say so in the viewer.

Both ports are checked before anything starts: a taken port raises
:class:`ViewerPortError` with one line.
"""

from __future__ import annotations

import collections
import re
import socket
import threading
import urllib.parse
import uuid
from dataclasses import dataclass, field

import rerun as rr

from ..errors import MaglevError, ParameterError
from ..parameters import port_number
from .stream import Stream

DEFAULT_GRPC_PORT = 9876
DEFAULT_WEB_PORT = 9090
#: the server's memory limit: beyond it rerun drops the oldest logged data (measured with rerun-sdk 0.47:
#: the server process then holds about twice the limit, its own overhead on what it buffers)
DEFAULT_MEMORY_LIMIT = "256MiB"
_LIMIT = re.compile(r"^\s*(\d+(\.\d+)?)\s*(B|KB|KiB|MB|MiB|GB|GiB|%)\s*$")
_UNITS = {"B": 1, "KB": 1e3, "KiB": 2**10, "MB": 1e6, "MiB": 2**20, "GB": 1e9, "GiB": 2**30}
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


class ViewerPortError(MaglevError, OSError):
    """A port the live viewer needs is taken (one line, naming the port and the flag)."""


def check_memory_limit(limit: str) -> str:
    """``limit`` if rerun understands it (``"512MiB"``, ``"2GiB"``, ``"10%"``), else :class:`ParameterError`."""
    if not isinstance(limit, str) or not _LIMIT.match(limit):
        raise ParameterError(f"memory limit {limit!r} must be a size such as 256MiB, 2GiB or 10%")
    if float(_LIMIT.match(limit).group(1)) <= 0:
        raise ParameterError(f"memory limit {limit!r} must be larger than zero")
    return limit.strip()


def limit_bytes(limit: str) -> float | None:
    """A memory limit in bytes (``None`` for a share of the RAM such as ``"10%"``)."""
    m = _LIMIT.match(check_memory_limit(limit))
    return None if m.group(3) == "%" else float(m.group(1)) * _UNITS[m.group(3)]


def bind_address(host: str) -> str:
    """The address rerun's servers listen on for the dashboard's ``host``
    (``""`` or ``"0.0.0.0"``: every IPv4 interface; ``"localhost"``: ``127.0.0.1``)."""
    if host in ("", "0.0.0.0"):
        return "0.0.0.0"
    return "127.0.0.1" if host == "localhost" else host


def _family(address: str) -> socket.AddressFamily:
    return socket.AF_INET6 if ":" in address else socket.AF_INET


def port_free(host: str, port: int) -> bool:
    """Whether ``port`` can be listened on at ``host`` now (``port=0``: any free port, always true)."""
    if port == 0:
        return True
    address = bind_address(host)
    with socket.socket(_family(address), socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((address, port))
        except OSError:
            return False
    return True


def free_port(host: str = "127.0.0.1") -> int:
    """A port free at ``host`` right now (for a server that must be told its port)."""
    address = bind_address(host)
    with socket.socket(_family(address), socket.SOCK_STREAM) as s:
        s.bind((address, 0))
        return int(s.getsockname()[1])


class ServerLedger:
    """What the viewer's server still holds, estimated from what the recordings sent to it.

    The server keeps the newest data of all recordings together up to its
    memory limit and drops the oldest beyond it (static data excepted, which
    the sessions do not log). Each recording reports a finished run with
    :meth:`add` (its bytes as encoded, which is what the server buffers);
    :meth:`add` returns the runs, of any recording, that the limit has pushed
    out since, oldest first. It estimates the buffer, not the server's own
    overhead; a limit given as a share of the RAM (``None`` here) keeps no ledger.
    """

    def __init__(self, limit: float | None) -> None:
        self.limit = limit
        self.held = 0.0  #: bytes the server is estimated to hold [B]
        self._runs: collections.deque[tuple[str, int, float]] = collections.deque()
        self._dropped: dict[str, list[int]] = {}
        self._lock = threading.Lock()

    def add(self, recording_id: str, run: int, size: float) -> list[tuple[str, int]]:
        """Run ``run`` of ``recording_id`` (``size`` bytes) was sent; returns ``(recording_id, run)`` dropped."""
        if self.limit is None:
            return []
        dropped = []
        with self._lock:
            self._runs.append((recording_id, int(run), float(size)))
            self.held += float(size)
            while self.held > self.limit and len(self._runs) > 1:
                rid, n, b = self._runs.popleft()
                self.held -= b
                dropped.append((rid, n))
                self._dropped.setdefault(rid, []).append(n)
        return dropped

    def take_dropped(self, recording_id: str) -> list[int]:
        """The runs of ``recording_id`` dropped since the last call (oldest first)."""
        with self._lock:
            return self._dropped.pop(recording_id, [])


@dataclass
class LiveViewer:
    """A running gRPC server and web viewer; keep this object alive as long as they should run.

    ``grpc_url`` is what recordings stream to (``rerun+http://HOST:PORT/proxy``);
    ``web_url`` opens the web viewer on that stream in a browser; ``bind`` is
    the address both servers listen on.
    """

    host: str
    grpc_port: int
    web_port: int
    memory_limit: str
    _holder: rr.RecordingStream = field(repr=False)
    bind: str = "127.0.0.1"
    ledger: ServerLedger = field(default_factory=lambda: ServerLedger(None), repr=False)

    @property
    def grpc_url(self) -> str:
        return f"rerun+http://{self.host}:{self.grpc_port}/proxy"

    @property
    def web_url(self) -> str:
        return f"http://{self.host}:{self.web_port}/?url={urllib.parse.quote(self.grpc_url, safe='')}"

    def close(self) -> None:
        """Stop the gRPC server (rerun has no call that stops the web viewer's file server)."""
        self._holder.disconnect()


def _check_port(host: str, port: int, flag: str) -> int:
    port_number(port, flag)
    if not port_free(host, port):
        raise ViewerPortError(f"rerun viewer: port {port} is already in use: "
                              f"stop what holds it or choose another {flag}")
    return port


def serve_viewer(host: str = "127.0.0.1", grpc_port: int = DEFAULT_GRPC_PORT, web_port: int = DEFAULT_WEB_PORT,
                 memory_limit: str = DEFAULT_MEMORY_LIMIT, *, grpc_flag: str = "--rerun-grpc-port",
                 web_flag: str = "--rerun-web-port") -> LiveViewer:
    """Start the gRPC server and the web viewer on ``host``; ports ``0`` mean any free port.

    ``host`` is the dashboard's address: both servers listen on it
    (:func:`bind_address`) and the links name it (:func:`link_host`). Raises
    :class:`ViewerPortError` when a port is taken and :class:`ParameterError`
    on a bad memory limit; the flags name the options the one-line message
    tells the user to change.
    """
    limit = check_memory_limit(memory_limit)
    bind = bind_address(host)
    _check_port(host, grpc_port, grpc_flag)
    _check_port(host, web_port, web_flag)
    if web_port == grpc_port != 0:
        raise ViewerPortError(f"rerun viewer: {grpc_flag} and {web_flag} are both {web_port}: choose two ports")
    web_port = web_port or free_port(host)
    # the server lives as long as the recording stream it is attached to; this one logs nothing itself
    holder = rr.RecordingStream("maglev-viewer-server", recording_id=uuid.uuid4(), send_properties=False)
    holder.send_recording_name("the server itself (no data)")
    shown = link_host(host)
    # the web viewer's page (its origin) must be allowed to call the gRPC server; rerun allows localhost only
    cors = None if shown in LOCAL_HOSTS else [f"http://{shown}:{web_port}"]
    try:
        url = rr.serve_relay(bind_ip=bind, grpc_port=grpc_port, recording=holder, server_memory_limit=limit,
                             cors_allow_origin=cors)
    except RuntimeError:  # taken between the probe and the start
        holder.disconnect()
        raise ViewerPortError(f"rerun viewer: port {grpc_port} is already in use: choose another {grpc_flag}") from None
    port = int(urllib.parse.urlsplit(url.replace("rerun+", "", 1)).port)
    viewer = LiveViewer(host=shown, grpc_port=port, web_port=web_port, memory_limit=limit, _holder=holder,
                        bind=bind, ledger=ServerLedger(limit_bytes(limit)))
    try:
        rr.serve_web_viewer(bind_ip=bind, web_port=web_port, open_browser=False, connect_to=viewer.grpc_url)
    except Exception as exc:  # rerun raises its own error types
        holder.disconnect()
        raise ViewerPortError(f"rerun viewer: cannot serve the web viewer on port {web_port} ({exc}); "
                              f"choose another {web_flag}") from None
    return viewer


def link_host(host: str) -> str:
    """The address a browser uses to reach the servers: ``host``, or for every interface
    (``0.0.0.0``) this machine's address on the network (``127.0.0.1`` when it has none)."""
    if host not in ("", "0.0.0.0", "::"):
        return host
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("192.0.2.1", 9))  # a documentation address: picks the outgoing interface, sends nothing
            return str(s.getsockname()[0])
        except OSError:
            return "127.0.0.1"


def live_stream(viewer: LiveViewer, app_id: str, name: str, recording_id: str | None = None,
                *extra_sinks) -> tuple[rr.RecordingStream, Stream]:
    """A new recording streaming to ``viewer`` (and to ``extra_sinks``, e.g. a :class:`rerun.FileSink`)."""
    rec = rr.RecordingStream(app_id, recording_id=recording_id or uuid.uuid4(), send_properties=False)
    rec.set_sinks(rr.GrpcSink(viewer.grpc_url), *extra_sinks)
    rec.send_recording_name(name)
    return rec, Stream(rec)
