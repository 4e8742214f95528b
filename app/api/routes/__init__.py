"""Routers mounted by :func:`app.main.create_app`."""
