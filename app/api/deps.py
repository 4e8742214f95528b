"""Request dependencies: the settings, the queue, and the API-key check for writes.

They are coroutines although they never wait: FastAPI runs a plain function dependency in its
thread pool, and a thread hand-off per dependency costs more than the dependency itself.
"""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, HTTPException, Request, status
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from app.queue import JobQueue
from app.settings import Settings

_bearer = HTTPBearer(auto_error=False, description="one of SORTIE_API_KEYS (only when keys are configured)")


async def get_settings(request: Request) -> Settings:
    return request.app.state.settings


async def get_queue(request: Request) -> JobQueue:
    return request.app.state.queue


async def require_api_key(
    settings: Annotated[Settings, Depends(get_settings)],
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> None:
    """With SORTIE_API_KEYS set, the request must carry ``Authorization: Bearer <one of them>``."""
    if not settings.api_keys:
        return
    offered = credentials.credentials.encode() if credentials is not None else b""
    # Compare against every key so the time taken does not reveal which key (or prefix) matched.
    matched = False
    for key in settings.api_keys:
        matched |= hmac.compare_digest(offered, key.encode())
    if credentials is None or not matched:
        raise HTTPException(
            status_code=status.HTTP_401_UNAUTHORIZED,
            detail="a valid API key is required: Authorization: Bearer <key>",
            headers={"WWW-Authenticate": "Bearer"},
        )


QueueDep = Annotated[JobQueue, Depends(get_queue)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
WriteAccess = Depends(require_api_key)
