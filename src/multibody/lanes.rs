//! The arithmetic of one body written once for a scalar and for a pack of bodies.
//!
//! The ten elastic bodies of an EROM run the same tilt and Gram arithmetic (`body`,
//! `assembly`) with different numbers. [`Real`] is the few operations that arithmetic uses;
//! `f64` is one body, [`Pack`] is `W` bodies side by side (structure of arrays), so the
//! compiler issues each operation as one packed instruction over the bodies: [`LANES`] = 2 on
//! x86-64's baseline SSE2 (`mulpd`, `addpd`: two `f64` a register), [`WIDE_LANES`] = 4 in the
//! sample loop's AVX2 copy (`vmulpd`, `vaddpd` on 256-bit registers). Each lane does the very
//! operations of the scalar form in the same order: a pack's result equals the scalar result
//! of each of its bodies bit for bit, whatever its width (Rust does not contract `a * b + c`
//! into a fused multiply-add).
//! Written by hand: `std::simd` is not stable and the only operations needed are the four
//! below, which LLVM vectorises from fixed-length lane loops.

use std::ops::{Add, Mul, Neg, Sub};

/// Bodies per [`Pack`] of the baseline code: the width of an SSE2 register in `f64`.
pub(crate) const LANES: usize = 2;

/// Bodies per [`Pack`] of the AVX2 code: the width of a 256-bit register in `f64`.
pub(crate) const WIDE_LANES: usize = 4;

/// The operations the body arithmetic needs, on one value or one lane each.
pub(crate) trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
}

/// `W` bodies' values of one quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pack<const W: usize = LANES>(pub [f64; W]);

impl<const W: usize> Pack<W> {
    /// The lanes `j0 .. j0 + W` of `v` (padded to a multiple of `W`).
    #[inline(always)]
    pub fn load(v: &[f64], j0: usize) -> Self {
        Pack(std::array::from_fn(|l| v[j0 + l]))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const W: usize> $tr for Pack<W> {
            type Output = Pack<W>;
            #[inline(always)]
            fn $f(self, o: Pack<W>) -> Pack<W> {
                Pack(std::array::from_fn(|l| self.0[l] $op o.0[l]))
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl<const W: usize> Neg for Pack<W> {
    type Output = Pack<W>;
    #[inline(always)]
    fn neg(self) -> Pack<W> {
        Pack(self.0.map(|x| -x))
    }
}

impl<const W: usize> Real for Pack<W> {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Pack([v; W])
    }
}

/// `Σ c_k t^k` by Horner's rule from the highest coefficient (the series of
/// `body::exp_coefficients`).
#[inline(always)]
pub(crate) fn horner<T: Real>(c: &[f64], t: T) -> T {
    c.iter()
        .rev()
        .fold(T::splat(0.0), |acc, &ci| acc * t + T::splat(ci))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of a pack's operations equals the scalar operation on that lane, bit for
    /// bit: the property the packed body arithmetic rests on.
    #[test]
    fn lanes_are_the_scalar_arithmetic() {
        let a = Pack([0.1, -3.7e-5]);
        let b = Pack([2.9, 1.0 / 3.0]);
        let r = (a * b + b) - (-a) * a;
        for l in 0..LANES {
            let (x, y) = (a.0[l], b.0[l]);
            assert_eq!(r.0[l].to_bits(), ((x * y + y) - (-x) * x).to_bits());
        }
        let c = [1.0, -1.0 / 6.0, 1.0 / 120.0];
        let h = horner(&c, a);
        for l in 0..LANES {
            assert_eq!(h.0[l].to_bits(), horner(&c, a.0[l]).to_bits());
            let t = a.0[l];
            assert_eq!(h.0[l].to_bits(), ((c[2] * t + c[1]) * t + c[0]).to_bits());
        }
    }
}
