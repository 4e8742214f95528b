"""``/``: the landing page of the service (the dashboard mounts here)."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import HTMLResponse

router = APIRouter(include_in_schema=False)

_PAGE = """<!doctype html>
<html lang="en">
<head><meta charset="utf-8"><title>Sortie</title></head>
<body>
<h1>Sortie</h1>
<p>How likely is the aircraft still flying after T minutes?</p>
<ul>
<li><a href="/docs">API documentation</a> (submit a mission with <code>POST /api/v1/missions</code>)</li>
<li><a href="/api/v1/missions">Recent missions</a></li>
<li><a href="/readyz">Readiness</a></li>
</ul>
</body>
</html>
"""


@router.get("/", response_class=HTMLResponse, response_model=None)
def dashboard() -> HTMLResponse:
    return HTMLResponse(_PAGE)
