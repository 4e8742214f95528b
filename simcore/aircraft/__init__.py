"""The aircraft: its record, aerodynamics, propulsion, trim and 6-DoF dynamics (docs/model.md §1)."""
