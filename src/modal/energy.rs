//! The strain energy of a plane vector from the elements' deformation coordinates, and the
//! accurate Rayleigh quotient of a plane mode built on it.
//!
//! Every beam element's stiffness annihilates its two rigid motions, so with the end rotations
//! relative to the chord, `α_e = (θ1 − ψ, θ2 − ψ)`, `ψ = (w2 − w1)/ℓ` (`fe/beam.rs`), the plane
//! stiffness form splits exactly into
//!
//! ```text
//! vᵀ (K_p + K_s) v = Σ_e α_eᵀ K_α,e α_e + Σ_b k_b w_b²,      λ(v) = vᵀ (K_p + K_s) v / vᵀ M_p v,
//! ```
//!
//! `K_α,e` the `(θ1, θ2)` block of the element's stiffness and `k_b` the isotropic support
//! stiffness at node `b`. Both are the same number in exact arithmetic; in floating point they are
//! not. The assembled form sums entries of size `EI/ℓ³` that cancel to what a smooth mode stores,
//! `~EI/L³`: its rounding is `ε λ_max`, relative `ε (L/ℓ)⁴`. Here the cancellation is confined to
//! the differences `α_e ≈ ℓ w''`, which cost `ε / (kℓ)²` relative (`k` the mode's wavenumber), and
//! the sum that follows is of positive terms: the form is accurate to `~ε (L/ℓ)²`. The mass form
//! `vᵀ M_p v` has no such cancellation. The quotient is stationary at an eigenvector, so an
//! eigenvector with error `δ` gives the eigenvalue to `O(δ²)`: the plane modes' frequencies
//! (`basis.rs`) are taken from it, which removes the `ε λ_max` floor of every solver that sees only
//! the assembled `K` (measured on the free-free beam: `BENCHMARKS.md`, "Beam accuracy at scale").
//!
//! No crate does this because it cannot: an eigensolver (faer, LAPACK, ARPACK, and the dense and
//! sparse solves ROSS makes through scipy) receives the assembled matrices, from which the
//! elements' null spaces are gone; only the FE code that built them knows the element structure.

use crate::fe::{BeamElement, FeModel};
use crate::linalg::band::SymBand;
use faer::{Col, ColRef, Mat};

/// The stiffness of a model as element deformation forms plus the supports.
pub(crate) struct StrainForm<'a> {
    elements: Vec<(&'a BeamElement, [[f64; 2]; 2])>,
    /// Isotropic plane stiffness of the supports (diagonal band).
    supports: SymBand,
    /// The rigid motions the supports leave free, `M_p`-orthonormal, with `M_p` times each.
    rigid: Vec<(Col<f64>, Col<f64>)>,
}

impl<'a> StrainForm<'a> {
    /// The form of `model` whose isotropic supports act on the nodes `supported` (distinct).
    ///
    /// The rigid motions of the plane, translation `(w, θ) = (1, 0)` and rotation `(z, 1)`, are
    /// exact null vectors of this form; those that leave every supported node at rest (two for a
    /// free rotor, the rotation about the one supported node, else none) are kept to be removed
    /// from a vector before its quotient is taken.
    pub fn new(model: &'a FeModel, supported: &[usize]) -> Self {
        let z = &model.mesh.nodes;
        let n = model.mp.n();
        let motion = |about: f64, slope: f64, shift: f64| {
            Col::from_fn(n, |i| {
                if i % 2 == 0 {
                    about + slope * (z[i / 2] - shift)
                } else {
                    slope
                }
            })
        };
        let free: Vec<Col<f64>> = match supported {
            [] => vec![motion(1.0, 0.0, 0.0), motion(0.0, 1.0, z[0])],
            [b] => vec![motion(0.0, 1.0, z[*b])],
            _ => vec![],
        };
        let mut rigid: Vec<(Col<f64>, Col<f64>)> = Vec::new();
        for mut r in free {
            for (q, mq) in &rigid {
                let c = dot(mq.as_ref(), r.as_ref());
                r -= c * q;
            }
            let mr = col_of(&model.mp.mul(&mat_of(r.as_ref())));
            let s = 1.0 / dot(mr.as_ref(), r.as_ref()).sqrt();
            rigid.push((s * &r, s * &mr));
        }
        Self {
            elements: model
                .elements
                .iter()
                .map(|e| (e, e.chord_stiffness()))
                .collect(),
            supports: model.support_plane_stiffness(),
            rigid,
        }
    }

    /// `vᵀ K_p v` of the shaft alone, element by element in chord rotations (twice its strain
    /// energy), for a plane vector `v`.
    pub fn shaft(&self, v: ColRef<'_, f64>) -> f64 {
        self.elements
            .iter()
            .map(|(e, k)| {
                let i = 2 * e.node;
                let a = e.chord_rotations([v[i], v[i + 1], v[i + 2], v[i + 3]]);
                k[0][0] * a[0] * a[0] + 2.0 * k[0][1] * a[0] * a[1] + k[1][1] * a[1] * a[1]
            })
            .sum()
    }

    /// `vᵀ (K_p + K_s) v`.
    pub fn total(&self, v: ColRef<'_, f64>) -> f64 {
        self.shaft(v) + band_form(&self.supports, v)
    }

    /// `λ(v) = vᵀ (K_p + K_s) v / vᵀ M v`, s⁻², of `v` with its rigid-motion components removed
    /// (`v − Σ r (rᵀ M v)`): an elastic mode's shape carries them to the solver's round-off, and
    /// each pulls the quotient towards 0 by its square (what limited the quotient otherwise:
    /// −1.6e-7 on the first mode of the 5000-element free-free beam, −1.5e-3 at 20000).
    pub fn rayleigh_quotient(&self, v: ColRef<'_, f64>, mass: &SymBand) -> f64 {
        let mut x = v.to_owned();
        for (r, mr) in &self.rigid {
            let c = dot(mr.as_ref(), v);
            x -= c * r;
        }
        self.total(x.as_ref()) / band_form(mass, x.as_ref())
    }
}

fn dot(a: ColRef<'_, f64>, b: ColRef<'_, f64>) -> f64 {
    (0..a.nrows()).map(|i| a[i] * b[i]).sum()
}

fn mat_of(v: ColRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(v.nrows(), 1, |i, _| v[i])
}

fn col_of(m: &Mat<f64>) -> Col<f64> {
    Col::from_fn(m.nrows(), |i| m[(i, 0)])
}

/// `vᵀ A v` for a symmetric banded `A`.
pub(crate) fn band_form(a: &SymBand, v: ColRef<'_, f64>) -> f64 {
    (0..a.n())
        .map(|i| {
            let off: f64 = (i.saturating_sub(a.kd())..i)
                .map(|j| a.get(i, j) * v[j])
                .sum();
            v[i] * (a.get(i, i) * v[i] + 2.0 * off)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::FeModel;

    /// A steel rotor: `[model]` options, then `body` (shafts and supports).
    fn rotor(options: &str, body: &str) -> FeModel {
        let text = format!(
            "[model]\n{options}\n[[material]]\nname = \"steel\"\ndensity = 7850.0\n\
             youngs_modulus = 2.1e11\npoisson_ratio = 0.3\n{body}"
        );
        FeModel::new(&crate::input::parse_rotor(&text, "energy.toml").unwrap())
    }

    /// A stepped rotor: a cylinder, then a tapered hollow section, `elements` each.
    fn model(options: &str, extra: &str, elements: usize) -> FeModel {
        let shaft = |length: f64, od: &str| {
            format!(
                "[[shaft]]\nlength = {length}\n{od}\nmaterial = \"steel\"\nelements = {elements}\n"
            )
        };
        let body = shaft(0.4, "outer_diameter = 0.05")
            + &shaft(
                0.3,
                "outer_diameter = 0.08\nouter_diameter_end = 0.04\ninner_diameter = 0.01",
            )
            + extra;
        rotor(options, &body)
    }

    const SUPPORTS: &str = "
[[bearing]]
z = 0.1
kxx = 3e7
kyy = 1e7
[[bearing]]
z = 0.6
kxx = 2e8
kyy = 2e8
";

    /// Pseudo-random plane vector, entries in (−0.5, 0.5), rotations scaled by 1/ℓ.
    fn random(n: usize, seed: u64) -> Col<f64> {
        let mut s = seed;
        Col::from_fn(n, |i| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let r = ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
            if i % 2 == 0 {
                r
            } else {
                r * 40.0
            }
        })
    }

    /// Each element's stiffness annihilates the rigid translation `(1, 0, 1, 0)` and rotation
    /// `(0, 1, ℓ, 1)` to round-off (relative 1e-13 of `‖K‖`), cylindrical and tapered, with and
    /// without shear: the premise of the chord-rotation form.
    #[test]
    fn element_stiffness_annihilates_rigid_motions() {
        for options in ["shear = false", "shear = true"] {
            let m = model(options, "", 3);
            assert!(m.elements.iter().any(|e| e.is_tapered()));
            for e in &m.elements {
                let k = e.stiffness();
                let norm = k.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
                let l = e.length;
                for r in [[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, l, 1.0]] {
                    let scale = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    for row in &k {
                        let f: f64 = row.iter().zip(&r).map(|(a, b)| a * b).sum();
                        assert!(f.abs() < 1e-13 * norm * scale, "{options}: K R = {f}");
                    }
                    assert_eq!(e.chord_rotations(r), [0.0, 0.0]);
                }
            }
        }
    }

    /// The identity: `Σ_e α_eᵀ K_α α_e + Σ_b k_b w_b² = vᵀ (K_p + K_s) v` for random `v` on a
    /// coarse stepped, tapered, supported rotor (Timoshenko and Euler-Bernoulli) to 1e-12
    /// relative: round-off of the assembled form on 6 elements is ~1e-14.
    #[test]
    fn strain_form_equals_assembled_form() {
        for options in ["shear = false\nrotary_inertia = false", ""] {
            let m = model(options, SUPPORTS, 3);
            let form = StrainForm::new(&m, &[]);
            let k = m.plane_stiffness();
            for seed in 1..6 {
                let v = random(m.mp.n(), seed);
                let x = Mat::from_fn(v.nrows(), 1, |i, _| v[i]);
                let assembled = band_form(&k, v.as_ref());
                let by_mul = (x.transpose() * k.mul(&x))[(0, 0)];
                let ours = form.total(v.as_ref());
                assert!((assembled / by_mul - 1.0).abs() < 1e-13);
                assert!(
                    (ours / assembled - 1.0).abs() < 1e-12,
                    "{options}: {ours} vs {assembled}"
                );
            }
        }
    }

    /// The accuracy: on the 5000-element Euler-Bernoulli beam (1 m, uniform) the quadratic
    /// `w = z² − z/2` (`θ = 2z − 1/2`), which the cubic element reproduces exactly, has the
    /// strain form `∫ EI w''² dz = 4 EI L`. The chord-rotation form returns it to 1e-11 (its error
    /// is `~ε N² = 5e-9` at worst, far smaller here as `α_e` is the same on every element); the
    /// assembled form, whose error is `~ε N⁴` at worst, is off by more than 1e-4 (asserted): the
    /// accuracy advantage.
    #[test]
    fn strain_form_is_accurate_on_a_smooth_vector() {
        let m = rotor(
            "shear = false\nrotary_inertia = false\ngyroscopic = false",
            "[[shaft]]\nlength = 1.0\nouter_diameter = 0.05\nmaterial = \"steel\"\nelements = 5000\n",
        );
        let z = &m.mesh.nodes;
        let v = Col::from_fn(m.mp.n(), |i| {
            let z = z[i / 2];
            if i % 2 == 0 {
                z * z - 0.5 * z
            } else {
                2.0 * z - 0.5
            }
        });
        let el = &m.elements[0];
        let exact = 4.0 * el.material.youngs_modulus * el.second_moment() * 1.0;
        let ours = StrainForm::new(&m, &[]).shaft(v.as_ref());
        let assembled = band_form(&m.kp, v.as_ref());
        let (e_ours, e_asm) = ((ours / exact - 1.0).abs(), (assembled / exact - 1.0).abs());
        eprintln!("chord-rotation form {e_ours:e}, assembled {e_asm:e}");
        assert!(e_ours < 1e-11, "chord-rotation form: {e_ours:e}");
        assert!(e_asm > 1e-4, "assembled form: {e_asm:e}");
    }

    /// The quotient ignores the rigid motions the supports leave free: adding any translation
    /// and rotation to a vector of the free rotor, or any rotation about the one supported node,
    /// leaves it unchanged to 1e-12 (round-off of the projection); the rigid motions themselves
    /// store no energy (1e-12 of a random vector's).
    #[test]
    fn rayleigh_quotient_ignores_rigid_motions() {
        let one = "[[bearing]]\nz = 0.1\nkxx = 3e7\nkyy = 3e7\n";
        for extra in ["", one] {
            let m = model("", extra, 4);
            let supported: Vec<usize> = m.bearings.iter().map(|b| b.node).collect();
            let form = StrainForm::new(&m, &supported);
            let z = &m.mesh.nodes;
            let pivot = supported.first().map_or(0.0, |&b| z[b]);
            let motion = |a: f64, b: f64| {
                Col::from_fn(m.mp.n(), |i| {
                    if i % 2 == 0 {
                        a + b * (z[i / 2] - pivot)
                    } else {
                        b
                    }
                })
            };
            let v = random(m.mp.n(), 7);
            let q = form.rayleigh_quotient(v.as_ref(), &m.mp);
            let energy = form.total(v.as_ref());
            let free = if supported.is_empty() {
                vec![(0.3, 0.0), (0.0, 2.0), (-0.4, 1.5)]
            } else {
                vec![(0.0, 2.0), (0.0, -0.7)]
            };
            for (a, b) in free {
                let r = motion(a, b);
                assert!(form.total(r.as_ref()).abs() < 1e-12 * energy);
                let moved = &v + &r;
                let qm = form.rayleigh_quotient(moved.as_ref(), &m.mp);
                assert!((qm / q - 1.0).abs() < 1e-12, "{extra:?}: {qm} vs {q}");
            }
        }
    }
}
