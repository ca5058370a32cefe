//! The `linearize`, `poles` and `margins` commands (being written).
