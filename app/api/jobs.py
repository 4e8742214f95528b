"""What the mission and study routes share: finding a job of their kind, its finished state, cancel, pages."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from fastapi import HTTPException, status
from fastapi.exceptions import RequestValidationError

from app.models import STUDY_KINDS, JobKind, Status
from app.queue import InvalidCursor, MissionNotFound, MissionQueue, MissionView


@dataclass(frozen=True)
class JobType:
    """A family of jobs as the API names it: the word in messages, its kinds, the unit of progress."""

    noun: str
    kinds: tuple[JobKind, ...]
    unit: str


MISSION = JobType("mission", (JobKind.MISSION,), "runs")
STUDY = JobType("study", STUDY_KINDS, "units")


def found(job: JobType, view: MissionView | None, job_id: str) -> MissionView:
    """The view, or a 404 when there is no job of this type with that id."""
    if view is None or view.kind not in job.kinds:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no {job.noun} {job_id!r}")
    return view


def succeeded(job: JobType, queue: MissionQueue, job_id: str) -> MissionView:
    """The view of a succeeded job; 409 saying why otherwise."""
    view = found(job, queue.get(job_id), job_id)
    if view.status is Status.SUCCEEDED:
        return view
    if view.status is Status.FAILED:
        raise HTTPException(status.HTTP_409_CONFLICT, f"the {job.noun} failed: {view.error}")
    if view.status is Status.CANCELLED:
        raise HTTPException(status.HTTP_409_CONFLICT, f"the {job.noun} was cancelled")
    raise HTTPException(
        status.HTTP_409_CONFLICT,
        f"the {job.noun} is {view.status.value} ({view.runs_done} of {view.runs_total} {job.unit} done)",
    )


def cancel(job: JobType, queue: MissionQueue, job_id: str) -> MissionView:
    """Cancel a queued or running job; 409 when it already succeeded or failed."""
    found(job, queue.get(job_id), job_id)
    try:
        view = queue.cancel(job_id)
    except MissionNotFound:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no {job.noun} {job_id!r}") from None
    if view.status in (Status.SUCCEEDED, Status.FAILED):
        raise HTTPException(status.HTTP_409_CONFLICT, f"the {job.noun} already {view.status.value}")
    return view


def page(
    job: JobType, queue: MissionQueue, status_filter: str | None, limit: int, cursor: str | None
) -> tuple[Sequence[MissionView], str | None]:
    """Jobs of this type newest first, and the next page's cursor; a bad cursor is a 422 on ``cursor``."""
    try:
        return queue.list_missions(
            Status(status_filter) if status_filter else None, limit=limit, cursor=cursor, kinds=job.kinds
        )
    except InvalidCursor as err:
        raise RequestValidationError(
            [{"type": "value_error", "loc": ("query", "cursor"), "msg": str(err), "input": cursor}]
        ) from err
