"""Raw device streams -> state estimates (Kalman filters, the Processed-file pipeline)."""
