"""The cascaded autopilot: pure-pursuit guidance, PID cascades and actuators (docs/model.md §2)."""
