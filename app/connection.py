"""Whether a browser still takes messages: the one test the animator, the charts and the panels' workers use.

viser closes a client's message buffer when its browser leaves (a reload, a closed tab) and only then runs
the dashboard's disconnect callback, which stops that browser's session. A worker that finishes or a frame
drawn in between writes to a connection that will never deliver it, and viser warns of it ("Queued a ...
on a closed connection"). viser 1.1 has no public flag for it, so this reads the buffer's.
"""

from __future__ import annotations


def connection_open(owner) -> bool:
    """Whether the browser of ``owner`` (a viser client, or its GUI API ``client.gui``) still takes messages;
    anything without a per-client buffer (the server's broadcast GUI, tests' stand-ins) counts as open."""
    conn = getattr(owner, "_websock_connection", None) or getattr(owner, "_websock_interface", None)
    buffer = conn.get_message_buffer() if hasattr(conn, "get_message_buffer") else None
    return not getattr(buffer, "done", False)
