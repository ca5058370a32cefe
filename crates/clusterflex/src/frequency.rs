//! The frequency-domain jobs: `linearize`, `poles`, `margins` (being written).
