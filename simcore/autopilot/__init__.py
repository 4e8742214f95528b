"""The cascaded autopilot: pure-pursuit guidance, PID cascades and actuators (MODEL.md §2)."""
