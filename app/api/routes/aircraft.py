"""``/api/v1/aircraft``: the built-in and stored aircraft records; stored ones are added once, never changed."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Depends, HTTPException, Request, Response, status
from pydantic import BaseModel

from app.aircraft_store import AircraftStore, NameTaken
from app.api.deps import SingleQueryValues, get_caller, get_writer
from app.api.schemas import Problem
from simcore import records
from simcore.aircraft.performance import PerformanceRecord

#: Aircraft records are shared reference data: any client reads them (with a key where keys are set).
router = APIRouter(
    prefix="/api/v1/aircraft",
    tags=["aircraft"],
    dependencies=[Depends(get_caller), SingleQueryValues],
    responses={401: {"model": Problem, "description": "API key missing or wrong"}},
)


class AircraftEntry(BaseModel):
    name: str
    kind: str
    builtin: bool
    description: str = ""
    content_hash: str | None = None


class AircraftStored(BaseModel):
    name: str
    content_hash: str
    created: bool


def _store(request: Request) -> AircraftStore:
    return request.app.state.aircraft


@router.get("", response_model=list[AircraftEntry], operation_id="aircraft.list")
def list_aircraft(request: Request) -> list[AircraftEntry]:
    """Built-in records, then the stored ones, by name."""
    entries = records.builtin_listing() + _store(request).listing()
    return [AircraftEntry(**e) for e in entries]


_NOT_FOUND: dict[int | str, dict[str, Any]] = {404: {"model": Problem, "description": "no such record"}}


@router.get("/{name}", response_model=dict[str, Any], responses=_NOT_FOUND, operation_id="aircraft.get")
def get_aircraft(name: str, request: Request) -> dict[str, Any]:
    """The record in the form ``POST`` takes."""
    if name in records.builtin_names():
        return records.builtin_form(name)
    content = _store(request).content(name)
    if content is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no aircraft record {name!r}")
    return content


class PowerCurve(BaseModel):
    """Level-flight electric power and the polar against airspeed (docs/model.md §1, §1.1)."""

    airspeed_ms: list[float]
    electric_w: list[float]
    cl: list[float]
    cd: list[float]
    air_density_kgm3: float


#: Airspeeds of the power-required curve [m s-1].
CURVE_AIRSPEEDS_MS = [6.0 + 0.5 * k for k in range(37)]


@router.get("/{name}/power-curve", response_model=PowerCurve, responses=_NOT_FOUND, operation_id="aircraft.power_curve")
def get_power_curve(name: str, request: Request) -> PowerCurve:
    """The record's power-required curve and polar at 206 m above sea level."""
    record: str | PerformanceRecord
    if name in records.builtin_names():
        record = name
    else:
        content = _store(request).content(name)
        if content is None:
            raise HTTPException(status.HTTP_404_NOT_FOUND, f"no aircraft record {name!r}")
        record = PerformanceRecord.model_validate(content)
    return PowerCurve(**records.power_curve(record, CURVE_AIRSPEEDS_MS))


@router.post(
    "",
    status_code=status.HTTP_201_CREATED,
    response_model=AircraftStored,
    dependencies=[Depends(get_writer)],
    operation_id="aircraft.add",
    responses={
        200: {"model": AircraftStored, "description": "the same record was already stored"},
        400: {"model": Problem, "description": "the body cannot be decoded"},
        409: {"model": Problem, "description": "the name is built in or taken by another record"},
    },
)
def add_aircraft(record: PerformanceRecord, request: Request, response: Response) -> AircraftStored:
    """Store a performance record under its name (201), once; the same content again is 200."""
    try:
        created = _store(request).add(record)
    except NameTaken as err:
        raise HTTPException(status.HTTP_409_CONFLICT, str(err)) from err
    if not created:
        response.status_code = status.HTTP_200_OK
    return AircraftStored(name=record.name, content_hash=record.content_hash(), created=created)
