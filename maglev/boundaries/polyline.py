"""Whether a point of the (lam1, lam2) plane lies on a curve already traced (a polyline of its points): the one
test that keeps two starting points of one curve from tracing it twice."""

from __future__ import annotations


def on_polylines(lam1: float, lam2: float, lines: list, tol: float) -> bool:
    """``(lam1, lam2)`` within ``tol`` in ``lam1`` of a polyline of ``lines`` (lists of ``(lam1, lam2)``), at the
    same ``lam2`` (interpolated along a segment), or within ``tol`` of one of its points in both."""
    for pts in lines:
        for (a1, a2), (b1, b2) in zip(pts[:-1], pts[1:], strict=False):
            if min(a2, b2) - 1e-12 <= lam2 <= max(a2, b2) + 1e-12:
                w = 0.5 if b2 == a2 else (lam2 - a2) / (b2 - a2)
                if abs(a1 + w * (b1 - a1) - lam1) < tol:
                    return True
        if any(abs(p1 - lam1) < tol and abs(p2 - lam2) < tol for p1, p2 in pts):
            return True
    return False


__all__ = ["on_polylines"]
