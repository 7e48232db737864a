//! The trust test of a symmetric (or Hermitian) factorisation without pivoting, `A = L D Lᵀ`,
//! shared by the band, Hermitian band and dense factors ([`super::band::BandLdlt`],
//! [`super::herm_band::HermLdlt`], [`super::dense_ldlt::DenseLdlt`]).
//!
//! By Sylvester's law of inertia the number of negative pivots `d_i` is the number of negative
//! eigenvalues of `A` (the Sturm count of a shifted pencil). Without pivoting the factorisation
//! is backward stable for a definite `A`; for an indefinite one its growth
//! `max |l_ij| √|d_j| / √max|a_ii|` (1 for a definite matrix) is measured: above
//! [`COUNT_GROWTH`] the count is not trusted, above [`MAX_GROWTH`] the factors are not trusted
//! for a solve either.

/// Above this growth the factors are not trusted for a solve.
pub const MAX_GROWTH: f64 = 1e8;
/// Above this growth an inertia count is not trusted.
pub const COUNT_GROWTH: f64 = 1e6;

/// Why a factorisation was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Breakdown {
    /// Singular to working precision (a pivot vanished).
    Singular,
    /// Grown factorisation or non-finite input.
    Unreliable,
}

/// A factorisation `L D Lᵀ` (or `L D Lᴴ`) without pivoting, with its growth and inertia.
pub trait Inertia {
    /// Growth of the factors (module doc).
    fn growth(&self) -> f64;
    /// A pivot was zero to working precision.
    fn is_singular(&self) -> bool;
    /// Number of negative pivots: the number of negative eigenvalues (Sylvester).
    fn negative_pivots(&self) -> usize;

    /// The negative-pivot count when the growth lets it be trusted.
    fn trusted_count(&self) -> Option<usize> {
        (self.growth() < COUNT_GROWTH).then(|| self.negative_pivots())
    }

    /// `Ok` when the factors may be used for a solve.
    fn usable(&self) -> Result<(), Breakdown> {
        let g = self.growth();
        if g.is_nan() || g >= MAX_GROWTH {
            Err(Breakdown::Unreliable)
        } else if self.is_singular() {
            Err(Breakdown::Singular)
        } else {
            Ok(())
        }
    }
}

/// Implements [`Inertia`] for a factor type with `growth` and `singular` fields and an inherent
/// `negative_pivots`.
macro_rules! impl_inertia {
    ($t:ty) => {
        impl $crate::linalg::inertia::Inertia for $t {
            fn growth(&self) -> f64 {
                self.growth
            }
            fn is_singular(&self) -> bool {
                self.singular
            }
            fn negative_pivots(&self) -> usize {
                <$t>::negative_pivots(self)
            }
        }
    };
}
pub(crate) use impl_inertia;
