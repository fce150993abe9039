//! The renderer (to come).
