//! The linear EROM, both planes: `M q̈ + (D + Ω G) q̇ + K q = B f`, `y = C q`, in
//! `q = (x_A, φ_A, q_x1..q_xn, y_A, ψ_A, q_y1..q_yn)` (`φ_A`, `ψ_A` the tilts of the reference
//! body in the x–z and y–z planes, positive as `dx/dz`, `dy/dz`: the FE convention).
//!
//! Assembled from the identified bodies through the kinematics of docs/method.md §2, not assumed:
//! with `t_j = (1, ℓ_j, u_1j..u_nj)` and `b_j = (0, 1, s_1j..s_nj)`,
//! `M_p = M_A t_A t_Aᵀ + J_A e_φ e_φᵀ + Σ_j (m_j t_j t_jᵀ + J_j b_j b_jᵀ)`,
//! `G_p = P_A e_φ e_φᵀ + Σ_j P_j b_j b_jᵀ` (entering the x rows as `+Ω G_p ẏ`),
//! `K_p = diag(0, 0, μ_r ω_r²)`, `D_p = diag(0, 0, 2 ζ μ_r ω_r)`.
//! A force at any z enters through `(1, z − z_G, u_1(z)..u_n(z))`, the displacement at z is read
//! the same way (FE shapes interpolated between nodes by `Mesh::translation_weights`).

use super::identify::Erom;
use faer::Mat;

/// The linear EROM.
#[derive(Clone, Debug)]
pub struct LinearErom {
    pub m: Mat<f64>,
    /// Gyroscopic matrix per unit spin speed (skew-symmetric).
    pub g: Mat<f64>,
    pub k: Mat<f64>,
    pub d: Mat<f64>,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// The plane matrices `M_p`, `G_p`, `K_p`, `D_p` (one plane, `2 + n` square).
    pub plane: [Mat<f64>; 4],
    cg_z: f64,
    /// The mass properties of the FE rotor the EROM reproduces.
    target: crate::fe::MassProperties,
    /// Per retained mode, its FE plane shape.
    shapes: Vec<Vec<f64>>,
    mesh: crate::fe::Mesh,
}

/// Lateral direction of a force or displacement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    X,
    Y,
}

impl LinearErom {
    pub fn new(erom: &Erom) -> Self {
        let n = erom.n_modes();
        let p = 2 + n;
        let outer = |v: &[f64], w: f64, m: &mut Mat<f64>| {
            for a in 0..p {
                for b in 0..p {
                    m[(a, b)] += w * v[a] * v[b];
                }
            }
        };
        let mut mp = Mat::<f64>::zeros(p, p);
        let mut gp = Mat::<f64>::zeros(p, p);
        let a = &erom.reference;
        let mut t_a = vec![0.0; p];
        t_a[0] = 1.0;
        t_a[1] = a.distance_m;
        let mut e_phi = vec![0.0; p];
        e_phi[1] = 1.0;
        outer(&t_a, a.mass_kg, &mut mp);
        outer(&e_phi, a.inertia_x_kg_m2, &mut mp);
        outer(&e_phi, a.inertia_z_kg_m2, &mut gp);
        for (j, el) in erom.elements.iter().enumerate() {
            let mut t = vec![1.0, el.distance_m];
            t.extend(erom.modes.iter().map(|m| m.u[j]));
            let mut b = vec![0.0, 1.0];
            b.extend(erom.modes.iter().map(|m| m.s[j]));
            outer(&t, el.mass_kg, &mut mp);
            outer(&b, el.inertia_x_kg_m2, &mut mp);
            outer(&b, el.inertia_z_kg_m2, &mut gp);
        }
        let mut kp = Mat::<f64>::zeros(p, p);
        let mut dp = Mat::<f64>::zeros(p, p);
        for (r, m) in erom.modes.iter().enumerate() {
            kp[(2 + r, 2 + r)] = m.modal_mass_kg * m.omega_rad_s * m.omega_rad_s;
            dp[(2 + r, 2 + r)] = 2.0 * erom.damping_ratio * m.modal_mass_kg * m.omega_rad_s;
        }
        let both = |x: &Mat<f64>| {
            Mat::from_fn(2 * p, 2 * p, |i, j| {
                if (i < p) == (j < p) {
                    x[(i % p, j % p)]
                } else {
                    0.0
                }
            })
        };
        let g = Mat::from_fn(2 * p, 2 * p, |i, j| match (i < p, j < p) {
            (true, false) => gp[(i, j - p)],
            (false, true) => -gp[(i - p, j)],
            _ => 0.0,
        });
        let mut coordinates = vec!["x_A".to_string(), "phi_A".to_string()];
        coordinates.extend((0..n).map(|r| Self::modal_coordinate(Direction::X, r)));
        coordinates.extend(["y_A".to_string(), "psi_A".to_string()]);
        coordinates.extend((0..n).map(|r| Self::modal_coordinate(Direction::Y, r)));
        Self {
            m: both(&mp),
            g,
            k: both(&kp),
            d: both(&dp),
            coordinates,
            plane: [mp, gp, kp, dp],
            cg_z: erom.target.cg_z_m,
            target: erom.target,
            shapes: erom.modes.iter().map(|m| m.shape.clone()).collect(),
            mesh: erom.mesh.clone(),
        }
    }

    /// The name of the elastic modal coordinate of retained mode `r` (from 0) in one plane:
    /// `q_x1`, `q_y1`, ...
    pub fn modal_coordinate(dir: Direction, r: usize) -> String {
        let plane = match dir {
            Direction::X => "x",
            Direction::Y => "y",
        };
        format!("q_{plane}{}", r + 1)
    }

    /// The mass properties of the FE rotor the EROM reproduces.
    pub fn mass_properties(&self) -> &crate::fe::MassProperties {
        &self.target
    }

    /// Number of coordinates, `2 (2 + n)`.
    pub fn n_dof(&self) -> usize {
        self.m.nrows()
    }

    /// The row `(1, z − z_G, u_1(z)..u_n(z))` placed in the plane of `dir`: the generalised
    /// force of a unit force at `z`, and the displacement at `z`. None outside the rotor.
    pub fn station_row(&self, z: f64, dir: Direction) -> Option<Vec<f64>> {
        let w = self.mesh.translation_weights(z)?;
        let p = 2 + self.shapes.len();
        let off = if dir == Direction::X { 0 } else { p };
        let mut row = vec![0.0; 2 * p];
        row[off] = 1.0;
        row[off + 1] = z - self.cg_z;
        for (r, shape) in self.shapes.iter().enumerate() {
            row[off + 2 + r] = w.iter().map(|&(i, c)| c * shape[i]).sum();
        }
        Some(row)
    }
}

impl LinearErom {
    /// Natural frequencies (Hz) and whirl at spin `omega_rad_s`, from the complex-plane form
    /// `M_p ẅ + (D_p − i Ω G_p) ẇ + K_p w = 0` (`w = x + i y`): `Im λ > 0` is forward whirl.
    /// The zero roots of the rigid motions without stiffness are left out. Lowest first.
    pub fn frequencies(
        &self,
        omega_rad_s: f64,
    ) -> Result<Vec<(f64, crate::modal::Whirl)>, crate::modal::ModalError> {
        use crate::linalg::dense::solve_nonsingular;
        use faer::c64;
        let [mp, gp, kp, dp] = &self.plane;
        let p = mp.nrows();
        let minv = |rhs: &Mat<f64>| {
            solve_nonsingular(mp.as_ref(), rhs.as_ref())
                .ok_or(crate::modal::ModalError::MassNotPositive)
        };
        let (minv_k, minv_d, minv_g) = (minv(kp)?, minv(dp)?, minv(gp)?);
        let a = Mat::from_fn(2 * p, 2 * p, |i, j| match (i < p, j < p) {
            (true, true) => c64::new(0.0, 0.0),
            (true, false) => c64::new(if i == j - p { 1.0 } else { 0.0 }, 0.0),
            (false, true) => c64::new(-minv_k[(i - p, j)], 0.0),
            (false, false) => c64::new(
                -minv_d[(i - p, j - p)],
                omega_rad_s * minv_g[(i - p, j - p)],
            ),
        });
        let vals = a
            .eigenvalues()
            .map_err(|_| crate::modal::ModalError::NoConvergence)?;
        let lowest = self.plane[2]
            .diagonal()
            .column_vector()
            .iter()
            .zip(mp.diagonal().column_vector().iter())
            .filter(|(k, _)| **k > 0.0)
            .map(|(k, m)| (k / m).sqrt())
            .fold(f64::INFINITY, f64::min);
        let tol = 1e-6 * if lowest.is_finite() { lowest } else { 1.0 };
        let mut out: Vec<(f64, crate::modal::Whirl)> = vals
            .iter()
            .filter(|l| l.norm() > tol)
            .map(|l| {
                let w = if l.im >= 0.0 {
                    crate::modal::Whirl::Forward
                } else {
                    crate::modal::Whirl::Backward
                };
                (l.im.abs() / (2.0 * std::f64::consts::PI), w)
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(out)
    }
}
