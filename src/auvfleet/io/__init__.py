"""File formats: what auvfleet writes for other tools to read."""
