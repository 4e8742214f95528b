"""The browser dashboard served at ``/``: new mission, missions, one mission, compare."""

from app.dashboard.pages import router

__all__ = ["router"]
