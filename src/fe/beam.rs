//! The Timoshenko beam element, cylindrical or tapered (linearly varying outer and inner
//! diameters): shear deformation (Cowper's coefficient), rotary inertia and gyroscopic coupling,
//! for one lateral plane.
//!
//! Plane coordinates `(w1, θ1, w2, θ2)`: translation and cross-section rotation at both ends,
//! `θ` taken positive in the sense of the slope `dw/dz` (the same matrices serve the x–z and y–z
//! planes; see `model.rs` for the global convention).
//!
//! The element uses the shape functions of the cylindrical Timoshenko element (Friswell et al.,
//! *Dynamics of Rotating Machines*, §5.4), `ξ = z / L`, with the shear parameter
//! `Φ = 12 E I_m / (κ G A_m L²)` of the mid-length section (`A_m`, `I_m`; κ of the mean diameter
//! ratio):
//!
//! ```text
//! (1+Φ) N_w = [1 − 3ξ² + 2ξ³ + Φ(1−ξ),  L(ξ − 2ξ² + ξ³ + Φ(ξ − ξ²)/2),
//!              3ξ² − 2ξ³ + Φξ,          L(ξ³ − ξ² − Φ(ξ − ξ²)/2)]
//! (1+Φ) N_θ = [6(ξ² − ξ)/L,  1 − 4ξ + 3ξ² + Φ(1−ξ),  6(ξ − ξ²)/L,  3ξ² − 2ξ + Φξ]
//! shear strain  γ = N_w' − N_θ = Φ/(1+Φ) [−1/L, −1/2, 1/L, −1/2]
//! ```
//!
//! and the energy integrals with the exact section properties along the element,
//! `A(z) = π (d_o² − d_i²)/4`, `I(z) = π (d_o⁴ − d_i⁴)/64`, `d(z)` linear:
//!
//! ```text
//! K   = ∫ E I N_θ'ᵀ N_θ' dz + κ G (∫ A dz) γᵀ γ
//! M_t = ∫ ρ A N_wᵀ N_w dz,   M_r = ∫ ρ I N_θᵀ N_θ dz,   G_p = 2 M_r   (ρ I_p = 2 ρ I)
//! ```
//!
//! The integrands are polynomials of degree ≤ 8 in `ξ`, so 5-point Gauss–Legendre quadrature
//! (exact to degree 9) evaluates them exactly. This is also the formulation ROSS uses for its
//! conical shaft elements, so the two agree to round-off. A cylindrical element uses the
//! closed forms of these integrals (the quadrature tends to them as the taper vanishes: tested
//! in `tests/suite/fe_tapered.rs`):
//!
//! ```text
//! K   = E I / ((1+Φ) L³) [12, 6L, −12, 6L; 6L, (4+Φ)L², −6L, (2−Φ)L²; …]
//! M_t = ρ A L / (840 (1+Φ)²) [m11 m12 m13 m14; …],  m11 = 312 + 588Φ + 280Φ²,
//!       m12 = (44 + 77Φ + 35Φ²) L, m13 = 108 + 252Φ + 140Φ², m14 = −(26 + 63Φ + 35Φ²) L,
//!       m22 = (8 + 14Φ + 7Φ²) L², m24 = −(6 + 14Φ + 7Φ²) L²
//! M_r = ρ I / (30 (1+Φ)² L) [r11 r12 r13 r14; …],  r11 = 36, r12 = (3 − 15Φ) L, r13 = −36,
//!       r22 = (4 + 5Φ + 10Φ²) L², r24 = (−1 − 5Φ + 5Φ²) L²
//! ```
//!
//! Convergence: the cylindrical shape functions do not solve the tapered beam's static equations,
//! so a mesh of tapered elements converges as h² in frequency (not h⁴ as cylinders do on a
//! cylinder), to the same limit as a mesh of stepped cylinders.
//!
//! Cowper's shear coefficient for an annulus of diameter ratio `m = d_i/d_o`:
//! `κ = 6 (1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν) m²)`.

use crate::input::{Material, ModelOptions};
use std::f64::consts::PI;

/// A 4×4 plane matrix.
pub type Mat4 = [[f64; 4]; 4];

/// One shaft element between two nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct BeamElement {
    /// Left node index.
    pub node: usize,
    pub length: f64,
    /// Outer diameter at the left node, m.
    pub outer_diameter: f64,
    /// Inner diameter at the left node, m.
    pub inner_diameter: f64,
    /// Outer diameter at the right node, m (= `outer_diameter` for a cylindrical element).
    pub outer_diameter_end: f64,
    /// Inner diameter at the right node, m (= `inner_diameter` for a cylindrical element).
    pub inner_diameter_end: f64,
    pub material: Material,
    pub options: ModelOptions,
}

/// 5-point Gauss–Legendre nodes and weights on [0, 1].
const GAUSS: [(f64, f64); 5] = [
    (0.046_910_077_030_668_004, 0.118_463_442_528_094_54),
    (0.230_765_344_947_158_45, 0.239_314_335_249_683_23),
    (0.5, 0.284_444_444_444_444_45),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_23),
    (0.953_089_922_969_332, 0.118_463_442_528_094_54),
];

impl BeamElement {
    /// A cylindrical element.
    pub fn cylinder(
        node: usize,
        length: f64,
        outer_diameter: f64,
        inner_diameter: f64,
        material: Material,
        options: ModelOptions,
    ) -> Self {
        Self {
            node,
            length,
            outer_diameter,
            inner_diameter,
            outer_diameter_end: outer_diameter,
            inner_diameter_end: inner_diameter,
            material,
            options,
        }
    }

    /// True when the diameters vary along the element.
    pub fn is_tapered(&self) -> bool {
        self.outer_diameter_end != self.outer_diameter
            || self.inner_diameter_end != self.inner_diameter
    }

    /// Outer and inner diameter at `ξ = z / L`.
    pub fn diameters_at(&self, xi: f64) -> (f64, f64) {
        let lerp = |a: f64, b: f64| a + (b - a) * xi;
        (
            lerp(self.outer_diameter, self.outer_diameter_end),
            lerp(self.inner_diameter, self.inner_diameter_end),
        )
    }

    /// Cross-section area at `ξ`, m².
    pub fn area_at(&self, xi: f64) -> f64 {
        let (o, i) = self.diameters_at(xi);
        PI / 4.0 * (o * o - i * i)
    }

    /// Second moment of area about a diameter at `ξ`, m⁴.
    pub fn second_moment_at(&self, xi: f64) -> f64 {
        let (o, i) = self.diameters_at(xi);
        PI / 64.0 * (o.powi(4) - i.powi(4))
    }

    /// Cross-section area at mid-length, m² (the area of a cylindrical element).
    pub fn area(&self) -> f64 {
        self.area_at(0.5)
    }

    /// Second moment of area at mid-length, m⁴.
    pub fn second_moment(&self) -> f64 {
        self.second_moment_at(0.5)
    }

    /// Cowper's shear coefficient of the annular section of mean diameters.
    pub fn shear_coefficient(&self) -> f64 {
        let nu = self.material.poisson_ratio;
        let m = (self.inner_diameter + self.inner_diameter_end)
            / (self.outer_diameter + self.outer_diameter_end);
        let a = (1.0 + m * m).powi(2);
        6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m * m)
    }

    /// The shear parameter `Φ = 12 E I_m / (κ G A_m L²)` (0 without shear deformation).
    pub fn shear_parameter(&self) -> f64 {
        if !self.options.shear {
            return 0.0;
        }
        12.0 * self.material.youngs_modulus * self.second_moment()
            / (self.shear_coefficient()
                * self.material.shear_modulus
                * self.area()
                * self.length.powi(2))
    }

    /// `∫₀¹ f(ξ) dξ` by the 5-point rule (exact for polynomials of degree ≤ 9).
    fn integrate(f: impl Fn(f64) -> f64) -> f64 {
        GAUSS.iter().map(|&(x, w)| w * f(x)).sum()
    }

    /// Mass of the element, `ρ ∫ A dz`, kg.
    pub fn mass(&self) -> f64 {
        if !self.is_tapered() {
            return self.material.density * self.area() * self.length;
        }
        self.material.density * self.length * Self::integrate(|x| self.area_at(x))
    }

    /// Distance of the element's centre of mass from its left node, m.
    pub fn mass_centre(&self) -> f64 {
        if !self.is_tapered() {
            return self.length / 2.0;
        }
        let first = Self::integrate(|x| self.area_at(x) * x);
        self.length * first / Self::integrate(|x| self.area_at(x))
    }

    /// `∫ ρ A (z − z_c)² dz` about the element's centre of mass, kg m² (`m L² / 12` when
    /// cylindrical): the translational part of its diametral inertia.
    pub fn translational_inertia(&self) -> f64 {
        if !self.is_tapered() {
            return self.mass() * self.length.powi(2) / 12.0;
        }
        let c = self.mass_centre() / self.length;
        self.material.density
            * self.length.powi(3)
            * Self::integrate(|x| self.area_at(x) * (x - c).powi(2))
    }

    /// `∫ ρ I dz`, kg m²: the cross-sections' own diametral inertia (half the polar inertia).
    pub fn section_inertia(&self) -> f64 {
        if !self.is_tapered() {
            return self.material.density * self.second_moment() * self.length;
        }
        self.material.density * self.length * Self::integrate(|x| self.second_moment_at(x))
    }

    /// `(1+Φ) N_w(ξ)`, `(1+Φ) N_θ(ξ)` and `(1+Φ) L dN_θ/dz`.
    fn shapes(&self, x: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let (l, p) = (self.length, self.shear_parameter());
        let (x2, x3) = (x * x, x * x * x);
        let nw = [
            1.0 - 3.0 * x2 + 2.0 * x3 + p * (1.0 - x),
            l * (x - 2.0 * x2 + x3 + 0.5 * p * (x - x2)),
            3.0 * x2 - 2.0 * x3 + p * x,
            l * (x3 - x2 - 0.5 * p * (x - x2)),
        ];
        let nt = [
            6.0 * (x2 - x) / l,
            1.0 - 4.0 * x + 3.0 * x2 + p * (1.0 - x),
            6.0 * (x - x2) / l,
            3.0 * x2 - 2.0 * x + p * x,
        ];
        let dnt = [
            6.0 * (2.0 * x - 1.0) / l,
            -4.0 + 6.0 * x - p,
            6.0 * (1.0 - 2.0 * x) / l,
            6.0 * x - 2.0 + p,
        ];
        (nw, nt, dnt)
    }

    /// `∫₀¹ w(ξ) a(ξ) a(ξ)ᵀ dξ` for the shape vector `a` picked by `pick` from [`Self::shapes`].
    fn gram(
        &self,
        weight: impl Fn(f64) -> f64,
        pick: impl Fn(([f64; 4], [f64; 4], [f64; 4])) -> [f64; 4],
    ) -> Mat4 {
        let mut m = [[0.0; 4]; 4];
        for &(x, w) in &GAUSS {
            let a = pick(self.shapes(x));
            let f = w * weight(x);
            for i in 0..4 {
                for j in 0..4 {
                    m[i][j] += f * a[i] * a[j];
                }
            }
        }
        m
    }

    /// Stiffness matrix `K` of one plane (bending and shear).
    pub fn stiffness(&self) -> Mat4 {
        let (l, p) = (self.length, self.shear_parameter());
        if !self.is_tapered() {
            let f = self.material.youngs_modulus * self.second_moment() / ((1.0 + p) * l.powi(3));
            let (a, b, c, d) = (12.0, 6.0 * l, (4.0 + p) * l * l, (2.0 - p) * l * l);
            let k = [[a, b, -a, b], [b, c, -b, d], [-a, -b, a, -b], [b, d, -b, c]];
            return scale(f, k);
        }
        let s = 1.0 / (1.0 + p);
        let e = self.material.youngs_modulus;
        // dz = L dξ and d/dz = (1/L) d/dξ: the Gram matrix of L dN_θ/dz carries 1/L.
        let bending = scale(
            e * s * s / l,
            self.gram(|x| self.second_moment_at(x), |(_, _, d)| d),
        );
        if p == 0.0 {
            return bending;
        }
        let kappa_g = self.shear_coefficient() * self.material.shear_modulus;
        let g = [-1.0 / l, -0.5, 1.0 / l, -0.5];
        let f = kappa_g * l * Self::integrate(|x| self.area_at(x)) * (p * s).powi(2);
        let mut k = bending;
        for i in 0..4 {
            for j in 0..4 {
                k[i][j] += f * g[i] * g[j];
            }
        }
        k
    }

    /// The element's deformation coordinates: its end rotations relative to the chord,
    /// `α = (θ1 − ψ, θ2 − ψ)` with `ψ = (w2 − w1) / L`, for plane coordinates `(w1, θ1, w2, θ2)`.
    /// Both vanish for a rigid motion (translation `(1, 0, 1, 0)`, rotation `(0, 1, L, 1)`).
    pub fn chord_rotations(&self, v: [f64; 4]) -> [f64; 2] {
        let psi = (v[2] - v[0]) / self.length;
        [v[1] - psi, v[3] - psi]
    }

    /// The stiffness in chord rotations, `K_α`, such that `vᵀ K v = αᵀ K_α α` for every `v`:
    /// the `(θ1, θ2)` rows and columns of `K`. Exact because `K` annihilates both rigid motions
    /// (`v = w1 (1, 0, 1, 0) + ψ (0, 1, L, 1) + α1 e_θ1 + α2 e_θ2`), which holds for the cylindrical,
    /// the shear-deformable and the tapered element alike: `N_θ'` and `γ` vanish on them.
    /// Cylindrical: `E I / ((1+Φ) L) [4+Φ, 2−Φ; 2−Φ, 4+Φ]`.
    pub fn chord_stiffness(&self) -> [[f64; 2]; 2] {
        let k = self.stiffness();
        [[k[1][1], k[1][3]], [k[3][1], k[3][3]]]
    }

    /// Translational mass matrix `M_t` of one plane.
    pub fn translational_mass(&self) -> Mat4 {
        let (l, p) = (self.length, self.shear_parameter());
        if !self.is_tapered() {
            let f = self.mass() / (840.0 * (1.0 + p).powi(2));
            let m11 = 312.0 + 588.0 * p + 280.0 * p * p;
            let m12 = (44.0 + 77.0 * p + 35.0 * p * p) * l;
            let m13 = 108.0 + 252.0 * p + 140.0 * p * p;
            let m14 = -(26.0 + 63.0 * p + 35.0 * p * p) * l;
            let m22 = (8.0 + 14.0 * p + 7.0 * p * p) * l * l;
            let m24 = -(6.0 + 14.0 * p + 7.0 * p * p) * l * l;
            let m = [
                [m11, m12, m13, m14],
                [m12, m22, -m14, m24],
                [m13, -m14, m11, -m12],
                [m14, m24, -m12, m22],
            ];
            return scale(f, m);
        }
        self.tapered_mass_form(|x| self.area_at(x), |(w, _, _)| w)
    }

    /// Rotary-inertia mass matrix `M_r` of one plane (zero when rotary inertia is off).
    pub fn rotary_mass(&self) -> Mat4 {
        if !self.options.rotary_inertia {
            return [[0.0; 4]; 4];
        }
        self.rotary_form()
    }

    /// `∫ ρ I N_θᵀ N_θ dz`: the rotary form, shared by `M_r` and `G_p`.
    fn rotary_form(&self) -> Mat4 {
        let (l, p) = (self.length, self.shear_parameter());
        if !self.is_tapered() {
            let f = self.material.density * self.second_moment() / (30.0 * (1.0 + p).powi(2) * l);
            let r12 = (3.0 - 15.0 * p) * l;
            let r22 = (4.0 + 5.0 * p + 10.0 * p * p) * l * l;
            let r24 = (-1.0 - 5.0 * p + 5.0 * p * p) * l * l;
            let r = [
                [36.0, r12, -36.0, r12],
                [r12, r22, -r12, r24],
                [-36.0, -r12, 36.0, -r12],
                [r12, r24, -r12, r22],
            ];
            return scale(f, r);
        }
        self.tapered_mass_form(|x| self.second_moment_at(x), |(_, t, _)| t)
    }

    /// `ρ L / (1 + Φ)² ∫₀¹ w(ξ) a(ξ) a(ξ)ᵀ dξ`: a mass form of a tapered element, [`Self::gram`]
    /// of the section property `weight` (area or second moment) and the shape vector `pick`.
    fn tapered_mass_form(
        &self,
        weight: impl Fn(f64) -> f64,
        pick: impl Fn(([f64; 4], [f64; 4], [f64; 4])) -> [f64; 4],
    ) -> Mat4 {
        let (l, p) = (self.length, self.shear_parameter());
        let s = 1.0 / (1.0 + p);
        scale(self.material.density * l * s * s, self.gram(weight, pick))
    }

    /// Mass matrix of one plane, `M_t + M_r`.
    pub fn mass_matrix(&self) -> Mat4 {
        add(self.translational_mass(), self.rotary_mass())
    }

    /// Gyroscopic plane matrix per unit speed, `G_p = 2 M_r` (zero when gyroscopics are off).
    /// It enters the x-plane rows as `+Ω G_p ẏ` and the y-plane rows as `−Ω G_p ẋ`.
    pub fn gyroscopic(&self) -> Mat4 {
        if !self.options.gyroscopic {
            return [[0.0; 4]; 4];
        }
        scale(2.0, self.rotary_form())
    }
}

fn scale(f: f64, mut m: Mat4) -> Mat4 {
    m.iter_mut().flatten().for_each(|v| *v *= f);
    m
}

fn add(mut a: Mat4, b: Mat4) -> Mat4 {
    for (r, s) in a.iter_mut().zip(b) {
        for (x, y) in r.iter_mut().zip(s) {
            *x += y;
        }
    }
    a
}
