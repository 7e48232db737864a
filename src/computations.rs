//! How many times this process computed each of its expensive stages: Campbell diagrams (every
//! open-loop diagram, whichever caller), control designs (every PID tuning,
//! [`crate::closedloop::Designer::new`], the run-up's included), controller syntheses
//! ([`crate::closedloop::synthesis_on`]: the tuning, the LQ and the Kalman filter of a design, which
//! its analyses and API 617 Level I share), and the synthesis's two
//! searches, the LQ weight's ([`crate::closedloop::Designer::choose_weight`]) and the Kalman
//! filter's recovery ([`crate::closedloop::Designer::choose_recovery`]). Counted where the stage is
//! computed, so that a front end can show (and a test check) that one run computes each once;
//! a [`crate::study::Study`] counts its own cache entries besides ([`crate::study::Computations`]).
//!
//! Relaxed atomics: a count is read after the computations it counts have returned.

use std::sync::atomic::{AtomicUsize, Ordering};

static CAMPBELL: AtomicUsize = AtomicUsize::new(0);
static DESIGN: AtomicUsize = AtomicUsize::new(0);
static SYNTHESIS: AtomicUsize = AtomicUsize::new(0);
static WEIGHT: AtomicUsize = AtomicUsize::new(0);
static RECOVERY: AtomicUsize = AtomicUsize::new(0);

/// The counts of this process so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct ProcessCounts {
    /// Open-loop Campbell diagrams computed.
    pub campbell: usize,
    /// Control designs started (the lead-lag/PID tuning and what follows it).
    pub design: usize,
    /// Controller syntheses (tuning, LQ weight, Kalman filter) of a design.
    pub synthesis: usize,
    /// LQ weight choices (searched, or the file's weight checked).
    pub weight_search: usize,
    /// Kalman filter recovery searches.
    pub recovery_search: usize,
}

/// Counts one Campbell diagram.
pub fn count_campbell() {
    CAMPBELL.fetch_add(1, Ordering::Relaxed);
}

/// Counts one control design.
pub fn count_design() {
    DESIGN.fetch_add(1, Ordering::Relaxed);
}

/// Counts one controller synthesis.
pub fn count_synthesis() {
    SYNTHESIS.fetch_add(1, Ordering::Relaxed);
}

/// Counts one LQ weight choice.
pub fn count_weight_search() {
    WEIGHT.fetch_add(1, Ordering::Relaxed);
}

/// Counts one Kalman filter recovery search.
pub fn count_recovery_search() {
    RECOVERY.fetch_add(1, Ordering::Relaxed);
}

/// The counts of this process so far.
pub fn counts() -> ProcessCounts {
    ProcessCounts {
        campbell: CAMPBELL.load(Ordering::Relaxed),
        design: DESIGN.load(Ordering::Relaxed),
        synthesis: SYNTHESIS.load(Ordering::Relaxed),
        weight_search: WEIGHT.load(Ordering::Relaxed),
        recovery_search: RECOVERY.load(Ordering::Relaxed),
    }
}
