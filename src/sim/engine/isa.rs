//! The instruction set the sample loop runs on, chosen once per process at run time.
//!
//! The shipped binary targets x86-64's baseline (SSE2: two `f64` a register, two-operand
//! instructions), so it runs on any x86-64 machine. Where the CPU has AVX2 (checked once by
//! `is_x86_feature_detected!`), the loop is entered through a function compiled with AVX2
//! enabled, into which the sample's work is inlined (the readings, the controller step, the
//! commands, the record, the RK4 stages and the lags' steps), and each RK4 stage evaluates the
//! right-hand side (the multibody `M^S`, `F^S` and their solve, the AMB, unbalance and contact
//! forces, the outputs, the lags) through one function compiled with AVX2, into which it is
//! inlined whole: the same code issued as VEX three-operand instructions (`vmulpd x, y, z` writes a third register, so a value used twice
//! costs no copy), with sixteen 256-bit registers (four `f64` each) for the elastic bodies'
//! packs. FMA is not enabled, and Rust never contracts `a * b + c` into a fused multiply-add:
//! each operation is the IEEE operation of the baseline code, in the same order, so both
//! copies give the same numbers bit for bit.
//!
//! `AMBROTOR_ISA=baseline` in the environment forces the baseline copy (to compare the two);
//! any other value, or none, takes AVX2 where the CPU has it.

use super::super::rotor::NonlinearRotor;
use super::super::SimError;
use super::{sample_loop, Job, RunResult};
use std::sync::OnceLock;

/// The instruction set of the sample loop's copy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InstructionSet {
    /// x86-64's baseline (SSE2), or the target's own on other architectures.
    Baseline,
    /// AVX2 (without FMA).
    Avx2,
}

impl InstructionSet {
    /// AVX2 where this CPU has it, unless `AMBROTOR_ISA=baseline` (module doc); read once.
    pub fn detected() -> Self {
        static ISA: OnceLock<InstructionSet> = OnceLock::new();
        *ISA.get_or_init(|| {
            let forced = std::env::var("AMBROTOR_ISA").is_ok_and(|v| v == "baseline");
            if !forced && Self::Avx2.available() {
                Self::Avx2
            } else {
                Self::Baseline
            }
        })
    }

    /// Whether this CPU can run the copy.
    pub fn available(self) -> bool {
        match self {
            Self::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Self::Avx2 => false,
        }
    }
}

/// One RK4 stage's arguments of [`NonlinearRotor::derivative_exact_lags`]: the state, the
/// held commands (A), the spin acceleration (rad/s²).
pub(super) type Stage<'a> = (&'a [f64], &'a [f64], f64);

/// The right-hand side of one RK4 stage as a copy of the loop evaluates it: out of line, one
/// function for the four stages.
pub(super) trait Rhs {
    /// The elastic bodies on packs of four ([`crate::multibody::MultibodyModel::set_wide_packs`]).
    const WIDE_PACKS: bool;
    fn derivative(rotor: &mut NonlinearRotor, stage: Stage<'_>, dx: &mut [f64]);
}

/// The baseline copy's right-hand side.
pub(super) struct BaselineRhs;

impl Rhs for BaselineRhs {
    const WIDE_PACKS: bool = false;
    #[inline(always)]
    fn derivative(rotor: &mut NonlinearRotor, stage: Stage<'_>, dx: &mut [f64]) {
        derivative_baseline(rotor, stage, dx);
    }
}

#[inline(never)]
fn derivative_baseline(rotor: &mut NonlinearRotor, (x, c, alpha): Stage<'_>, dx: &mut [f64]) {
    rotor.derivative_exact_lags(x, c, alpha, dx);
}

/// The AVX2 copy's right-hand side: named only by [`loop_avx2`], which runs where the CPU has
/// AVX2.
#[cfg(target_arch = "x86_64")]
pub(super) struct Avx2Rhs;

#[cfg(target_arch = "x86_64")]
impl Rhs for Avx2Rhs {
    const WIDE_PACKS: bool = true;
    #[inline(always)]
    fn derivative(rotor: &mut NonlinearRotor, stage: Stage<'_>, dx: &mut [f64]) {
        // SAFETY: only `loop_avx2` evaluates `Avx2Rhs`, and it runs only on a CPU with AVX2.
        unsafe { derivative_avx2(rotor, stage, dx) }
    }
}

/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn derivative_avx2(rotor: &mut NonlinearRotor, (x, c, alpha): Stage<'_>, dx: &mut [f64]) {
    rotor.derivative_exact_lags(x, c, alpha, dx);
}

/// The sample loop compiled for the baseline.
#[inline(never)]
pub(super) fn loop_baseline(
    job: Job<'_>,
    progress: impl FnMut(usize, usize),
) -> Result<RunResult, SimError> {
    sample_loop::<BaselineRhs>(job, progress)
}

/// The sample loop compiled with AVX2 (no FMA).
///
/// # Safety
/// The CPU must have AVX2 ([`InstructionSet::available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn loop_avx2(
    job: Job<'_>,
    progress: impl FnMut(usize, usize),
) -> Result<RunResult, SimError> {
    sample_loop::<Avx2Rhs>(job, progress)
}
