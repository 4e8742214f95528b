"""What a mission request must pass before it is queued, whoever submits it.

The API's ``POST /api/v1/missions`` and ``sortie serve --submit-default-if-empty`` both go
through :func:`admit` and then :meth:`app.queue.MissionQueue.submit` (with its dedupe).
"""

from __future__ import annotations

from typing import Any

from app.queue import MissionQueue, Submission
from app.settings import Settings
from simcore.mission import RequestError, check_request
from simcore.request import MissionRequest


class Refused(ValueError):
    """A schema-valid request this server will not queue; ``loc`` names the field within the request."""

    def __init__(self, loc: tuple[str, ...], message: str, kind: str = "value_error", value: Any = None) -> None:
        super().__init__(f"{'.'.join(loc)}: {message}")
        self.loc = loc
        self.message = message
        self.kind = kind
        self.value = value


def admit(request: MissionRequest, settings: Settings) -> None:
    """Raise :class:`Refused` unless the server accepts ``request``: within its run cap, and flyable."""
    runs = request.monte_carlo.runs
    if runs > settings.max_runs_per_request:
        raise Refused(
            ("monte_carlo", "runs"),
            f"Input should be less than or equal to {settings.max_runs_per_request} on this server",
            kind="less_than_equal",
            value=runs,
        )
    try:
        check_request(request)
    except RequestError as err:
        raise Refused(err.loc, err.message) from err


def submit_default_if_empty(queue: MissionQueue) -> Submission | None:
    """Submit the study's default case when the database holds no mission at all (``None``: it holds some).

    Two servers starting at once on an empty database both submit; the queue's dedupe answers the
    second with the first one's mission, so there is still one.
    """
    if queue.has_missions():
        return None
    request = MissionRequest()
    admit(request, queue.settings)
    return queue.submit(request)
