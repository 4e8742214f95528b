"""The aircraft: its record, aerodynamics, propulsion, trim and 6-DoF dynamics (MODEL.md §1)."""
