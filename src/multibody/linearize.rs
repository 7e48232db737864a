//! Numerical linearisation of eq. 20 at steady spin (eq. 24-26) and the reduction to the
//! radial model in the coordinates of [`crate::erom::LinearErom`].
//!
//! `A_c = ∂f/∂X`, `B_c = ∂f/∂U`, `C_c = ∂y/∂X` at the equilibrium `(X_eq, U_eq)` of
//! [`MultibodyModel::equilibrium`], column by column by central differences
//! `(f(x + h e_k) − f(x − h e_k)) / 2h` with the step rule `h_k = ε^{1/3} max(1, |x_k|)` in SI
//! units (ε the f64 machine epsilon, `h` rounded so that `x ± h` are exact): this balances the
//! `O(h²)` truncation against the `O(ε/h)` round-off. `f` is at most quadratic in the velocities
//! (gyroscopic, centripetal, Coriolis terms) and linear in the inputs, so along those the
//! difference is exact up to round-off; along positions and angles the nonlinearity scale is
//! O(1) (radians; `s_r q_r` with slopes of order 1/m), so the relative truncation error is about
//! `h² ≈ 4·10⁻¹¹`.
//!
//! Reduction: the radial state `(q, q̇)`, `q = (x_A, φ_A, q_x1..q_xn, y_A, ψ_A, q_y1..q_yn)`,
//! is, to first order about the upright equilibrium (quaternion `e = (1, ε/2)`, axis
//! `R_N e_z ≈ (ε_y, −ε_x, 1)`):
//!
//! ```text
//! x_A = r_x,  φ_A = 2 e_y,  y_A = r_y,  ψ_A = −2 e_x,  q = q
//! ẋ_A = V_x,  φ̇_A = Ω_y,    ẏ_A = V_y,  ψ̇_A = −Ω_x,    q̇ = q̇
//! ```
//!
//! i.e. `x_r = T X` with `T` a scaled selection; `A = T A_c T⁺`, `B = T B_c` (lateral-force
//! columns), `C = C_c T⁺`. The dropped states (`V_z, Ω_z, r_z, e_w, e_z, θ`: axial, spin,
//! quaternion norm and heading, spin angle) must decouple; [`Coupling`] reports how well.

use super::model::MultibodyModel;
use super::MultibodyError;
use crate::erom::{Direction, Erom};
use crate::modal::Whirl;
use faer::Mat;

/// Relative size of the couplings between the radial states and the dropped ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupling {
    /// `(‖A_c[radial, dropped]‖_F + ‖A_c[dropped, radial]‖_F) / ‖A‖_F` (scaled by `T`).
    pub states: f64,
    /// `‖B_c[dropped, lateral]‖_F / ‖B‖_F`.
    pub inputs: f64,
    /// `‖C_c[:, dropped]‖_F / ‖C‖_F`.
    pub outputs: f64,
    /// Axial-force and spin-drive columns of `B_c` on the radial rows, relative to those
    /// columns on the dropped rows.
    pub drive: f64,
}

impl Coupling {
    pub fn max(&self) -> f64 {
        self.states
            .max(self.inputs)
            .max(self.outputs)
            .max(self.drive)
    }
}

/// The linearised multibody model.
#[derive(Clone, Debug)]
pub struct LinearizedModel {
    /// Spin speed, rad/s.
    pub omega_rad_s: f64,
    /// The radial model `ẋ = A x + B u`, `y = C x`, `x = (q, q̇)` in the `LinearErom` order,
    /// `u` the lateral forces at the input stations.
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub state_names: Vec<String>,
    pub input_names: Vec<String>,
    pub output_names: Vec<String>,
    /// The full `A_c`, `B_c`, `C_c` (eq. 24-26) in `X = (S, Q)` and all inputs.
    pub a_full: Mat<f64>,
    pub b_full: Mat<f64>,
    pub c_full: Mat<f64>,
    pub full_state_names: Vec<String>,
    pub full_input_names: Vec<String>,
    pub coupling: Coupling,
    /// `max |f(X_eq, U_eq)|` over every row but `θ̇ = Ω`: zero at an equilibrium.
    pub equilibrium_residual: f64,
    lowest_omega: f64,
}

/// The central-difference step for a value `x` (see the module doc).
pub fn step(x: f64) -> f64 {
    let h = f64::EPSILON.cbrt() * x.abs().max(1.0);
    (x + h) - x
}

/// Builds the multibody model of `erom` (forces at `inputs`, sensors at `outputs`, torque
/// drive, no gravity) and linearises it at steady spin `omega_rad_s`.
pub fn linearize(
    erom: &Erom,
    omega_rad_s: f64,
    inputs: &[(f64, Direction)],
    outputs: &[(f64, Direction)],
) -> Result<LinearizedModel, MultibodyError> {
    MultibodyModel::new(erom, inputs, outputs)?.linearize(omega_rad_s)
}

fn frob(rows: impl Iterator<Item = f64>) -> f64 {
    rows.map(|v| v * v).sum::<f64>().sqrt()
}

impl MultibodyModel {
    /// `(full index, factor)` of every radial state: `x_r[i] = factor · X[index]`.
    fn radial_map(&self) -> Vec<(usize, f64)> {
        let n = self.n_modes();
        let o = self.q_offset();
        let mut pos = vec![(o, 1.0), (o + 5, 2.0)];
        pos.extend((0..n).map(|r| (o + 8 + r, 1.0)));
        pos.extend([(o + 1, 1.0), (o + 4, -2.0)]);
        pos.extend((0..n).map(|r| (o + 8 + n + r, 1.0)));
        let mut vel = vec![(0, 1.0), (4, 1.0)];
        vel.extend((0..n).map(|r| (6 + r, 1.0)));
        vel.extend([(1, 1.0), (3, -1.0)]);
        vel.extend((0..n).map(|r| (6 + n + r, 1.0)));
        pos.extend(vel);
        pos
    }

    /// The radial state `x_r = T X` (first order about the upright rotor, module doc) of a full
    /// state `x`, written into `out` (length `4 (2 + n)`).
    #[inline(always)]
    pub fn radial_state(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n_modes();
        let o = self.q_offset();
        let p = 2 + n;
        out[0] = x[o];
        out[1] = 2.0 * x[o + 5];
        out[p] = x[o + 1];
        out[p + 1] = -2.0 * x[o + 4];
        out[2 * p] = x[0];
        out[2 * p + 1] = x[4];
        out[3 * p] = x[1];
        out[3 * p + 1] = -x[3];
        for r in 0..n {
            out[2 + r] = x[o + 8 + r];
            out[p + 2 + r] = x[o + 8 + n + r];
            out[2 * p + 2 + r] = x[6 + r];
            out[3 * p + 2 + r] = x[6 + n + r];
        }
    }

    /// Radial state names, as `LinearErom::coordinates` then their rates.
    fn radial_names(&self) -> Vec<String> {
        let n = self.n_modes();
        let mut q = vec!["x_A".to_string(), "phi_A".to_string()];
        q.extend((1..=n).map(|r| format!("q_x{r}")));
        q.extend(["y_A".to_string(), "psi_A".to_string()]);
        q.extend((1..=n).map(|r| format!("q_y{r}")));
        let rates: Vec<String> = q.iter().map(|s| format!("d{s}")).collect();
        q.extend(rates);
        q
    }

    /// `A_c`, `B_c`, `C_c` (eq. 24-26) of the full state at `(x0, u0)` by central differences.
    fn full_jacobians(&self, x0: &[f64], u0: &[f64]) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let (nx, nu, ny) = (self.n_states(), self.n_inputs(), self.n_outputs());
        let mut a_full = Mat::<f64>::zeros(nx, nx);
        let mut c_full = Mat::<f64>::zeros(ny, nx);
        for k in 0..nx {
            let h = step(x0[k]);
            let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
            xp[k] += h;
            xm[k] -= h;
            let (fp, fm) = (self.rhs(&xp, u0), self.rhs(&xm, u0));
            for i in 0..nx {
                a_full[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
            }
            let (yp, ym) = (self.output(&xp), self.output(&xm));
            for i in 0..ny {
                c_full[(i, k)] = (yp[i] - ym[i]) / (2.0 * h);
            }
        }
        let mut b_full = Mat::<f64>::zeros(nx, nu);
        for k in 0..nu {
            let h = step(u0[k]);
            let (mut up, mut um) = (u0.to_vec(), u0.to_vec());
            up[k] += h;
            um[k] -= h;
            let (fp, fm) = (self.rhs(x0, &up), self.rhs(x0, &um));
            for i in 0..nx {
                b_full[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        (a_full, b_full, c_full)
    }

    /// How far the full model's dropped states and the drive reach the radial model
    /// ([`Coupling`]), from the full and the radial matrices and the radial `map`.
    fn coupling(
        &self,
        map: &[(usize, f64)],
        [a_full, b_full, c_full]: [&Mat<f64>; 3],
        [a, b, c]: [&Mat<f64>; 3],
    ) -> Coupling {
        let (nx, nu, ny) = (self.n_states(), self.n_inputs(), self.n_outputs());
        let (nr, nl) = (map.len(), self.inputs().len());
        let dropped: Vec<usize> = (0..nx).filter(|k| map.iter().all(|m| m.0 != *k)).collect();
        let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { num };
        let a_norm = frob(
            a.col_iter()
                .flat_map(|c| c.iter().copied().collect::<Vec<_>>()),
        );
        let rd = frob(
            map.iter()
                .flat_map(|&(i, f)| dropped.iter().map(move |&j| (i, f, j)))
                .map(|(i, f, j)| f * a_full[(i, j)]),
        );
        let dr = frob(
            dropped
                .iter()
                .flat_map(|&i| map.iter().map(move |&(j, f)| (i, j, f)))
                .map(|(i, j, f)| a_full[(i, j)] / f),
        );
        let b_norm = frob(
            (0..nr)
                .flat_map(|i| (0..nl).map(move |k| (i, k)))
                .map(|(i, k)| b[(i, k)]),
        );
        let b_dropped = frob(
            dropped
                .iter()
                .flat_map(|&i| (0..nl).map(move |k| (i, k)))
                .map(|(i, k)| b_full[(i, k)]),
        );
        let c_norm = frob(
            (0..ny)
                .flat_map(|i| (0..nr).map(move |j| (i, j)))
                .map(|(i, j)| c[(i, j)]),
        );
        let c_dropped = frob(
            (0..ny)
                .flat_map(|i| dropped.iter().map(move |&j| (i, j)))
                .map(|(i, j)| c_full[(i, j)]),
        );
        let drive_radial = frob(
            map.iter()
                .flat_map(|&(i, f)| (nl..nu).map(move |k| (i, f, k)))
                .map(|(i, f, k)| f * b_full[(i, k)]),
        );
        let drive_dropped = frob(
            dropped
                .iter()
                .flat_map(|&i| (nl..nu).map(move |k| (i, k)))
                .map(|(i, k)| b_full[(i, k)]),
        );
        Coupling {
            states: ratio(rd + dr, a_norm),
            inputs: ratio(b_dropped, b_norm),
            outputs: ratio(c_dropped, c_norm),
            drive: ratio(drive_radial, drive_dropped),
        }
    }

    /// Linearises at steady spin `omega_rad_s`: eq. 24-26 and the radial reduction.
    pub fn linearize(&self, omega_rad_s: f64) -> Result<LinearizedModel, MultibodyError> {
        let (x0, u0) = self.equilibrium(omega_rad_s)?;
        let ny = self.n_outputs();
        let f0 = self.rhs(&x0, &u0);
        let theta = self.q_offset() + 7;
        if f0.iter().any(|v| !v.is_finite()) {
            return Err(MultibodyError::NotFinite { t: 0.0 });
        }
        let equilibrium_residual = f0
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != theta)
            .fold(0.0f64, |m, (_, v)| m.max(v.abs()));
        let (a_full, b_full, c_full) = self.full_jacobians(&x0, &u0);
        if a_full
            .col_iter()
            .chain(b_full.col_iter())
            .any(|c| c.iter().any(|v| !v.is_finite()))
        {
            return Err(MultibodyError::NotFinite { t: 0.0 });
        }
        let map = self.radial_map();
        let nr = map.len();
        let nl = self.inputs().len();
        let a = Mat::from_fn(nr, nr, |i, j| {
            map[i].1 * a_full[(map[i].0, map[j].0)] / map[j].1
        });
        let b = Mat::from_fn(nr, nl, |i, k| map[i].1 * b_full[(map[i].0, k)]);
        let c = Mat::from_fn(ny, nr, |i, j| c_full[(i, map[j].0)] / map[j].1);
        let coupling = self.coupling(&map, [&a_full, &b_full, &c_full], [&a, &b, &c]);
        Ok(LinearizedModel {
            omega_rad_s,
            a,
            b,
            c,
            state_names: self.radial_names(),
            input_names: self.input_names()[..nl].to_vec(),
            output_names: self.output_names(),
            a_full,
            b_full,
            c_full,
            full_state_names: self.state_names(),
            full_input_names: self.input_names(),
            coupling,
            equilibrium_residual,
            lowest_omega: self.lowest_omega,
        })
    }
}

impl LinearizedModel {
    /// Eigenvalues of the radial `A`.
    pub fn eigenvalues(&self) -> Result<Vec<faer::c64>, MultibodyError> {
        self.a.eigenvalues().map_err(|_| MultibodyError::Eigen)
    }

    /// Natural frequencies (Hz) and whirl of the radial model, lowest first, in the form of
    /// `LinearErom::frequencies`: one entry per eigenvalue with `Im λ > 0`, the zero roots
    /// (`|λ|` below 10⁻⁶ of the lowest elastic frequency, or 10⁻⁶ rad/s without modes) left
    /// out. The whirl is read from the eigenvector: forward (with the spin, +z) when the
    /// y-plane coordinates lag the x-plane ones, `Σ_k Im(conj(v_xk) v_yk) < 0`. At zero speed
    /// the two whirls of a mode coincide and the label is arbitrary.
    pub fn frequencies(&self) -> Result<Vec<(f64, Whirl)>, MultibodyError> {
        let eig = self.a.eigen().map_err(|_| MultibodyError::Eigen)?;
        let (s, u) = (eig.S(), eig.U());
        let p = self.a.nrows() / 4;
        let tol = 1e-6
            * if self.lowest_omega.is_finite() {
                self.lowest_omega
            } else {
                1.0
            };
        let mut out = Vec::new();
        for k in 0..self.a.nrows() {
            let l = s[k];
            if l.im <= 0.0 || l.norm() <= tol {
                continue;
            }
            let w: f64 = (0..p).map(|i| (u[(i, k)].conj() * u[(p + i, k)]).im).sum();
            let whirl = if w < 0.0 {
                Whirl::Forward
            } else {
                Whirl::Backward
            };
            out.push((l.im / (2.0 * std::f64::consts::PI), whirl));
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(out)
    }
}
