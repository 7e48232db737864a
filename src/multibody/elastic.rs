//! The elastic bodies' rotational part of `M^S` and `F^S`, laid out across the bodies.
//!
//! Every elastic body B_j runs the same arithmetic at every evaluation: its slopes
//! `φ_j = Σ_r s_r(z_j) q_xr`, `ψ_j` and their rates, the exponential map of its tilt, `J_r`,
//! its frame rates (`body::tilt_of`), and its Gram and force terms (`assembly::rotation_terms`).
//! Here the bodies' inertias and shape values are stored one array per quantity over the
//! bodies (structure of arrays, padded to a multiple of [`WIDE_LANES`] with bodies of no
//! inertia and no shape), and that arithmetic runs on [`Pack`]s of [`LANES`] bodies at a time
//! ([`WIDE_LANES`] when [`ElasticBodies::wide`] is set, for code compiled with AVX2), which the
//! compiler issues as packed instructions. Every lane does the scalar form's operations in its
//! order, and the bodies' terms are then added to `C` and `f_r` one body after the other in
//! the bodies' order, as the body-by-body form adds them: the result is the same bit for bit
//! (test against [`Body::tilt`] and `assembly::add_rotation`).

use super::assembly::{add_direct, rotation_terms, ShapeProducts, DIRECT_TERMS, MODAL_TERMS};
use super::body::{exp_coefficients, exp_series, tilt_of, Body, Frame, SERIES_BELOW};
use super::lanes::{Pack, Real, LANES, WIDE_LANES};
use super::reduced::Partitioned;

/// The elastic bodies' constants, one array per quantity over the bodies.
#[derive(Clone, Debug)]
pub(crate) struct ElasticBodies {
    /// Modes a plane, bodies, bodies padded to a multiple of [`WIDE_LANES`].
    n: usize,
    bodies: usize,
    padded: usize,
    diametral: Vec<f64>,
    polar: Vec<f64>,
    /// `s_r(z_j)`, mode-major (`r * padded + j`).
    s: Vec<f64>,
    /// The shape products of the modal contraction (`assembly`).
    shapes: ShapeProducts,
    /// Packs of [`WIDE_LANES`] bodies in place of [`LANES`]: the same numbers bit for bit,
    /// faster where the code runs with AVX2's 256-bit registers, slower on SSE2's.
    pub wide: bool,
}

/// The modal contraction's sums of one evaluation ([`ElasticBodies::add_rotation`]).
#[derive(Clone, Debug)]
pub(crate) struct ElasticWork {
    sums: Vec<f64>,
}

impl ElasticBodies {
    /// From the elastic bodies (the reference body left out), `n` modes a plane.
    pub fn new(bodies: &[Body], n: usize) -> Self {
        let nb = bodies.len();
        let padded = nb.div_ceil(WIDE_LANES) * WIDE_LANES;
        let column = |v: &dyn Fn(&Body) -> f64| -> Vec<f64> {
            let mut c: Vec<f64> = bodies.iter().map(v).collect();
            c.resize(padded, 0.0);
            c
        };
        let mut s = vec![0.0; n * padded];
        for (j, b) in bodies.iter().enumerate() {
            for r in 0..n {
                s[r * padded + j] = b.s[r];
            }
        }
        Self {
            n,
            bodies: nb,
            padded,
            diametral: column(&|b| b.diametral),
            polar: column(&|b| b.polar),
            s,
            shapes: ShapeProducts::new(bodies, n),
            wide: false,
        }
    }

    pub fn work(&self) -> ElasticWork {
        ElasticWork {
            sums: self.shapes.sums(),
        }
    }

    /// Adds every elastic body's rotational part of `C` and `f_r` at the frame `f` (no
    /// external torque on an elastic body), the modal rows and columns included: the terms of
    /// a pack of bodies are added lane by lane, body after body, into `C`, `f_r` and the modal
    /// contraction's sums (`assembly::ShapeProducts`).
    #[inline(always)]
    pub fn add_rotation(&self, f: &Frame, w: &mut ElasticWork, g: &mut Partitioned) {
        if self.wide {
            self.add_packs::<WIDE_LANES>(f, w, g);
        } else {
            self.add_packs::<LANES>(f, w, g);
        }
    }

    /// [`Self::add_rotation`] on packs of `W` bodies (`W` divides [`WIDE_LANES`]).
    #[inline(always)]
    fn add_packs<const W: usize>(&self, f: &Frame, w: &mut ElasticWork, g: &mut Partitioned) {
        w.sums.fill(0.0);
        for j0 in (0..self.bodies).step_by(W) {
            let (direct, modal) = self.pack_terms::<W>(f, j0);
            for l in 0..W.min(self.bodies - j0) {
                add_direct(&direct.map(|p| p.0[l]), g);
                self.shapes
                    .accumulate(j0 + l, &modal.map(|p| p.0[l]), &mut w.sums);
            }
        }
        self.shapes.finish(&w.sums, g);
    }

    /// The rotational terms of the bodies `j0 .. j0 + W`.
    #[inline(always)]
    fn pack_terms<const W: usize>(
        &self,
        f: &Frame,
        j0: usize,
    ) -> ([Pack<W>; DIRECT_TERMS], [Pack<W>; MODAL_TERMS]) {
        let zero = Pack::<W>::splat(0.0);
        let mut slopes = [zero; 4];
        for r in 0..self.n {
            let s = Pack::<W>::load(&self.s, r * self.padded + j0);
            for (v, q) in slopes
                .iter_mut()
                .zip([f.qx[r], f.qy[r], f.dqx[r], f.dqy[r]])
            {
                *v = *v + s * Pack::<W>::splat(q);
            }
        }
        let t = slopes[0] * slopes[0] + slopes[1] * slopes[1];
        let coefficients = if t.0.iter().all(|&x| x < SERIES_BELOW) {
            exp_series(t)
        } else {
            let lanes = t.0.map(exp_coefficients);
            std::array::from_fn(|k| Pack::<W>(std::array::from_fn(|l| lanes[l][k])))
        };
        let [wx, wy, _] = f.omega_n;
        let tilt = tilt_of(
            slopes,
            coefficients,
            [Pack::<W>::splat(wx), Pack::<W>::splat(wy)],
            Pack::<W>::splat(f.spin),
        );
        let dj = Pack::<W>::load(&self.diametral, j0);
        let dp = Pack::<W>::load(&self.polar, j0);
        rotation_terms(dj, dp, &tilt, [zero; 3])
    }
}

#[cfg(test)]
mod tests {
    use super::super::assembly::add_rotation;
    use super::*;

    /// The packed bodies add to `C` and `f_r` exactly what the body-by-body form adds, on packs
    /// of two and of four, for an odd number of bodies (padded lanes) and tilts on both sides of
    /// the series' switch.
    #[test]
    fn packed_bodies_equal_the_body_by_body_sum_bit_for_bit() {
        let n = 2;
        let bodies: Vec<Body> = (0..5)
            .map(|j| {
                let x = j as f64;
                Body {
                    mass: 1.0 + x,
                    diametral: 0.01 * (1.0 + 0.3 * x),
                    polar: 0.015 * (1.0 + 0.2 * x),
                    ell: 0.1 * x - 0.2,
                    u: vec![0.3 + 0.1 * x, -0.2 * x],
                    s: vec![1.5 - 0.7 * x, 2.0 + x * x],
                }
            })
            .collect();
        let mut elastic = ElasticBodies::new(&bodies, n);
        for (wide, amplitude) in [(false, 1e-5), (false, 0.2), (true, 1e-5), (true, 0.2)] {
            elastic.wide = wide;
            let q = [amplitude, -0.6 * amplitude, 0.3 * amplitude, amplitude];
            let dq = [0.7, -1.3, 2.1, 0.4];
            let f = Frame {
                r_o: [0.0; 3],
                v_o: [0.0; 3],
                r_n: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                omega_n: [0.3, -0.8, 0.0],
                spin: 900.0,
                qx: &q[..2],
                qy: &q[2..],
                dqx: &dq[..2],
                dqy: &dq[2..],
            };
            let mut packed = Partitioned::new(n, 10.0);
            let mut w = elastic.work();
            elastic.add_rotation(&f, &mut w, &mut packed);
            let mut single = Partitioned::new(n, 10.0);
            let mut terms = Vec::new();
            for b in &bodies {
                terms.extend(add_rotation(b, &b.tilt(&f), [0.0; 3], &mut single));
            }
            ShapeProducts::new(&bodies, n).add_modal(&terms, &mut single);
            let bits = |g: &Partitioned| -> Vec<u64> {
                g.c.iter().chain(&g.f_r).map(|v| v.to_bits()).collect()
            };
            assert_eq!(
                bits(&packed),
                bits(&single),
                "amplitude {amplitude}, wide {wide}"
            );
            assert!(packed.c[0] > 0.0 && packed.f_r.iter().any(|v| *v != 0.0));
        }
    }
}
