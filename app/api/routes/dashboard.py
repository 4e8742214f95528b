"""``/``: the browser dashboard (its pages and assets live in :mod:`app.dashboard`)."""

from __future__ import annotations

from app.dashboard import router

__all__ = ["router"]
