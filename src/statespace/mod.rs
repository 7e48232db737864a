//! Linear time-invariant state-space models.
