//! The AMBs as equivalent bearings: the rotor model of the paper's §4 (Fig. 4-5).
//!
//! Each AMB `j` becomes an isotropic spring-damper: a force at its station `T_j` against the
//! displacement and velocity its loop measures, at its sensor `S_j`: `f = −k_j u_s − c_j u̇_s`
//! (the loop with the controller frozen into a PD; `T_j`, `S_j` the x and y rows of the linear
//! EROM at the two stations), so that
//!
//! ```text
//! M q̈ + (D + Ω G + Σ c_j T_jᵀ S_j) q̇ + (K + Σ k_j T_jᵀ S_j) q = T_inᵀ F,
//! H(jω) = T_out (K' − ω² M + jω D')⁻¹ T_inᵀ          (m/N)
//! ```
//!
//! The `2 n_amb` coefficients (two AMBs: four) are fitted so that the model's two lowest pole
//! pairs at rest *equal* given rigid poles (the closed loop's frequencies, with the loop's own
//! damping ratios or a light one; not every pair of damping ratios is reachable with positive
//! dampers, and then the fit says so): Newton on
//! `ln k_j, ln c_j` with a finite-difference Jacobian and a halving line search, started from
//! the rigid-rotor closed form `(k_1 + k_2)/m + (k_1 a_1² + k_2 a_2²)/I = ω_p² + ω_c²`,
//! `k_1 k_2 (a_1 − a_2)²/(m I) = ω_p² ω_c²` (`a_j` the AMB's distance from the centre of
//! gravity, `m`, `I` the EROM's mass and diametral inertia about it).
//!
//! Why this model: the paper's §4 draws the frequency response of "the model" before the
//! controller of §5 exists, and names its peaks at the rigid modes (35, 85 Hz) and the elastic
//! ones. With the lead-lag of eq. 27 itself (`T1 = T2 = 8 ms`) the loop's stiffness at rest is
//! about 1/14 of its stiffness at 35 Hz, so the closed loop's static compliance lies above any
//! parallel-mode peak; and its phase lead at 35 Hz (44°) damps the parallel mode to ζ ≈ 0.36,
//! so even frequency-independent supports with the loop's own rigid poles show no 35 Hz peak
//! (a peak needs ζ below about 0.15 on the example: `tests/suite/paper_fig4.rs`). Supports with
//! the loop's rigid frequencies and light damping show the peaks where Fig. 4-5 put them. The
//! fit is a 4 × 4 Newton on a 16-state model: written here, as no crate fits bearing
//! coefficients to poles.

use crate::closedloop::analysis::ClosedLoopMode;
use crate::closedloop::Design;
use crate::erom::{Direction, LinearErom};
use crate::input::RotorSpec;
use crate::linalg::balance::balanced_eigenvalues;
use crate::linalg::dense::solve_nonsingular;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// Why equivalent bearings could not be found.
#[derive(Debug, thiserror::Error)]
pub enum EquivalentError {
    #[error("equivalent bearings need exactly two AMBs and two rigid modes (the rotor has {ambs} AMBs and {modes} closed-loop rigid modes)")]
    Shape { ambs: usize, modes: usize },
    #[error("station z = {0} m is not on the rotor")]
    Station(f64),
    #[error("no bearing coefficients reproduce the rigid poles (relative pole error {0:.1e} after Newton)")]
    NoFit(f64),
    /// The EROM's mass matrix is singular: no poles.
    #[error("the equivalent-bearing model has no poles: its mass matrix is singular")]
    SingularMass,
    /// The eigenvalues of the equivalent-bearing model could not be computed.
    #[error("the equivalent-bearing model has no poles: {0}")]
    Eigen(#[source] crate::linalg::error::LinalgError),
    /// The dynamic stiffness is singular at a frequency of the response.
    #[error(
        "the equivalent-bearing model has no finite response at {frequency_hz} Hz: singular \
         dynamic stiffness"
    )]
    SingularDynamicStiffness { frequency_hz: f64 },
}

/// The fitted spring-dampers, one per AMB (the same in x and y).
#[derive(Clone, Debug, serde::Serialize)]
pub struct EquivalentBearings {
    pub names: Vec<String>,
    pub z_m: Vec<f64>,
    /// The station of the sensor each AMB's loop reads, m.
    pub sensor_z_m: Vec<f64>,
    pub stiffness_n_m: Vec<f64>,
    pub damping_n_s_m: Vec<f64>,
    /// The closed-loop rigid modes reproduced (lowest first).
    pub rigid_modes: Vec<ClosedLoopMode>,
    /// Largest relative pole error of the fit.
    pub pole_error: f64,
}

/// A pole from a mode's damped frequency and damping ratio.
fn pole(m: &ClosedLoopMode) -> c64 {
    let wd = 2.0 * PI * m.frequency_hz;
    let wn = wd / (1.0 - m.damping_ratio * m.damping_ratio).max(1e-12).sqrt();
    c64::new(-m.damping_ratio * wn, wd)
}

/// The EROM with spring-dampers `(k_j, c_j)`: per AMB, per direction, the rows of its station
/// (where the force acts) and of its sensor (what it reacts to).
struct Supported<'a> {
    lin: &'a LinearErom,
    rows: Vec<[(Vec<f64>, Vec<f64>); 2]>,
}

impl Supported<'_> {
    /// `(K', D')` at spin `omega_rad_s`.
    fn matrices(&self, k: &[f64], c: &[f64], omega_rad_s: f64) -> (Mat<f64>, Mat<f64>) {
        let lin = self.lin;
        let n = lin.m.nrows();
        let mut kk = lin.k.clone();
        let mut dd = &lin.d + &lin.g * omega_rad_s;
        for (j, rows) in self.rows.iter().enumerate() {
            for (act, sens) in rows {
                for a in 0..n {
                    for b in 0..n {
                        kk[(a, b)] += k[j] * act[a] * sens[b];
                        dd[(a, b)] += c[j] * act[a] * sens[b];
                    }
                }
            }
        }
        (kk, dd)
    }

    /// Poles with `Im > 0` at spin `omega_rad_s`, by frequency, x/y duplicates merged.
    fn poles(&self, k: &[f64], c: &[f64], omega_rad_s: f64) -> Result<Vec<c64>, EquivalentError> {
        let (kk, dd) = self.matrices(k, c, omega_rad_s);
        let n = kk.nrows();
        let m = self.lin.m.as_ref();
        let bad = || EquivalentError::SingularMass;
        let mk = solve_nonsingular(m, kk.as_ref()).ok_or_else(bad)?;
        let md = solve_nonsingular(m, dd.as_ref()).ok_or_else(bad)?;
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => -mk[(i - n, j)],
            (false, false) => -md[(i - n, j - n)],
        });
        let ev = balanced_eigenvalues(a.as_ref()).map_err(EquivalentError::Eigen)?;
        let mut up: Vec<c64> = ev.into_iter().filter(|l| l.im > 1e-9 * l.norm()).collect();
        up.sort_by(|a, b| a.im.total_cmp(&b.im));
        let mut out: Vec<c64> = Vec::new();
        for l in up {
            if out
                .last()
                .is_none_or(|p: &c64| (*p - l).norm() > 1e-7 * l.norm())
            {
                out.push(l);
            }
        }
        Ok(out)
    }
}

impl EquivalentBearings {
    /// Fits the spring-dampers of the AMBs of `spec` to the closed loop's two rigid modes at
    /// rest `rigid` (lowest first).
    pub fn fit(
        lin: &LinearErom,
        spec: &RotorSpec,
        sensor_z_m: &[f64],
        rigid: &[ClosedLoopMode],
    ) -> Result<Self, EquivalentError> {
        if spec.ambs.len() != 2 || sensor_z_m.len() != 2 || rigid.len() != 2 {
            return Err(EquivalentError::Shape {
                ambs: spec.ambs.len(),
                modes: rigid.len(),
            });
        }
        let sup = supported(lin, spec, sensor_z_m)?;
        let targets: Vec<c64> = rigid.iter().map(pole).collect();
        // The rigid-rotor closed form for the stiffnesses.
        let (m, i) = (lin.plane[0][(0, 0)], lin.plane[0][(1, 1)]);
        let a: Vec<f64> = sup.rows.iter().map(|r| r[0].0[1]).collect();
        let (w1, w2) = (targets[0].norm(), targets[1].norm());
        let k0 = rigid_stiffnesses(m, i, &a, w1, w2);
        let c0 = modal_damping_guess(m, i, &a, k0, rigid, [w1, w2]);
        let x = [k0[0].ln(), k0[1].ln(), c0[0].ln(), c0[1].ln()];
        let residual = |x: &[f64; 4]| -> Result<[f64; 4], EquivalentError> {
            let e: Vec<f64> = x.iter().map(|v| v.exp()).collect();
            let p = sup.poles(&e[..2], &e[2..], 0.0)?;
            if p.len() < 2 {
                return Err(EquivalentError::NoFit(f64::INFINITY));
            }
            let r: Vec<c64> = (0..2)
                .map(|k| (p[k] - targets[k]) / targets[k].norm())
                .collect();
            Ok([r[0].re, r[0].im, r[1].re, r[1].im])
        };
        let (x, r) = damped_newton(x, residual)?;
        let norm = |r: &[f64; 4]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let err = norm(&r);
        if err > 1e-8 {
            return Err(EquivalentError::NoFit(err));
        }
        Ok(Self {
            names: spec.ambs.iter().map(|a| a.name.clone()).collect(),
            z_m: spec.ambs.iter().map(|a| a.z).collect(),
            sensor_z_m: sensor_z_m.to_vec(),
            stiffness_n_m: vec![x[0].exp(), x[1].exp()],
            damping_n_s_m: vec![x[2].exp(), x[3].exp()],
            rigid_modes: rigid.to_vec(),
            pole_error: err,
        })
    }

    /// The modes of the supported model at spin `speed_hz` (lowest first; forward and
    /// backward whirl apart once the rotor spins).
    pub fn modes(
        &self,
        lin: &LinearErom,
        spec: &RotorSpec,
        speed_hz: f64,
    ) -> Result<Vec<ClosedLoopMode>, EquivalentError> {
        let sup = supported(lin, spec, &self.sensor_z_m)?;
        let p = sup.poles(
            &self.stiffness_n_m,
            &self.damping_n_s_m,
            2.0 * PI * speed_hz,
        )?;
        Ok(p.iter()
            .map(|l| ClosedLoopMode {
                frequency_hz: l.im / (2.0 * PI),
                damping_ratio: -l.re / l.norm(),
            })
            .collect())
    }

    /// `|H(j 2π f)|` (m/N) at spin `speed_hz`, force in x at `input_z_m` to displacement in x
    /// at `output_z_m`, over `hz`.
    pub fn response(
        &self,
        lin: &LinearErom,
        spec: &RotorSpec,
        speed_hz: f64,
        input_z_m: f64,
        output_z_m: f64,
        hz: &[f64],
    ) -> Result<Vec<f64>, EquivalentError> {
        let sup = supported(lin, spec, &self.sensor_z_m)?;
        let (kk, dd) = sup.matrices(
            &self.stiffness_n_m,
            &self.damping_n_s_m,
            2.0 * PI * speed_hz,
        );
        let row = |z: f64| {
            lin.station_row(z, Direction::X)
                .ok_or(EquivalentError::Station(z))
        };
        let (t_in, t_out) = (row(input_z_m)?, row(output_z_m)?);
        let n = kk.nrows();
        let rhs = Mat::from_fn(n, 1, |i, _| c64::new(t_in[i], 0.0));
        hz.iter()
            .map(|&f| {
                let w = 2.0 * PI * f;
                let z = Mat::from_fn(n, n, |i, j| {
                    c64::new(kk[(i, j)] - w * w * lin.m[(i, j)], w * dd[(i, j)])
                });
                let x = z.partial_piv_lu().solve(&rhs);
                let h: c64 = (0..n).map(|i| x[(i, 0)] * t_out[i]).sum();
                let v = h.norm();
                v.is_finite()
                    .then_some(v)
                    .ok_or(EquivalentError::SingularDynamicStiffness { frequency_hz: f })
            })
            .collect()
    }
}

impl EquivalentBearings {
    /// The equivalent bearings of a design: fitted to its closed-loop rigid modes at rest with
    /// the PID (`Design::rigid_modes_hz`, their damping from the PID Campbell point at 0 Hz, or
    /// `damping_ratio` for both when given: the same frequencies, lightly damped supports).
    pub fn of_design(
        design: &Design,
        lin: &LinearErom,
        spec: &RotorSpec,
        damping_ratio: Option<f64>,
    ) -> Result<Self, EquivalentError> {
        let at_rest = design
            .analyses
            .campbell_pid
            .iter()
            .find(|p| p.speed_hz == 0.0)
            .map(|p| p.modes.as_slice())
            .unwrap_or_default();
        let rigid: Vec<ClosedLoopMode> = design
            .analyses
            .rigid_modes_hz
            .iter()
            .filter_map(|&f| {
                at_rest
                    .iter()
                    .find(|m| (m.frequency_hz - f).abs() <= 1e-9 * f)
                    .map(|m| ClosedLoopMode {
                        frequency_hz: m.frequency_hz,
                        damping_ratio: damping_ratio.unwrap_or(m.damping_ratio),
                    })
            })
            .collect();
        let sensor_z: Vec<f64> = (0..spec.ambs.len())
            .map(|j| {
                let ax = design.synthesis.axes.iter().find(|a| a.amb_index == j);
                ax.and_then(|a| spec.sensors.iter().find(|s| s.name == a.sensor))
                    .map_or(spec.ambs[j].z, |s| s.z)
            })
            .collect();
        Self::fit(lin, spec, &sensor_z, &rigid)
    }
}

/// The stiffnesses of two supports at `a` from the CG that give the rigid rotor (mass `m`,
/// diametral inertia `i`) the undamped frequencies `w1`, `w2` (rad/s): the closed form of
/// `det(K − ω² M) = 0`, of its two roots the one with the stiffnesses closest to each other;
/// half `m w1²` each when it has none.
fn rigid_stiffnesses(m: f64, i: f64, a: &[f64], w1: f64, w2: f64) -> [f64; 2] {
    let (s, p) = (w1 * w1 + w2 * w2, w1 * w1 * w2 * w2);
    let q = p * m * i / (a[0] - a[1]).powi(2);
    let (al, be) = (1.0 / m + a[0] * a[0] / i, 1.0 / m + a[1] * a[1] / i);
    let disc = s * s - 4.0 * al * be * q;
    if disc > 0.0 {
        // Of the two roots, the one with the stiffnesses closest to each other.
        let roots = [
            (s + disc.sqrt()) / (2.0 * al),
            (s - disc.sqrt()) / (2.0 * al),
        ];
        let ratio = |u: f64| (u * u / q).ln().abs();
        let u = if ratio(roots[0]) < ratio(roots[1]) {
            roots[0]
        } else {
            roots[1]
        };
        [u, q / u]
    } else {
        [0.5 * m * w1 * w1; 2]
    }
}

/// Damped Newton on the four log-coefficients `x` with a forward-difference Jacobian (step
/// 1e-7), halving the step up to 20 times until the residual falls; stops below 1e-11, after 60
/// steps, or when no step improves. The last `x` and its residual.
fn damped_newton(
    mut x: [f64; 4],
    residual: impl Fn(&[f64; 4]) -> Result<[f64; 4], EquivalentError>,
) -> Result<([f64; 4], [f64; 4]), EquivalentError> {
    let norm = |r: &[f64; 4]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut r = residual(&x)?;
    for _ in 0..60 {
        if norm(&r) < 1e-11 {
            break;
        }
        let h = 1e-7;
        let mut jac = Mat::<f64>::zeros(4, 4);
        for col in 0..4 {
            let mut xp = x;
            xp[col] += h;
            let rp = residual(&xp)?;
            for row in 0..4 {
                jac[(row, col)] = (rp[row] - r[row]) / h;
            }
        }
        let rhs = Mat::from_fn(4, 1, |k, _| -r[k]);
        let Some(dx) = solve_nonsingular(jac.as_ref(), rhs.as_ref()) else {
            break;
        };
        let mut t = 1.0;
        let mut improved = false;
        for _ in 0..20 {
            let xn: [f64; 4] = std::array::from_fn(|k| x[k] + t * dx[(k, 0)]);
            if let Ok(rn) = residual(&xn) {
                if norm(&rn) < norm(&r) {
                    (x, r, improved) = (xn, rn, true);
                    break;
                }
            }
            t *= 0.5;
        }
        if !improved {
            break;
        }
    }
    Ok((x, r))
}

/// Dampers that give the rigid rotor (mass `m`, inertia `i`, AMBs at `a` from the CG, springs
/// `k`) the modal damping `2 ζ_r ω_r = Σ_j c_j (φ_r0 + a_j φ_r1)²` of each rigid mode (`φ_r`
/// mass-normalised modes of the undamped rigid rotor): a 2 × 2 linear system, clamped positive.
fn modal_damping_guess(
    m: f64,
    i: f64,
    a: &[f64],
    k: [f64; 2],
    rigid: &[ClosedLoopMode],
    w: [f64; 2],
) -> [f64; 2] {
    // M⁻½ K M⁻½ of the rigid rotor, symmetric 2 × 2.
    let k11 = (k[0] + k[1]) / m;
    let k12 = (k[0] * a[0] + k[1] * a[1]) / (m * i).sqrt();
    let k22 = (k[0] * a[0] * a[0] + k[1] * a[1] * a[1]) / i;
    let mean = 0.5 * (k11 + k22);
    let rad = (0.25 * (k11 - k22).powi(2) + k12 * k12).sqrt();
    let fallback = [2.0 * rigid[0].damping_ratio * k[0] / w[0]; 2];
    let mut rows = [[0.0; 2]; 2];
    for (r, lam) in [mean - rad, mean + rad].into_iter().enumerate() {
        // Eigenvector of the 2 × 2, then φ = M⁻½ v.
        let v = if k12.abs() > 1e-14 * mean {
            (lam - k22, k12)
        } else if (lam - k11).abs() < (lam - k22).abs() {
            (1.0, 0.0)
        } else {
            (0.0, 1.0)
        };
        let n = (v.0 * v.0 + v.1 * v.1).sqrt();
        let phi = (v.0 / n / m.sqrt(), v.1 / n / i.sqrt());
        for j in 0..2 {
            rows[r][j] = (phi.0 + a[j] * phi.1).powi(2);
        }
    }
    let rhs = [
        2.0 * rigid[0].damping_ratio * w[0],
        2.0 * rigid[1].damping_ratio * w[1],
    ];
    let det = rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0];
    if det.abs() < 1e-14 {
        return fallback;
    }
    let c = [
        (rhs[0] * rows[1][1] - rows[0][1] * rhs[1]) / det,
        (rows[0][0] * rhs[1] - rows[1][0] * rhs[0]) / det,
    ];
    let floor = 1e-3 * fallback[0];
    [c[0].max(floor), c[1].max(floor)]
}

/// Per AMB of `spec`, its station and the station of the sensor its loop reads (`sensor_z`).
fn supported<'a>(
    lin: &'a LinearErom,
    spec: &RotorSpec,
    sensor_z: &[f64],
) -> Result<Supported<'a>, EquivalentError> {
    let row = |z: f64, d| lin.station_row(z, d).ok_or(EquivalentError::Station(z));
    let rows = spec
        .ambs
        .iter()
        .zip(sensor_z)
        .map(|(a, &s)| {
            Ok([
                (row(a.z, Direction::X)?, row(s, Direction::X)?),
                (row(a.z, Direction::Y)?, row(s, Direction::Y)?),
            ])
        })
        .collect::<Result<_, EquivalentError>>()?;
    Ok(Supported { lin, rows })
}

/// The local maxima of `mag` over `hz` (interior points above both neighbours), Hz.
pub fn peaks_hz(hz: &[f64], mag: &[f64]) -> Vec<f64> {
    (1..mag.len().saturating_sub(1))
        .filter(|&i| mag[i] > mag[i - 1] && mag[i] >= mag[i + 1])
        .map(|i| hz[i])
        .collect()
}
