"""Workers that compute mission shards from the queue, and the supervision of their processes."""
