//! The Timoshenko beam element: shear deformation (Cowper's coefficient), rotary inertia and
//! gyroscopic coupling, for one lateral plane.
//!
//! Plane coordinates `(w1, θ1, w2, θ2)`: translation and cross-section rotation at both ends,
//! `θ` taken positive in the sense of the slope `dw/dz` (the same matrices serve the x–z and y–z
//! planes; see `model.rs` for the global convention). With `Φ = 12 E I / (κ G A L²)`
//! (Friswell et al., *Dynamics of Rotating Machines*, §5.4):
//!
//! ```text
//! K   = E I / ((1+Φ) L³) [ 12   6L         −12   6L
//!                          6L   (4+Φ)L²    −6L   (2−Φ)L²
//!                          −12  −6L         12   −6L
//!                          6L   (2−Φ)L²    −6L   (4+Φ)L² ]
//! M_t = ρ A L / (840 (1+Φ)²) [m11 m12 m13 m14; …],  m11 = 312 + 588Φ + 280Φ²,
//!       m12 = (44 + 77Φ + 35Φ²) L, m13 = 108 + 252Φ + 140Φ², m14 = −(26 + 63Φ + 35Φ²) L,
//!       m22 = (8 + 14Φ + 7Φ²) L², m24 = −(6 + 14Φ + 7Φ²) L²
//! M_r = ρ I / (30 (1+Φ)² L) [r11 r12 r13 r14; …],  r11 = 36, r12 = (3 − 15Φ) L, r13 = −36,
//!       r22 = (4 + 5Φ + 10Φ²) L², r24 = (−1 − 5Φ + 5Φ²) L²
//! G_p = 2 M_r        (polar inertia per length ρ I_p = 2 ρ I)
//! ```
//!
//! Cowper's shear coefficient for an annulus of diameter ratio `m = d_i/d_o`:
//! `κ = 6 (1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν) m²)`.

use crate::input::{Material, ModelOptions};

/// A 4×4 plane matrix.
pub type Mat4 = [[f64; 4]; 4];

/// One shaft element between two nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct BeamElement {
    /// Left node index.
    pub node: usize,
    pub length: f64,
    pub outer_diameter: f64,
    pub inner_diameter: f64,
    pub material: Material,
    pub options: ModelOptions,
}

impl BeamElement {
    /// Cross-section area, m².
    pub fn area(&self) -> f64 {
        std::f64::consts::PI / 4.0 * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2))
    }

    /// Second moment of area about a diameter, m⁴.
    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI / 64.0 * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4))
    }

    /// Cowper's shear coefficient of the annular section.
    pub fn shear_coefficient(&self) -> f64 {
        let nu = self.material.poisson_ratio;
        let m = self.inner_diameter / self.outer_diameter;
        let a = (1.0 + m * m).powi(2);
        6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m * m)
    }

    /// The shear parameter `Φ = 12 E I / (κ G A L²)` (0 without shear deformation).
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

    /// Mass of the element, kg.
    pub fn mass(&self) -> f64 {
        self.material.density * self.area() * self.length
    }

    /// Stiffness matrix `K` of one plane.
    pub fn stiffness(&self) -> Mat4 {
        let (l, p) = (self.length, self.shear_parameter());
        let f = self.material.youngs_modulus * self.second_moment() / ((1.0 + p) * l.powi(3));
        let (a, b, c, d) = (12.0, 6.0 * l, (4.0 + p) * l * l, (2.0 - p) * l * l);
        scale(
            f,
            [[a, b, -a, b], [b, c, -b, d], [-a, -b, a, -b], [b, d, -b, c]],
        )
    }

    /// Translational mass matrix `M_t` of one plane.
    pub fn translational_mass(&self) -> Mat4 {
        let (l, p) = (self.length, self.shear_parameter());
        let f = self.mass() / (840.0 * (1.0 + p).powi(2));
        let m11 = 312.0 + 588.0 * p + 280.0 * p * p;
        let m12 = (44.0 + 77.0 * p + 35.0 * p * p) * l;
        let m13 = 108.0 + 252.0 * p + 140.0 * p * p;
        let m14 = -(26.0 + 63.0 * p + 35.0 * p * p) * l;
        let m22 = (8.0 + 14.0 * p + 7.0 * p * p) * l * l;
        let m24 = -(6.0 + 14.0 * p + 7.0 * p * p) * l * l;
        scale(
            f,
            [
                [m11, m12, m13, m14],
                [m12, m22, -m14, m24],
                [m13, -m14, m11, -m12],
                [m14, m24, -m12, m22],
            ],
        )
    }

    /// Rotary-inertia mass matrix `M_r` of one plane (zero when rotary inertia is off).
    pub fn rotary_mass(&self) -> Mat4 {
        if !self.options.rotary_inertia {
            return [[0.0; 4]; 4];
        }
        self.rotary_form()
    }

    /// `ρ I / (30 (1+Φ)² L) [r]`: the rotary form, shared by `M_r` and `G_p`.
    fn rotary_form(&self) -> Mat4 {
        let (l, p) = (self.length, self.shear_parameter());
        let f = self.material.density * self.second_moment() / (30.0 * (1.0 + p).powi(2) * l);
        let r12 = (3.0 - 15.0 * p) * l;
        let r22 = (4.0 + 5.0 * p + 10.0 * p * p) * l * l;
        let r24 = (-1.0 - 5.0 * p + 5.0 * p * p) * l * l;
        scale(
            f,
            [
                [36.0, r12, -36.0, r12],
                [r12, r22, -r12, r24],
                [-36.0, -r12, 36.0, -r12],
                [r12, r24, -r12, r22],
            ],
        )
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
