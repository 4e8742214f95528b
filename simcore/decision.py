"""The launch decision: go, no-go or uncertain, from P(success)'s 95 % interval and the required probability.

A mission is a *go* when the whole 95 % Wilson interval of P(flight time ≥ required duration)
(docs/model.md §7) lies above the probability the operator requires, a *no-go* when it lies
below, and *uncertain* when it straddles it: more runs (``monte_carlo.target_halfwidth``) narrow
the interval until it falls on one side, unless the probability is the required one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

Decision = Literal["go", "no-go", "uncertain"]


def _percent(p: float) -> str:
    return f"{100.0 * p:.1f} %"


def decide(ci95: Sequence[float], required_probability: float, required_duration_min: float) -> tuple[Decision, str]:
    """The decision and its reason in words, for the interval ``ci95`` of P(success)."""
    low, high = ci95
    interval = (
        f"the 95 % interval of P(still flying at {required_duration_min:g} min), {_percent(low)}–{_percent(high)},"
    )
    required = f"the required {_percent(required_probability)}"
    if low > required_probability:
        return "go", f"Go: {interval} lies above {required}."
    if high < required_probability:
        return "no-go", f"No-go: {interval} lies below {required}."
    return "uncertain", f"Uncertain: {interval} contains {required}; more runs would narrow it."


def decision_fields(
    ci95: Sequence[float], required_probability: float | None, required_duration_min: float
) -> dict[str, str | None]:
    """``{"decision", "decision_reason"}`` of a result: both null when no probability is required."""
    if required_probability is None:
        return {"decision": None, "decision_reason": None}
    decision, reason = decide(ci95, required_probability, required_duration_min)
    return {"decision": decision, "decision_reason": reason}
