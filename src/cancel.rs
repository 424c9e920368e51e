//! How to stop work once started: a token that every sampler checks.
//!
//! A [`Cancel`] is a flag and an optional deadline, checked by every
//! [`crate::propagate::Sampler`] built from a propagator that carries it, every
//! [`CHECK_EVERY`] evaluations. Work that is cancelled ends with
//! [`crate::propagate::PropagationError::Cancelled`] within a fraction of a
//! millisecond (benches/README.md gives the cost of the evaluations between two
//! checks).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Samplers check their [`Cancel`] once per this many evaluations.
pub const CHECK_EVERY: u32 = 256;

/// A request to stop: a flag anyone holding a clone may raise, and an optional
/// deadline past which it counts as raised.
#[derive(Debug, Clone, Default)]
pub struct Cancel {
    raised: Arc<AtomicBool>,
    deadline: Option<std::time::Instant>,
}

impl Cancel {
    /// A token that is never raised unless [`Cancel::cancel`] is called.
    pub fn new() -> Self {
        Self::default()
    }

    /// A token that is also raised once `deadline` has passed.
    pub fn with_deadline(deadline: std::time::Instant) -> Self {
        Self { raised: Arc::default(), deadline: Some(deadline) }
    }

    /// Raises the flag: work checking this token (or a clone) stops.
    pub fn cancel(&self) {
        self.raised.store(true, Ordering::Relaxed);
    }

    /// Whether the work should stop: the flag is raised or the deadline passed.
    pub fn is_cancelled(&self) -> bool {
        if self.raised.load(Ordering::Relaxed) {
            return true;
        }
        if self.deadline.is_some_and(|deadline| std::time::Instant::now() >= deadline) {
            self.cancel();
            return true;
        }
        false
    }

    /// Whether the deadline (rather than [`Cancel::cancel`]) stopped the work.
    pub fn timed_out(&self) -> bool {
        self.deadline.is_some_and(|deadline| std::time::Instant::now() >= deadline)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raised_or_expired_token_is_cancelled() {
        let token = Cancel::new();
        let clone = token.clone();
        assert!(!clone.is_cancelled());
        token.cancel();
        assert!(clone.is_cancelled());
        let expired = Cancel::with_deadline(std::time::Instant::now());
        assert!(expired.is_cancelled() && expired.timed_out());
        let later = Cancel::with_deadline(std::time::Instant::now() + std::time::Duration::from_secs(60));
        assert!(!later.is_cancelled() && !later.timed_out());
    }
}
