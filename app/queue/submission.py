"""Submitting jobs (cut into their kind's units, deduplicated by request hash) and cancelling them."""

from __future__ import annotations

import uuid
from typing import Any

from sqlalchemy import and_, case, insert, or_, select, update
from sqlalchemy.exc import IntegrityError

from app.models import LIVE, Status, jobs, units
from app.queue.base import JobNotFound, JobView, Submission, cancel_live_units, lock_job
from app.queue.reads import Reads
from simcore import MODEL_VERSION
from simcore.jobs import Unit


class Submissions(Reads):
    """The client side of the queue: submit and cancel."""

    def submit(self, kind_name: str, request: Any) -> Submission:
        """Queue ``request`` as a job of ``kind_name``, or answer it with an identical finished or live job."""
        kind = self.kinds[kind_name]
        request_hash = kind.request_hash(request)
        job = {"kind": kind.name, "request": kind.dump(request), "label": kind.label(request)}
        parts = kind.units(request, self.limits)
        try:
            job_id, created = self._enqueue(request_hash, job, parts)
        except IntegrityError:
            # A concurrent identical submission won the live-hash unique index; it has committed,
            # so looking again finds it.
            job_id, created = self._enqueue(request_hash, job, parts)
        view = self.get(job_id)
        assert view is not None
        return Submission(view, created)

    def _enqueue(self, request_hash: str, job: dict[str, Any], parts: list[Unit]) -> tuple[str, bool]:
        """Insert ``job`` with one unit per part unless an identical live or succeeded job answers it."""
        now = self.clock()
        with self.write_transaction() as conn:
            existing = conn.execute(
                select(jobs.c.id)
                .where(
                    jobs.c.request_hash == request_hash,
                    or_(
                        jobs.c.status.in_(LIVE),
                        and_(jobs.c.status == Status.SUCCEEDED, jobs.c.model_version == MODEL_VERSION),
                    ),
                )
                .order_by(case((jobs.c.status == Status.SUCCEEDED, 0), else_=1), jobs.c.created_at.desc())
                .limit(1)
            ).scalar()
            if existing is not None:
                return existing, False
            job_id = uuid.uuid4().hex
            conn.execute(
                insert(jobs).values(
                    id=job_id,
                    request_hash=request_hash,
                    model_version=MODEL_VERSION,
                    status=Status.QUEUED,
                    runs_total=sum(part.runs for part in parts),
                    created_at=now,
                    **job,
                )
            )
            conn.execute(
                insert(units),
                [
                    {
                        "job_id": job_id,
                        "kind": job["kind"],
                        "number": number,
                        "spec": part.spec,
                        "runs": part.runs,
                        "status": Status.QUEUED,
                        "attempts": 0,
                        "available_at": now,
                        "runs_done": 0,
                    }
                    for number, part in enumerate(parts)
                ],
            )
            return job_id, True

    def cancel(self, job_id: str) -> JobView:
        """Cancel a live job and its unfinished units; finished jobs are left as they are."""
        now = self.clock()
        with self.write_transaction() as conn:
            status = lock_job(conn, job_id)
            if status is None:
                raise JobNotFound(job_id)
            if status in LIVE:
                conn.execute(update(jobs).where(jobs.c.id == job_id).values(status=Status.CANCELLED, finished_at=now))
                cancel_live_units(conn, job_id, now)
        view = self.get(job_id)
        assert view is not None
        return view
