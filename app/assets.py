"""Dashboard assets (logo, ...) from ``static/``.

Installed from the wheel, ``static/`` is the package ``app.static``; in a
source checkout it is the top-level ``static/`` folder next to ``app/``.
"""

from __future__ import annotations

import base64
import importlib.resources
from pathlib import Path

SOURCE_STATIC = Path(__file__).resolve().parent.parent / "static"


def asset_dir():
    """A traversable for the assets: ``app.static`` when installed, else ``../static``."""
    try:
        root = importlib.resources.files("app.static")
        if root.joinpath("logo.svg").is_file():
            return root
    except ModuleNotFoundError:
        pass
    return SOURCE_STATIC


def read_asset(name: str) -> bytes:
    """The bytes of one asset; a missing one raises ``FileNotFoundError`` naming it."""
    path = asset_dir().joinpath(name)
    if not path.is_file():
        raise FileNotFoundError(f"dashboard asset {name!r} not found in {asset_dir()}")
    return path.read_bytes()


def data_url(name: str, mime: str = "image/svg+xml") -> str:
    """The asset as a ``data:`` URL (viser serves no static files, so images are inlined)."""
    return f"data:{mime};base64," + base64.b64encode(read_asset(name)).decode("ascii")
