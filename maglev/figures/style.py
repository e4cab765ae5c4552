"""What every figure shares: the colours, the unit drawn for lengths, the status line under a chart."""

from __future__ import annotations

BLUE, RED, GREEN, ORANGE, PURPLE, DARK, GREY = ("#1f6fd1", "#d1352b", "#2e9d5b", "#e08a1e", "#7d4cc2", "#2b3138",
                                                "#9aa3ad")
UP, DOWN = "#17a2b8", "#8c564b"
MM = 1e3  # [mm/m] lengths are drawn in mm


def status_line(result) -> str:
    """``[status] message`` of a result, or "" for an object without a status."""
    st = getattr(result, "status", None)
    return f"[{getattr(st, 'value', st)}] {getattr(result, 'message', '')}".strip() if st is not None else ""
