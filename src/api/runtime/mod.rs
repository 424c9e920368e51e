//! Where a request's work runs: admission against the work and memory
//! budgets, the compute pools, cancellation, and the answer's encoding and
//! compression.

pub mod compression;
pub mod compute;
pub mod encoding;
