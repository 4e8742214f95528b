"""What tells a script when to ask again: ``Retry-After`` on live jobs, ``ETag`` and immutability on results.

A job's result never changes once stored (a job id names one computation), so its responses carry
an ``ETag`` — the job id — and ``Cache-Control: immutable``; ``If-None-Match`` with it is a 304.
A queued or running job says how long to wait before polling again.
"""

from __future__ import annotations

from typing import Any

from fastapi import Request, Response
from fastapi.responses import JSONResponse

from app.models import LIVE, Status

#: Seconds a client should wait before asking again about a queued or running job.
RETRY_AFTER_S = 1
#: Cache-Control of a stored result: it never changes.
IMMUTABLE = "public, max-age=31536000, immutable"


def retry_after(response: Response, status: Status | str) -> None:
    """Add ``Retry-After`` while the job is queued or running."""
    if Status(status) in LIVE:
        response.headers["Retry-After"] = str(RETRY_AFTER_S)


def result_etag(job_id: str) -> str:
    return f'"{job_id}"'


def immutable_json(request: Request, job_id: str, content: Any) -> Response:
    """The stored result as JSON with its ETag, or 304 when the client already holds it."""
    etag = result_etag(job_id)
    headers = {"ETag": etag, "Cache-Control": IMMUTABLE}
    if etag in [tag.strip() for tag in request.headers.get("if-none-match", "").split(",")]:
        return Response(status_code=304, headers=headers)
    return JSONResponse(content, headers=headers)
