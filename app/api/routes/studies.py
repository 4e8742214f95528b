"""``/api/v1/studies``: submit, follow, read, list and cancel studies of docs/model.md §8."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Query, Response, status
from fastapi.concurrency import run_in_threadpool

from app.api import jobs
from app.api.deps import QueueDep, SettingsDep, WriteAccess
from app.api.routes.climates import ClimateStoreDep, resolve_climate
from app.api.schemas import Problem, StatusName, StudyAccepted, StudyFigures, StudyPage, StudyStatus, study_links
from app.queue import JobQueue
from simcore.studies.figures import study_figures
from simcore.studies.request import StudyRequest

router = APIRouter(prefix="/api/v1/studies", tags=["studies"])

_NOT_FOUND: dict[int | str, dict[str, Any]] = {404: {"model": Problem, "description": "no such study"}}
_UNAUTHORIZED: dict[int | str, dict[str, Any]] = {401: {"model": Problem, "description": "API key missing or wrong"}}


@router.post(
    "",
    status_code=status.HTTP_202_ACCEPTED,
    response_model=StudyAccepted,
    dependencies=[WriteAccess],
    responses={
        200: {"model": StudyAccepted, "description": "an identical study has already succeeded"},
        400: {"model": Problem, "description": "the body cannot be decoded"},
        **_UNAUTHORIZED,
        413: {"model": Problem, "description": "request body too large"},
    },
)
def submit_study(
    study: StudyRequest, response: Response, queue: QueueDep, settings: SettingsDep, store: ClimateStoreDep
) -> StudyAccepted:
    """Queue a study cut into work units (202), or answer with an identical live or already computed one."""
    study = study.model_copy(update={"request": resolve_climate(study.request, store, ("request",))})
    view = jobs.submit(queue, settings, study.kind, study, response)
    links = study_links(view.id)
    response.headers["Location"] = links.self
    return StudyAccepted(id=view.id, status=view.status.value, links=links)


@router.get("", response_model=StudyPage)
def list_studies(
    queue: QueueDep,
    status_filter: Annotated[StatusName | None, Query(alias="status")] = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
    cursor: Annotated[str | None, Query(max_length=200)] = None,
) -> StudyPage:
    """Studies, newest first; follow ``next_cursor`` for older ones."""
    views, next_cursor = jobs.page(jobs.STUDY, queue, status_filter, limit, cursor)
    return StudyPage(items=[StudyStatus.of(v) for v in views], next_cursor=next_cursor)


@router.get("/{study_id}", response_model=StudyStatus, responses=_NOT_FOUND)
async def get_study(study_id: str, queue: QueueDep) -> StudyStatus:
    """Status, progress (work units done of total), timestamps, error and request of a study."""
    return StudyStatus.of(jobs.found(jobs.STUDY, queue, await run_in_threadpool(queue.get, study_id), study_id))


@router.get(
    "/{study_id}/result",
    responses={**_NOT_FOUND, 409: {"model": Problem, "description": "the study has not succeeded (yet)"}},
)
def get_study_result(study_id: str, queue: QueueDep) -> dict[str, Any]:
    """The study's answer (its shape depends on the kind and group); 409 until the study has succeeded."""
    return _answer(queue, study_id)


@router.get(
    "/{study_id}/figures",
    response_model=StudyFigures,
    responses={**_NOT_FOUND, 409: {"model": Problem, "description": "the study has not succeeded (yet)"}},
)
def get_study_figures(study_id: str, queue: QueueDep) -> StudyFigures:
    """The study's figures as Plotly JSON (what the dashboard draws); 409 until the study has succeeded."""
    return StudyFigures(figures=study_figures(_answer(queue, study_id)))


def _answer(queue: JobQueue, study_id: str) -> dict[str, Any]:
    jobs.succeeded(jobs.STUDY, queue, study_id)
    result = queue.result(study_id)
    assert result is not None
    return result


@router.delete(
    "/{study_id}",
    response_model=StudyStatus,
    dependencies=[WriteAccess],
    responses={
        **_NOT_FOUND,
        **_UNAUTHORIZED,
        409: {"model": Problem, "description": "the study already succeeded or failed"},
    },
)
def cancel_study(study_id: str, queue: QueueDep) -> StudyStatus:
    """Cancel a queued or running study; workers drop its units at their next check."""
    return StudyStatus.of(jobs.cancel(jobs.STUDY, queue, study_id))
