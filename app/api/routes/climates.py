"""``/api/v1/climates``: the built-in and stored climate records; add one (named once, never changed)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException, Request, Response, status
from pydantic import BaseModel, Field

from app.api import jobs
from app.api.deps import get_caller, get_writer
from app.api.schemas import Problem
from app.climates import ClimateConflict, ClimateStore, UnknownClimate, with_stored_climate
from simcore.climates import ClimateRecord
from simcore.request import MissionRequest

#: Climate records are shared reference data: any client reads them (with a key where keys are set).
router = APIRouter(
    prefix="/api/v1/climates",
    tags=["climates"],
    dependencies=[Depends(get_caller)],
    responses={401: {"model": Problem, "description": "API key missing or wrong"}},
)


async def get_climate_store(request: Request) -> ClimateStore:
    return ClimateStore(request.app.state.queue.engine)


ClimateStoreDep = Annotated[ClimateStore, Depends(get_climate_store)]


class ClimateSummary(BaseModel):
    name: str
    builtin: bool = Field(description="shipped with the model (listed, not stored)")
    description: str
    sky: list[str] = Field(description="what the record gives the clear sky: ashrae (τ table), linke")


class ClimateList(BaseModel):
    items: list[ClimateSummary]


def _summary(record: ClimateRecord, builtin: bool) -> ClimateSummary:
    sky = [name for name, given in (("ashrae", record.optical_depth), ("linke", record.linke_turbidity)) if given]
    return ClimateSummary(name=record.name, builtin=builtin, description=record.description, sky=sky)


@router.get("", response_model=ClimateList, operation_id="climates.list")
def list_climates(store: ClimateStoreDep) -> ClimateList:
    """Every record by name: the built-in ones first, then the stored ones."""
    builtin, stored = store.names()
    return ClimateList(
        items=[_summary(store.get(n), True) for n in builtin] + [_summary(store.get(n), False) for n in stored]
    )


@router.get("/{name}", response_model=ClimateRecord, responses={404: {"model": Problem}}, operation_id="climates.get")
def get_climate(name: str, store: ClimateStoreDep) -> ClimateRecord:
    """The record, in the form ``POST`` takes."""
    try:
        return store.get(name)
    except UnknownClimate:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no climate {name!r}") from None


@router.post(
    "",
    status_code=status.HTTP_201_CREATED,
    response_model=ClimateRecord,
    dependencies=[Depends(get_writer)],
    operation_id="climates.add",
    responses={
        200: {"model": ClimateRecord, "description": "the very same record was already there"},
        400: {"model": Problem, "description": "the body cannot be decoded"},
        409: {"model": Problem, "description": "the name is taken by other content"},
    },
)
def add_climate(record: ClimateRecord, response: Response, store: ClimateStoreDep) -> ClimateRecord:
    """Store a record under its name (201); the same content again is 200; other content under the name 409."""
    try:
        created = store.add(record)
    except ClimateConflict as err:
        raise HTTPException(status.HTTP_409_CONFLICT, str(err)) from err
    if not created:
        response.status_code = status.HTTP_200_OK
    response.headers["Location"] = f"/api/v1/climates/{record.name}"
    return record


def resolve_climate(request: MissionRequest, store: ClimateStore, loc: tuple[Any, ...] = ()) -> MissionRequest:
    """The request with a stored climate inlined; a 422 on ``location.climate`` when there is none of that name."""
    try:
        return with_stored_climate(request, store)
    except UnknownClimate:
        raise jobs.invalid(
            (*loc, "location", "climate"),
            f"unknown climate {request.location.climate!r}: neither built-in nor stored (GET /api/v1/climates)",
            request.location.climate,
        ) from None
