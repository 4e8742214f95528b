"""``/api/v1/missions``: submit, follow, read, list and cancel Monte Carlo missions."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated, Any

from fastapi import APIRouter, Query, Response, status
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import StreamingResponse

from app.api import jobs
from app.api.deps import QueueDep, SettingsDep, WriteAccess
from app.api.routes.climates import ClimateStoreDep, resolve_climate
from app.api.schemas import MissionAccepted, MissionPage, MissionStatus, Problem, StatusName, mission_links
from simcore.jobs.mission import samples_of
from simcore.montecarlo import RunSamples
from simcore.request import MissionRequest
from simcore.result import MissionResult

router = APIRouter(prefix="/api/v1/missions", tags=["missions"])

_NOT_FOUND: dict[int | str, dict[str, Any]] = {404: {"model": Problem, "description": "no such mission"}}
_NOT_FINISHED: dict[int | str, dict[str, Any]] = {
    409: {"model": Problem, "description": "the mission has not succeeded (yet)"}
}
_UNAUTHORIZED: dict[int | str, dict[str, Any]] = {401: {"model": Problem, "description": "API key missing or wrong"}}


@router.post(
    "",
    status_code=status.HTTP_202_ACCEPTED,
    response_model=MissionAccepted,
    dependencies=[WriteAccess],
    responses={
        200: {"model": MissionAccepted, "description": "an identical request has already succeeded"},
        400: {"model": Problem, "description": "the body cannot be decoded"},
        **_UNAUTHORIZED,
        413: {"model": Problem, "description": "request body too large"},
    },
)
def submit_mission(
    request: MissionRequest, response: Response, queue: QueueDep, settings: SettingsDep, store: ClimateStoreDep
) -> MissionAccepted:
    """Queue a mission (202), or answer with an identical live or already computed one."""
    request = resolve_climate(request, store)
    mission = jobs.submit(queue, settings, "mission", request, response)
    links = mission_links(mission.id)
    response.headers["Location"] = links.self
    return MissionAccepted(id=mission.id, status=mission.status.value, links=links)


@router.get("", response_model=MissionPage)
def list_missions(
    queue: QueueDep,
    status_filter: Annotated[StatusName | None, Query(alias="status")] = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
    cursor: Annotated[str | None, Query(max_length=200)] = None,
) -> MissionPage:
    """Missions, newest first; follow ``next_cursor`` for older ones."""
    views, next_cursor = jobs.page(jobs.MISSION, queue, status_filter, limit, cursor)
    return MissionPage(items=[MissionStatus.of(v) for v in views], next_cursor=next_cursor)


@router.get("/{mission_id}", response_model=MissionStatus, responses=_NOT_FOUND)
async def get_mission(mission_id: str, queue: QueueDep) -> MissionStatus:
    """Status, progress (runs done of total), timestamps, error, request and success summary of a mission."""
    # The most frequent request (clients poll it): the database read is the only step that
    # leaves the event loop; checking the response model stays on it.
    view = await run_in_threadpool(queue.get, mission_id)
    return MissionStatus.of(jobs.found(jobs.MISSION, queue, view, mission_id))


@router.get("/{mission_id}/result", response_model=MissionResult, responses={**_NOT_FOUND, **_NOT_FINISHED})
def get_result(mission_id: str, queue: QueueDep) -> MissionResult:
    """The merged MissionResult; 409 until the mission has succeeded."""
    jobs.succeeded(jobs.MISSION, queue, mission_id)
    return MissionResult.model_validate(queue.result(mission_id))


def _csv(parts: list[RunSamples]) -> Iterator[str]:
    yield "run,flight_time_min,censored\n"
    for part in parts:
        minutes, censored = part.flight_time_min.tolist(), part.censored.tolist()
        # repr() is the shortest text that parses back to the same float64.
        yield "".join(
            f"{part.start + i},{m!r},{int(c)}\n" for i, (m, c) in enumerate(zip(minutes, censored, strict=True))
        )


@router.get(
    "/{mission_id}/samples.csv",
    response_class=StreamingResponse,
    response_model=None,
    responses={
        200: {"content": {"text/csv": {}}, "description": "run, flight_time_min, censored (0/1) per run"},
        **_NOT_FOUND,
        **_NOT_FINISHED,
    },
)
def get_samples(mission_id: str, queue: QueueDep) -> StreamingResponse:
    """Per-run flight times of a succeeded mission as CSV."""
    jobs.succeeded(jobs.MISSION, queue, mission_id)
    return StreamingResponse(
        _csv(samples_of(queue.outputs(mission_id))),
        media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="{mission_id}-samples.csv"'},
    )


@router.delete(
    "/{mission_id}",
    response_model=MissionStatus,
    dependencies=[WriteAccess],
    responses={
        **_NOT_FOUND,
        **_UNAUTHORIZED,
        409: {"model": Problem, "description": "the mission already succeeded or failed"},
    },
)
def cancel_mission(mission_id: str, queue: QueueDep) -> MissionStatus:
    """Cancel a queued or running mission; workers stop its shards at their next check."""
    return MissionStatus.of(jobs.cancel(jobs.MISSION, queue, mission_id))
