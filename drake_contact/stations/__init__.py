"""Station builders: each returns a Diagram with named, exported ports and loggers."""
