"""Workers that compute the units of queued jobs, and the supervision of their processes."""
