//! One mode of the rotating rotor from its eigenvalue and modal coordinates: the whirl direction
//! (forward and backward circular parts `Σ|X ± iY|²`), the rigid-body test (the shaft's strain
//! energy against the mode's stiffness energy), the nodal shape and modal mass.

use super::{lowest_elastic, ReducedRotor};
use faer::c64;

/// Direction of whirl relative to the spin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whirl {
    Forward,
    Backward,
}

impl std::fmt::Display for Whirl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
        })
    }
}

/// One mode of the rotating rotor.
#[derive(Clone, Debug)]
pub struct Mode {
    /// `λ = σ + i ω_d` with `ω_d ≥ 0`, rad/s.
    pub eigenvalue: c64,
    /// Damped natural frequency `ω_d / 2π`, Hz.
    pub frequency_hz: f64,
    /// `ζ = −σ / |λ|`.
    pub damping_ratio: f64,
    pub whirl: Whirl,
    /// `(F − B) / (F + B)` of the forward and backward circular parts: +1 circular forward,
    /// −1 circular backward, 0 planar.
    pub whirl_ratio: f64,
    /// Rigid-body mode: the shaft's strain energy is under 5 % of the mode's stiffness energy
    /// (free rotor: of the lowest elastic mode's at the same amplitude).
    pub rigid: bool,
    /// Shape in modal coordinates (for tracking).
    pub coords: Vec<c64>,
    /// Translations x and y at the nodes, scaled so that the largest `√(|x|² + |y|²)` is 1.
    pub x: Vec<c64>,
    pub y: Vec<c64>,
    /// Rotations (φ, ψ) at the nodes, on the same scale.
    pub phi: Vec<c64>,
    pub psi: Vec<c64>,
    /// Modal mass for that scaling, `(Xᴴ M_p X + Yᴴ M_p Y) / max(|x|² + |y|²)`, kg.
    pub modal_mass: f64,
}

/// The result at one speed.
#[derive(Clone, Debug)]
pub struct SpeedModes {
    /// Spin speed, rad/s.
    pub speed_rad_s: f64,
    /// Oscillating modes, by frequency.
    pub modes: Vec<Mode>,
    /// Zero eigenvalues (rigid-body motions without stiffness), counted as eigenvalues of the
    /// real first-order system of both planes (`4 m` states) in either formulation.
    pub zero_eigenvalues: usize,
    /// Real negative eigenvalues (overdamped motions), counted the same way.
    pub overdamped: usize,
}

impl ReducedRotor {
    /// Sorts the `n` roots `λ_e` into zero roots, overdamped roots and oscillating modes (one per
    /// conjugate pair in the real form), lowest first; `eta(e)` gives the modal coordinates.
    pub(super) fn classify(
        &self,
        speed: f64,
        shapes: bool,
        n: usize,
        lam: impl Fn(usize) -> c64,
        eta: impl Fn(usize) -> Vec<c64>,
    ) -> SpeedModes {
        let zero_tol = self.zero_tolerance();
        // A complex-plane root stands for two real roots (x and y); a real-form root for one.
        let weight = if self.isotropic { 2 } else { 1 };
        let mut out = SpeedModes {
            speed_rad_s: speed,
            modes: Vec::new(),
            zero_eigenvalues: 0,
            overdamped: 0,
        };
        for e in 0..n {
            let l = lam(e);
            if l.norm() < zero_tol {
                out.zero_eigenvalues += weight;
                continue;
            }
            if l.im.abs() <= 1e-9 * l.norm() {
                out.overdamped += weight;
                continue;
            }
            if !self.isotropic && l.im < 0.0 {
                continue; // the conjugate of a kept root
            }
            let backward_root = self.isotropic && l.im < 0.0;
            out.modes.push(self.mode(l, &eta(e), backward_root, shapes));
        }
        out.modes
            .sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        out
    }

    /// Forward and backward circular parts `Σ|X ± iY|²` over the nodes' translations.
    fn circular_parts(&self, eta: &[c64], backward_root: bool) -> (f64, f64) {
        if self.isotropic {
            // x = w, y = ∓i w: purely forward (or backward) by construction.
            return if backward_root {
                (0.0, 1.0)
            } else {
                (1.0, 0.0)
            };
        }
        let m = self.basis.len();
        let i = c64::new(0.0, 1.0);
        let quad = |v: &[c64]| -> f64 {
            let mut acc = 0.0;
            for (q, vq) in v.iter().enumerate() {
                let s = self
                    .translation_gram
                    .col_as_slice(q)
                    .iter()
                    .zip(v)
                    .fold(c64::new(0.0, 0.0), |s, (g, vp)| s + vp.conj() * *g);
                acc += (s * vq).re;
            }
            acc
        };
        let fwd: Vec<c64> = (0..m).map(|r| eta[r] + i * eta[m + r]).collect();
        let bwd: Vec<c64> = (0..m).map(|r| eta[r] - i * eta[m + r]).collect();
        (quad(&fwd), quad(&bwd))
    }

    /// The shaft's strain and the whole stiffness quadratic forms of modal coordinates `η`
    /// `Re ηᴴ K_shaft η` and `Re ηᴴ K η`: with `Φᵀ (K_p + K_s) Φ = Λ` and each support acting on
    /// its node's translation `u = φ_b η` (per plane),
    /// `ηᴴ K_shaft η = Σ ω_r² |η_r|² − Σ_b k̄_b |u_b|²` (`k̄ = (kxx + kyy) / 2`, the part in `K_s`),
    /// `ηᴴ K η = ηᴴ K_shaft η + Σ_b uᴴ k_b u` (both planes, `u = (u_x, u_y)`; the complex plane's
    /// `K = Λ − i kxy` adds nothing real).
    fn energies(&self, eta: &[c64]) -> (f64, f64) {
        let m = self.basis.len();
        let w2 = |e: &[c64]| -> f64 {
            e.iter()
                .zip(&self.basis.omega)
                .map(|(v, w)| w * w * v.norm_sqr())
                .sum()
        };
        let at = |row: &[f64], e: &[c64]| -> c64 {
            row.iter()
                .zip(e)
                .fold(c64::new(0.0, 0.0), |acc, (r, v)| acc + *v * *r)
        };
        if self.isotropic {
            let mut shaft = w2(eta);
            let total = shaft;
            for (row, k) in &self.supports {
                shaft -= 0.5 * (k[0][0] + k[1][1]) * at(row, eta).norm_sqr();
            }
            return (shaft, total);
        }
        let (ex, ey) = eta.split_at(m);
        let mut shaft = w2(ex) + w2(ey);
        let mut support = 0.0;
        for (row, k) in &self.supports {
            let (ux, uy) = (at(row, ex), at(row, ey));
            let (xx, yy) = (ux.norm_sqr(), uy.norm_sqr());
            shaft -= 0.5 * (k[0][0] + k[1][1]) * (xx + yy);
            support += k[0][0] * xx
                + k[1][1] * yy
                + k[0][1] * (ux.conj() * uy).re
                + k[1][0] * (uy.conj() * ux).re;
        }
        (shaft, shaft + support)
    }

    pub(crate) fn mode(&self, lam: c64, eta: &[c64], backward_root: bool, shapes: bool) -> Mode {
        let m = self.basis.len();
        let phi = &self.basis.shapes;
        let i = c64::new(0.0, 1.0);
        let (f, b) = self.circular_parts(eta, backward_root);
        let nn = self.n_nodes;
        let (mut x, mut y, mut rx, mut ry, mut modal_mass) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), 0.0);
        if shapes {
            let plane = |coef: &[c64]| -> Vec<c64> {
                (0..phi.nrows())
                    .map(|p| (0..m).fold(c64::new(0.0, 0.0), |acc, r| acc + coef[r] * phi[(p, r)]))
                    .collect()
            };
            let (xp, yp): (Vec<c64>, Vec<c64>) = if self.isotropic {
                let w = plane(eta);
                if backward_root {
                    let wc: Vec<c64> = w.iter().map(|v| v.conj()).collect();
                    (wc.clone(), wc.iter().map(|v| i * v).collect())
                } else {
                    (w.clone(), w.iter().map(|v| -i * v).collect())
                }
            } else {
                (plane(&eta[..m]), plane(&eta[m..]))
            };
            let peak = (0..nn).fold(0.0f64, |p, k| {
                p.max(xp[2 * k].norm_sqr() + yp[2 * k].norm_sqr())
            });
            let norm = if peak > 0.0 { 1.0 / peak.sqrt() } else { 1.0 };
            // Φ is M_p-orthonormal, so Xᴴ M_p X + Yᴴ M_p Y = |η|² per plane: twice |η|² for the
            // circular (isotropic) shape, |η_x|² + |η_y|² in the general case.
            let eta2: f64 = eta.iter().map(|v| v.norm_sqr()).sum();
            let planes = if self.isotropic { 2.0 } else { 1.0 };
            modal_mass = planes * eta2 * norm * norm;
            x = (0..nn).map(|k| xp[2 * k] * norm).collect();
            y = (0..nn).map(|k| yp[2 * k] * norm).collect();
            rx = (0..nn).map(|k| xp[2 * k + 1] * norm).collect();
            ry = (0..nn).map(|k| yp[2 * k + 1] * norm).collect();
        }
        let e_kin: f64 = eta.iter().map(|v| v.norm_sqr()).sum();
        let (e_shaft, e_total) = self.energies(eta);
        // Rigid: the shaft's strain energy is under 5 % of the mode's stiffness energy, or (free
        // rotor, no support energy) under 5 % of what the lowest elastic mode would store.
        let w_low = lowest_elastic(&self.basis.omega);
        let rigid = e_shaft <= 0.05 * e_total.max(e_kin * w_low * w_low);
        let omega = lam.im.abs();
        let whirl_ratio = if f + b > 0.0 { (f - b) / (f + b) } else { 0.0 };
        Mode {
            eigenvalue: c64::new(lam.re, omega),
            frequency_hz: omega / (2.0 * std::f64::consts::PI),
            // |ζ| below 1e-12 is the eigen-solver's round-off on an undamped mode.
            damping_ratio: Some(-lam.re / lam.norm())
                .filter(|z| z.abs() > 1e-12)
                .unwrap_or(0.0),
            whirl: if whirl_ratio >= 0.0 {
                Whirl::Forward
            } else {
                Whirl::Backward
            },
            whirl_ratio,
            rigid,
            coords: eta.to_vec(),
            x,
            y,
            phi: rx,
            psi: ry,
            modal_mass,
        }
    }
}
