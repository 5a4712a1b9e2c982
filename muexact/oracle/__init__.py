"""The oracle: check planners and sequential tests against exact ground truth (docs/oracle.md)."""
