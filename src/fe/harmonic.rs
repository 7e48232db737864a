//! Harmonic response of the full FE model (no modal truncation): the receptance.
//!
//! For a force `f(t) = Re(F e^{iωt})` the steady state `q(t) = Re(X e^{iωt})` of
//! `M q̈ + (C + Ω G) q̇ + K q = f` solves
//!
//! ```text
//! D(ω) X = F,    D(ω) = K − ω² M + i ω (C + Ω G),
//! ```
//!
//! and the receptance from DOF `j` to DOF `k` is `H_kj(ω) = X_k` for `F = e_j` (m/N for
//! translations). `D` is banded: 4 DOF per node `(x, y, φ, ψ)` and nearest-neighbour beam
//! elements couple DOF `4i .. 4i+7`, so 7 sub- and 7 super-diagonals; disks and bearings only
//! add to the diagonal 4×4 node blocks. The bandwidth is measured from the nonzeros, not assumed.
//!
//! Each frequency is solved by the band LU with partial pivoting of `linalg::band_lu` (faer
//! has no banded solver). One frequency costs `O(n kl (kl + ku))` instead of the dense
//! `O(n³)`; frequencies are independent and solved in parallel with rayon (the thread count of
//! rayon's pool, `RAYON_NUM_THREADS`). No faer call is made inside a frequency.
//!
//! A pivot `|u_jj| ≤ n ε max_i |D_ij|` (the `|re| + |im|` norm, column `j` of the unfactored
//! `D`) is reported as a singular dynamic stiffness at that frequency: an undamped resonance hit
//! exactly, or `ω = 0` on a rotor with unsupported rigid-body motions.

use super::model::{x_plane_index, FeModel};
pub use crate::linalg::band_lu::BandLu;
use faer::c64;
use rayon::prelude::*;

/// Direction of a nodal DOF, in the order of the global vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Translation x.
    X,
    /// Translation y.
    Y,
    /// Rotation φ in the x–z plane (slope `dx/dz`).
    Phi,
    /// Rotation ψ in the y–z plane (slope `dy/dz`).
    Psi,
}

/// Global index of DOF `dir` of node `node`: `4 node + (0, 1, 2, 3)` for `(x, y, φ, ψ)`.
pub fn dof(node: usize, dir: Dof) -> usize {
    4 * node
        + match dir {
            Dof::X => 0,
            Dof::Y => 1,
            Dof::Phi => 2,
            Dof::Psi => 3,
        }
}

/// Why a harmonic response could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HarmonicError {
    #[error("DOF {dof} is out of range: the model has {n_dof} DOF (4 per node)")]
    DofOutOfRange { dof: usize, n_dof: usize },
    #[error("the {what} must be finite, got {value}")]
    NonFinite { what: &'static str, value: f64 },
    #[error(
        "the dynamic stiffness is singular at ω = {omega_rad_s} rad/s ({} Hz): an undamped \
         resonance or an unsupported rigid-body motion at ω = 0",
        .omega_rad_s / (2.0 * std::f64::consts::PI)
    )]
    Singular { omega_rad_s: f64 },
}

/// A receptance `H(ω)`, one complex value per excitation frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct Receptance {
    /// Excitation frequencies, rad/s.
    pub omega_rad_s: Vec<f64>,
    /// `X_out / F_in` per frequency (m/N, rad/N, m/(N m) or rad/(N m) by the DOF kinds).
    pub values: Vec<c64>,
}

impl Receptance {
    /// `|H(ω)|` per frequency.
    pub fn magnitude(&self) -> Vec<f64> {
        self.values.iter().map(|v| v.norm()).collect()
    }
}

/// `D(ω)` of a model at one speed, with `K`, `M` and `B = C + Ω G` held as real bands.
#[derive(Clone, Debug)]
pub struct DynamicStiffness {
    n: usize,
    kl: usize,
    ku: usize,
    /// Compact band storage, `kl + ku + 1` rows per column: `(i, j)` at `j (kl+ku+1) + ku + i − j`.
    k: Vec<f64>,
    m: Vec<f64>,
    b: Vec<f64>,
}

impl DynamicStiffness {
    /// The dynamic stiffness of `model` spinning at `speed_rad_s`, assembled by band from the
    /// plane matrices and the supports (no dense `n × n` matrix); the bandwidth is that of the
    /// nonzeros.
    pub fn new(model: &FeModel, speed_rad_s: f64) -> Result<Self, HarmonicError> {
        if !speed_rad_s.is_finite() {
            return Err(HarmonicError::NonFinite {
                what: "speed",
                value: speed_rad_s,
            });
        }
        // (i, j, value) triplets of K, M, C and G, in the global layout of FeModel.
        let mut trip: [Vec<(usize, usize, f64)>; 4] = Default::default();
        for (t, p) in [(0, &model.kp), (1, &model.mp), (3, &model.gp)] {
            for i in 0..p.n() {
                for j in i.saturating_sub(p.kd())..(i + p.kd() + 1).min(p.n()) {
                    let v = p.get(i, j);
                    if v == 0.0 {
                        continue;
                    }
                    let (gi, gj) = (x_plane_index(i), x_plane_index(j));
                    if t == 3 {
                        trip[t].push((gi, gj + 1, v));
                        trip[t].push((gi + 1, gj, -v));
                    } else {
                        trip[t].push((gi, gj, v));
                        trip[t].push((gi + 1, gj + 1, v));
                    }
                }
            }
        }
        for b in &model.bearings {
            let i = 4 * b.node;
            for r in 0..2 {
                for s in 0..2 {
                    for (t, v) in [(0, b.bearing.k[r][s]), (2, b.bearing.c[r][s])] {
                        if v != 0.0 {
                            trip[t].push((i + r, i + s, v));
                        }
                    }
                }
            }
        }
        let (mut kl, mut ku) = (0, 0);
        for &(i, j, _) in trip.iter().flatten() {
            if i > j {
                kl = kl.max(i - j);
            } else {
                ku = ku.max(j - i);
            }
        }
        let n = model.n_dof();
        let rows = kl + ku + 1;
        let band = |t: usize| {
            let mut out = vec![0.0; rows * n];
            for &(i, j, v) in &trip[t] {
                out[j * rows + ku + i - j] += v;
            }
            out
        };
        let (k, m, c, g) = (band(0), band(1), band(2), band(3));
        let b = c.iter().zip(&g).map(|(c, g)| c + speed_rad_s * g).collect();
        Ok(Self { n, kl, ku, k, m, b })
    }

    /// The two planes' dynamic stiffnesses when `D` does not couple them: every entry between
    /// an x-plane DOF `(x, φ)` (even global index) and a y-plane DOF `(y, ψ)` (odd) is zero in
    /// `K`, `M` and `B` (a rotor at rest or without gyroscopic terms, on supports without cross
    /// terms). `D` is then block diagonal after the permutation to (x plane, y plane), and each
    /// block, half the size and half the bandwidth, can be factored on its own: about
    /// `2 (n/2) (kl/2) (kl/2 + ku/2)` against `n kl (kl + ku)` work, a quarter. Plane `p`'s DOF
    /// `l` is global DOF `2 l + p`. None when the planes couple.
    pub fn split_planes(&self) -> Option<[DynamicStiffness; 2]> {
        let rows = self.kl + self.ku + 1;
        if !self.n.is_multiple_of(2) || self.n == 0 {
            return None;
        }
        for j in 0..self.n {
            for i in j.saturating_sub(self.ku)..(j + self.kl + 1).min(self.n) {
                let p = j * rows + self.ku + i - j;
                if (i + j) % 2 == 1 && (self.k[p] != 0.0 || self.m[p] != 0.0 || self.b[p] != 0.0) {
                    return None;
                }
            }
        }
        let (n, kl, ku) = (self.n / 2, self.kl / 2, self.ku / 2);
        let prow = kl + ku + 1;
        let plane = |par: usize| {
            let (mut k, mut m, mut b) = (
                vec![0.0; prow * n],
                vec![0.0; prow * n],
                vec![0.0; prow * n],
            );
            for lj in 0..n {
                for li in lj.saturating_sub(ku)..(lj + kl + 1).min(n) {
                    let q = lj * prow + ku + li - lj;
                    (k[q], m[q], b[q]) = self.parts(2 * li + par, 2 * lj + par);
                }
            }
            DynamicStiffness { n, kl, ku, k, m, b }
        };
        Some([plane(0), plane(1)])
    }

    /// Number of DOF.
    pub fn n_dof(&self) -> usize {
        self.n
    }

    /// `(sub-diagonals, super-diagonals)` of `D`.
    pub fn bandwidth(&self) -> (usize, usize) {
        (self.kl, self.ku)
    }

    /// `(K_ij, M_ij, (C + Ω G)_ij)` (zero outside the band).
    pub fn parts(&self, i: usize, j: usize) -> (f64, f64, f64) {
        if i + self.ku < j || j + self.kl < i {
            return (0.0, 0.0, 0.0);
        }
        let p = j * (self.kl + self.ku + 1) + self.ku + i - j;
        (self.k[p], self.m[p], self.b[p])
    }

    /// `D(ω)_ij` (zero outside the band).
    pub fn entry(&self, omega_rad_s: f64, i: usize, j: usize) -> c64 {
        if i + self.ku < j || j + self.kl < i {
            return c64::new(0.0, 0.0);
        }
        let p = j * (self.kl + self.ku + 1) + self.ku + i - j;
        c64::new(
            self.k[p] - omega_rad_s * omega_rad_s * self.m[p],
            omega_rad_s * self.b[p],
        )
    }

    /// Factors `D(ω)` into `lu` (reusing its storage): `Q(iω)` of
    /// [`DynamicStiffness::factor_pencil_into`], whose entries at `λ = iω` are exactly
    /// `K − ω² M + i ω (C + Ω G)`.
    pub fn factor_into(&self, omega_rad_s: f64, lu: &mut BandLu) -> Result<(), HarmonicError> {
        if !omega_rad_s.is_finite() {
            return Err(HarmonicError::NonFinite {
                what: "excitation frequency",
                value: omega_rad_s,
            });
        }
        self.factor_pencil_into(c64::new(0.0, omega_rad_s), lu)
    }

    /// Factors the quadratic pencil `Q(λ) = K + λ (C + Ω G) + λ² M` at a complex `λ` into `lu`
    /// (`Q(iω) = D(ω)`): what an eigenvalue refinement of the full model needs.
    pub fn factor_pencil_into(&self, lambda: c64, lu: &mut BandLu) -> Result<(), HarmonicError> {
        if !(lambda.re.is_finite() && lambda.im.is_finite()) {
            return Err(HarmonicError::NonFinite {
                what: "eigenvalue",
                value: lambda.norm(),
            });
        }
        let rows = self.kl + self.ku + 1;
        let l2 = lambda * lambda;
        lu.factor_with(self.n, self.kl, self.ku, |j, col| {
            let src = j * rows;
            for (r, v) in col.iter_mut().enumerate() {
                *v = lambda * self.b[src + r] + l2 * self.m[src + r] + self.k[src + r];
            }
        })
        .map_err(|_| HarmonicError::Singular {
            omega_rad_s: lambda.im,
        })
    }

    /// `y = Q'(λ) x = (2 λ M + C + Ω G) x`.
    pub fn pencil_derivative_mul(&self, lambda: c64, x: &[c64]) -> Vec<c64> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let rows = kl + ku + 1;
        let two_l = lambda * 2.0;
        let mut y = vec![c64::new(0.0, 0.0); n];
        for (j, &xj) in x.iter().enumerate().take(n) {
            let (lo, hi) = (j.saturating_sub(ku), (j + kl + 1).min(n));
            for (i, yi) in y.iter_mut().enumerate().take(hi).skip(lo) {
                let p = j * rows + ku + i - j;
                *yi += (two_l * self.m[p] + self.b[p]) * xj;
            }
        }
        y
    }

    /// Factors `D(ω)`.
    pub fn factor(&self, omega_rad_s: f64) -> Result<BandLu, HarmonicError> {
        let mut lu = BandLu::default();
        self.factor_into(omega_rad_s, &mut lu)?;
        Ok(lu)
    }
}

impl FeModel {
    /// The receptance `X_out / F_in` of the full model at spin speed `speed_rad_s`, for each
    /// excitation frequency in `omegas_rad_s`. See the module doc for the equation and solver.
    pub fn receptance(
        &self,
        speed_rad_s: f64,
        input_dof: usize,
        output_dof: usize,
        omegas_rad_s: &[f64],
    ) -> Result<Receptance, HarmonicError> {
        let mut all = self.receptances(speed_rad_s, input_dof, &[output_dof], omegas_rad_s)?;
        Ok(all.remove(0))
    }

    /// As [`FeModel::receptance`], read at several output DOF from the same solves (one
    /// [`Receptance`] per entry of `output_dofs`, in order).
    pub fn receptances(
        &self,
        speed_rad_s: f64,
        input_dof: usize,
        output_dofs: &[usize],
        omegas_rad_s: &[f64],
    ) -> Result<Vec<Receptance>, HarmonicError> {
        let n_dof = self.n_dof();
        for &d in std::iter::once(&input_dof).chain(output_dofs) {
            if d >= n_dof {
                return Err(HarmonicError::DofOutOfRange { dof: d, n_dof });
            }
        }
        if let Some(&w) = omegas_rad_s.iter().find(|w| !w.is_finite()) {
            return Err(HarmonicError::NonFinite {
                what: "excitation frequency",
                value: w,
            });
        }
        let dyn_k = DynamicStiffness::new(self, speed_rad_s)?;
        let solved: Vec<Result<Vec<c64>, HarmonicError>> = omegas_rad_s
            .par_iter()
            .with_min_len(8)
            .map_init(
                || (BandLu::default(), vec![c64::new(0.0, 0.0); n_dof]),
                |(lu, x), &w| {
                    dyn_k.factor_into(w, lu)?;
                    x.fill(c64::new(0.0, 0.0));
                    x[input_dof] = c64::new(1.0, 0.0);
                    lu.solve_in_place(x);
                    Ok(output_dofs.iter().map(|&o| x[o]).collect())
                },
            )
            .collect();
        let mut out: Vec<Receptance> = output_dofs
            .iter()
            .map(|_| Receptance {
                omega_rad_s: omegas_rad_s.to_vec(),
                values: Vec::with_capacity(omegas_rad_s.len()),
            })
            .collect();
        // The error of the lowest frequency that failed, whatever the thread schedule.
        for row in solved {
            for (r, v) in out.iter_mut().zip(row?) {
                r.values.push(v);
            }
        }
        Ok(out)
    }
}
