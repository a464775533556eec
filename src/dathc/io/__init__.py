"""Files: system files (reading, schema, writing), output places that never lose a user's file, run
and study directories. Uses the layers below: model, solvers, simulation."""
