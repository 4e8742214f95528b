"""One logging set-up for the API, the workers and the CLI service commands.

``SORTIE_LOG_FORMAT=text`` (the default) writes one readable line per record; ``json`` writes JSON
lines for a log collector. Records may carry the job, unit and attempt they concern as
structured fields (``log.info(…, extra=job_fields(lease))``): the text format appends them as
``key=value``, the JSON format as keys of their own.
"""

from __future__ import annotations

import json
import logging
import sys
from typing import Any

#: Structured fields a record may carry (``extra=``), in the order they are written.
FIELDS = ("job", "kind", "unit", "attempt", "worker")


def job_fields(lease: Any) -> dict[str, Any]:
    """The structured fields of a unit lease (``extra=`` of a log call)."""
    return {"job": lease.job_id, "kind": lease.kind, "unit": lease.number, "attempt": lease.attempt}


class TextFormatter(logging.Formatter):
    """``time level process logger: message [key=value …]``."""

    def __init__(self) -> None:
        super().__init__("%(asctime)s %(levelname)s %(processName)s %(name)s: %(message)s")

    def format(self, record: logging.LogRecord) -> str:
        line = super().format(record)
        fields = " ".join(f"{name}={getattr(record, name)}" for name in FIELDS if hasattr(record, name))
        if not fields:
            return line
        first, newline, rest = line.partition("\n")
        return f"{first} [{fields}]{newline}{rest}"


class JsonFormatter(logging.Formatter):
    """One JSON object per record: time, level, logger, process, message, the structured fields, the exception."""

    def format(self, record: logging.LogRecord) -> str:
        entry: dict[str, Any] = {
            "time": self.formatTime(record, "%Y-%m-%dT%H:%M:%S%z"),
            "level": record.levelname,
            "logger": record.name,
            "process": record.processName,
            "message": record.getMessage(),
        }
        entry.update({name: getattr(record, name) for name in FIELDS if hasattr(record, name)})
        if record.exc_info:
            entry["exception"] = self.formatException(record.exc_info)
        return json.dumps(entry, default=str)


def configure_logging(log_format: str = "text", level: str = "INFO") -> None:
    """Send every logger (uvicorn's included) to stderr in ``log_format``, at ``level`` and above."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(JsonFormatter() if log_format == "json" else TextFormatter())
    root = logging.getLogger()
    for existing in list(root.handlers):
        root.removeHandler(existing)
    root.addHandler(handler)
    root.setLevel(level)
    for name in ("uvicorn", "uvicorn.error", "uvicorn.access"):
        logging.getLogger(name).handlers.clear()
        logging.getLogger(name).propagate = True
