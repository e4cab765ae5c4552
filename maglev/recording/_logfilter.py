"""Quieten the one rerun message the session files trigger by design, before rerun is first imported.

The session files are written without rerun's footer (a footer keeps an index of every chunk in memory:
:class:`maglev.recording.session_io.SessionFile`), and rerun's native logger warns of that at every new file,
that is at every browser that connects to the dashboard. Only that message's source is set to errors; the
rest keeps rerun's own default level, warnings (with ``info`` rerun would print its start-up notes). rerun
reads ``RUST_LOG`` when it is first imported, so :mod:`maglev.recording` imports this module first; a
``RUST_LOG`` the user set that names the source is left alone.
"""

from __future__ import annotations

import os

FOOTERLESS_FILE_LOG = "re_log_encoding::rrd::file_sink=error"

if "re_log_encoding" not in os.environ.get("RUST_LOG", ""):
    os.environ["RUST_LOG"] = ",".join((os.environ.get("RUST_LOG") or "warn", FOOTERLESS_FILE_LOG))
