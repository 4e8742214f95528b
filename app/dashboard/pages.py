"""The dashboard's pages and assets: plain HTML rendered by Jinja2, driven by the REST API.

The pages hold no data of their own: each one loads what it shows from ``/api/v1`` in the
browser, so a page and a scripted client always see the same thing. Assets are served from
this package (and Plotly from the installed ``plotly`` package), never from a CDN, with a
content hash in the URL so a browser may cache them for good.
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from importlib.resources import files
from pathlib import Path
from typing import Any

from fastapi import APIRouter, HTTPException, Query, Request, status
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.templating import Jinja2Templates

from app.dashboard.form import cloud_presets, location_presets, mission_form
from simcore import MODEL_VERSION
from simcore.request import MissionRequest
from simcore.studies import groups
from simcore.studies.request import StudyOptions

PACKAGE_DIR = Path(__file__).resolve().parent
TEMPLATES_DIR = PACKAGE_DIR / "templates"
STATIC_DIR = PACKAGE_DIR / "static"

#: Mission ids are opaque to the dashboard, but never need more than these characters.
_MISSION_ID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")

_CONTENT_TYPES = {
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
}

router = APIRouter(include_in_schema=False)
templates = Jinja2Templates(directory=TEMPLATES_DIR)


@cache
def assets() -> dict[str, Path]:
    """Asset name → file: the package's static files and the Plotly bundle."""
    found = {path.name: path for path in STATIC_DIR.iterdir() if path.suffix in _CONTENT_TYPES}
    found["plotly.min.js"] = Path(str(files("plotly") / "package_data" / "plotly.min.js"))
    return found


@cache
def _fingerprint(name: str) -> str:
    return hashlib.sha256(assets()[name].read_bytes()).hexdigest()[:16]


def asset_url(name: str) -> str:
    """URL of an asset, fingerprinted by its content."""
    return f"/static/{name}?v={_fingerprint(name)}"


templates.env.globals["asset"] = asset_url


def _page(request: Request, template: str, page: str, **context: Any) -> HTMLResponse:
    settings = getattr(request.app.state, "settings", None)
    base = {
        "page": page,
        "auth_required": bool(settings is not None and settings.api_keys),
        "model_version": MODEL_VERSION,
    }
    return templates.TemplateResponse(request, template, {**base, **context})


@router.get("/", response_class=HTMLResponse)
def new_mission_page(request: Request) -> HTMLResponse:
    """The new-mission form, filled with the study's default case."""
    settings = getattr(request.app.state, "settings", None)
    return _page(
        request,
        "new.html",
        "new",
        form=mission_form(max_runs=settings.max_runs_per_request if settings is not None else None),
        location_presets=location_presets(),
        cloud_presets=cloud_presets(),
    )


@router.get("/missions", response_class=HTMLResponse)
def missions_page(request: Request) -> HTMLResponse:
    """Every mission, newest first, with live progress."""
    return _page(request, "missions.html", "missions")


@router.get("/missions/{mission_id}", response_class=HTMLResponse)
def mission_page(request: Request, mission_id: str) -> HTMLResponse:
    """One mission: live progress, then its success probability, curves, quantiles and inputs."""
    if not _MISSION_ID.match(mission_id):
        raise HTTPException(status.HTTP_404_NOT_FOUND, "no such mission")
    return _page(
        request,
        "mission.html",
        "mission",
        mission_id=mission_id,
        defaults=MissionRequest().model_dump(mode="json"),
    )


@router.get("/cloud-fits", response_class=HTMLResponse)
def cloud_fit_page(request: Request) -> HTMLResponse:
    """Upload a measured series and fit the cloud process to it (docs/model.md §4.2.2)."""
    return _page(request, "cloud_fit.html", "cloud-fits")


@router.get("/compare", response_class=HTMLResponse)
def compare_page(request: Request, ids: str = Query("", max_length=4000)) -> HTMLResponse:
    """Survival curves of several missions overlaid, labelled by what differs between them."""
    chosen = [part for part in ids.split(",") if _MISSION_ID.match(part)]
    return _page(request, "compare.html", "compare", mission_ids=list(dict.fromkeys(chosen)))


@router.get("/studies", response_class=HTMLResponse)
def studies_page(request: Request) -> HTMLResponse:
    """Every study with live progress, and a form to start one from the default case."""
    options = StudyOptions()
    return _page(
        request,
        "studies.html",
        "studies",
        groups=[(name, groups.DESCRIPTIONS[name]) for name in groups.GROUP_NAMES],
        options=options,
        default_runs=groups.GroupOptions().runs,
        defaults=MissionRequest().model_dump(mode="json"),
    )


@router.get("/studies/{study_id}", response_class=HTMLResponse)
def study_page(request: Request, study_id: str) -> HTMLResponse:
    """One study: live progress, then its figures."""
    if not _MISSION_ID.match(study_id):
        raise HTTPException(status.HTTP_404_NOT_FOUND, "no such study")
    return _page(request, "study.html", "study", study_id=study_id)


@router.get("/static/{name}")
def static_asset(name: str, v: str = "") -> FileResponse:
    """A dashboard asset; cached for good when asked by its current fingerprint."""
    path = assets().get(name)
    if path is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, "no such asset")
    fresh = v == _fingerprint(name)
    return FileResponse(
        path,
        media_type=_CONTENT_TYPES[path.suffix],
        headers={"Cache-Control": "public, max-age=31536000, immutable" if fresh else "no-cache"},
    )
