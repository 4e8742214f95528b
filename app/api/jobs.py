"""What the mission and study routes share: admitting and submitting, finding a job of their family, cancel, pages."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from fastapi import HTTPException, Response, status
from fastapi.exceptions import RequestValidationError

from app.admission import Refused, admit
from app.models import Status
from app.queue import InvalidCursor, JobNotFound, JobQueue, JobView
from app.settings import Settings
from simcore.jobs import Family


@dataclass(frozen=True)
class JobType:
    """A family of jobs as the API names it: the word in messages, the family, the unit of progress."""

    noun: str
    family: Family
    unit: str


MISSION = JobType("mission", "mission", "runs")
STUDY = JobType("study", "study", "units")


def invalid(loc: tuple[Any, ...], message: str, value: Any, kind: str = "value_error") -> RequestValidationError:
    """The 422 of a body field (``loc`` within the body)."""
    return RequestValidationError([{"type": kind, "loc": ("body", *loc), "msg": message, "input": value}])


def submit(queue: JobQueue, settings: Settings, kind_name: str, request: Any, response: Response) -> JobView:
    """Admit and queue a request (202), or answer it with an identical job (200 when already succeeded)."""
    try:
        admit(queue.kinds[kind_name], request, settings)
    except Refused as err:
        raise invalid(err.loc, err.message, err.value, kind=err.kind) from err
    view = queue.submit(kind_name, request).job
    if view.status is Status.SUCCEEDED:
        response.status_code = status.HTTP_200_OK
    return view


def found(job: JobType, queue: JobQueue, view: JobView | None, job_id: str) -> JobView:
    """The view, or a 404 when there is no job of this family with that id."""
    if view is None or view.kind not in queue.kinds.of_family(job.family):
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no {job.noun} {job_id!r}")
    return view


def succeeded(job: JobType, queue: JobQueue, job_id: str) -> JobView:
    """The view of a succeeded job; 409 saying why otherwise."""
    view = found(job, queue, queue.get(job_id), job_id)
    if view.status is Status.SUCCEEDED:
        return view
    if view.status is Status.FAILED:
        raise HTTPException(status.HTTP_409_CONFLICT, f"the {job.noun} failed: {view.error}")
    if view.status is Status.CANCELLED:
        raise HTTPException(status.HTTP_409_CONFLICT, f"the {job.noun} was cancelled")
    done, total = (view.runs_done, view.runs_total) if job.unit == "runs" else (view.units_done, view.units_total)
    raise HTTPException(
        status.HTTP_409_CONFLICT, f"the {job.noun} is {view.status.value} ({done} of {total} {job.unit} done)"
    )


def cancel(job: JobType, queue: JobQueue, job_id: str) -> JobView:
    """Cancel a queued or running job; 409 when it already succeeded or failed."""
    found(job, queue, queue.get(job_id), job_id)
    try:
        view = queue.cancel(job_id)
    except JobNotFound:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no {job.noun} {job_id!r}") from None
    if view.status in (Status.SUCCEEDED, Status.FAILED):
        raise HTTPException(status.HTTP_409_CONFLICT, f"the {job.noun} already {view.status.value}")
    return view


def page(
    job: JobType,
    queue: JobQueue,
    status_filter: str | None,
    limit: int,
    cursor: str | None,
    **filters: str | None,
) -> tuple[Sequence[JobView], str | None]:
    """Jobs of this family newest first, and the next page's cursor; a bad cursor is a 422 on ``cursor``.

    ``filters``: ``label`` and ``request_hash`` to match exactly (``None``: any).
    """
    try:
        return queue.list_jobs(
            queue.kinds.of_family(job.family),
            Status(status_filter) if status_filter else None,
            limit=limit,
            cursor=cursor,
            **filters,
        )
    except InvalidCursor as err:
        raise RequestValidationError(
            [{"type": "value_error", "loc": ("query", "cursor"), "msg": str(err), "input": cursor}]
        ) from err
