"""A live rerun viewer: rerun's gRPC server and its web viewer, served from this process.

:func:`serve_viewer` starts ``rr.serve_grpc`` (which buffers what is logged
for viewers that connect late, up to its memory limit, dropping the oldest
data beyond it) and ``rr.serve_web_viewer`` (rerun's own web viewer, whose
assets ship inside rerun-sdk, so it works offline) and returns a
:class:`LiveViewer` with the two addresses. Any number of recordings can
stream into one server (:func:`live_stream`); the viewer lists each one.

Both ports are checked before anything starts: a taken port raises
:class:`ViewerPortError` with one line (rerun itself would silently move the
gRPC server to another port).
"""

from __future__ import annotations

import re
import socket
import urllib.parse
import uuid
from dataclasses import dataclass, field

import rerun as rr

from ..errors import MaglevError, ParameterError
from .stream import Stream

DEFAULT_GRPC_PORT = 9876
DEFAULT_WEB_PORT = 9090
#: the server's memory limit: beyond it rerun drops the oldest logged data
DEFAULT_MEMORY_LIMIT = "512MiB"
_LIMIT = re.compile(r"^\s*(\d+(\.\d+)?)\s*(B|KB|KiB|MB|MiB|GB|GiB|%)\s*$")


class ViewerPortError(MaglevError, OSError):
    """A port the live viewer needs is taken (one line, naming the port and the flag)."""


def check_memory_limit(limit: str) -> str:
    """``limit`` if rerun understands it (``"512MiB"``, ``"2GiB"``, ``"10%"``), else :class:`ParameterError`."""
    if not isinstance(limit, str) or not _LIMIT.match(limit):
        raise ParameterError(f"memory limit {limit!r} must be a size such as 256MiB, 2GiB or 10%")
    if float(_LIMIT.match(limit).group(1)) <= 0:
        raise ParameterError(f"memory limit {limit!r} must be larger than zero")
    return limit.strip()


def port_free(host: str, port: int) -> bool:
    """Whether ``host:port`` can be listened on now (``port=0``: any free port, always true)."""
    if port == 0:
        return True
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(("0.0.0.0", port))  # rerun listens on every interface
        except OSError:
            return False
    return True


def free_port() -> int:
    """A port free right now (for a server that must be told its port)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("0.0.0.0", 0))
        return int(s.getsockname()[1])


@dataclass
class LiveViewer:
    """A running gRPC server and web viewer; keep this object alive as long as they should run.

    ``grpc_url`` is what recordings stream to (``rerun+http://HOST:PORT/proxy``);
    ``web_url`` opens the web viewer on that stream in a browser.
    """

    host: str
    grpc_port: int
    web_port: int
    memory_limit: str
    _holder: rr.RecordingStream = field(repr=False)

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
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ParameterError(f"{flag} {port!r} must be a port number 0..65535")
    if not port_free(host, port):
        raise ViewerPortError(f"rerun viewer: port {port} is already in use: "
                              f"stop what holds it or choose another {flag}")
    return port


def serve_viewer(host: str = "127.0.0.1", grpc_port: int = DEFAULT_GRPC_PORT, web_port: int = DEFAULT_WEB_PORT,
                 memory_limit: str = DEFAULT_MEMORY_LIMIT, *, grpc_flag: str = "--rerun-grpc-port",
                 web_flag: str = "--rerun-web-port") -> LiveViewer:
    """Start the gRPC server and the web viewer; ports ``0`` mean any free port.

    ``host`` is the dashboard's address, which the links name (see
    :func:`link_host`; rerun's servers listen on every interface). Raises
    :class:`ViewerPortError` when a port is taken and :class:`ParameterError`
    on a bad memory limit; the flags name the options the one-line message
    tells the user to change.
    """
    limit = check_memory_limit(memory_limit)
    _check_port(host, grpc_port, grpc_flag)
    _check_port(host, web_port, web_flag)
    if web_port == grpc_port != 0:
        raise ViewerPortError(f"rerun viewer: {grpc_flag} and {web_flag} are both {web_port}: choose two ports")
    web_port = web_port or free_port()
    # the server lives as long as the recording stream it is attached to; this one logs nothing itself
    holder = rr.RecordingStream("maglev-viewer-server", recording_id=uuid.uuid4(), send_properties=False)
    holder.send_recording_name("the server itself (no data)")
    shown = link_host(host)
    # the web viewer's page (its origin) must be allowed to call the gRPC server; rerun allows localhost only
    cors = None if shown in LOCAL_HOSTS else [f"http://{shown}:{web_port}"]
    url = rr.serve_grpc(grpc_port=grpc_port, recording=holder, server_memory_limit=limit, cors_allow_origin=cors)
    port = int(urllib.parse.urlsplit(url.replace("rerun+", "", 1)).port)
    if grpc_port and port != grpc_port:  # taken between the probe and the start: rerun moved it
        holder.disconnect()
        raise ViewerPortError(f"rerun viewer: port {grpc_port} is already in use: choose another {grpc_flag}")
    try:
        rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=url)
    except Exception as exc:  # rerun raises its own error types
        holder.disconnect()
        raise ViewerPortError(f"rerun viewer: cannot serve the web viewer on port {web_port} ({exc}); "
                              f"choose another {web_flag}") from None
    return LiveViewer(host=shown, grpc_port=port, web_port=web_port, memory_limit=limit, _holder=holder)


LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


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
