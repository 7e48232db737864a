//! The loop as built with an added cross-coupled stiffness at stations of the rotor (the
//! aerodynamic cross-coupling of impellers, API 617's Level I analysis), and its closed-loop
//! modes with their log decrement, whirl and share in the rotor.
//!
//! A cross-coupled stiffness `q` at station `z` acts on the rotor as
//!
//! ```text
//! [f_x]     [ 0   q ] [x]                     (k_xy = q, k_yx = −q: with w = x + i y,
//! [f_y] = − [ −q  0 ] [y]   = q (−y, x)         f_w = i q w, a force leading the
//!                                               displacement by 90° in the forward sense)
//! ```
//!
//! which feeds a forward whirl (`w ∝ e^{iωt}`, ω > 0) and damps a backward one. On the linear
//! EROM it adds `K_q = q (t_y t_xᵀ − t_x t_yᵀ)` to the generalised forces (`t_x`, `t_y` the
//! station rows of [`LinearErom::station_row`]): the plant's `A` gains `M⁻¹ K_q` in its velocity
//! rows ([`with_cross_coupling`]).
//!
//! The loop ([`StabilityLoop`]) is the one the design builds, read through its public API:
//! with `sample_rate_hz` the DSP's sampled-data loop (the plant with the chain's amplifier,
//! sensor and delay held by ZOH, the law discretised by the chain's rule, for PID + LQG the
//! DSP's discrete LQ gain and discrete Kalman predictor: `closedloop::sampled_loop`), its
//! eigenvalues `z` mapped to `λ = ln z / T`; without, the continuous design model (chain by
//! Padé). The controller's LQ gain and Kalman filter are those of the nominal rotor: the
//! cross-coupling is in the machine, not in the controller's model.
//!
//! A closed-loop mode's share in the rotor is the sum of its participation factors
//! `p_k = |w_k v_k| / Σ_j |w_j v_j|` (`v` the right, `w` the left eigenvector) over the plant's
//! states: independent of the states' units. Its whirl is forward when
//! `Σ_z Im(X̄(z) Y(z)) < 0` over the AMB, sensor and cross-coupling stations (`x ∝ cos ωt`,
//! `y ∝ sin ωt` is `Y = −i X`).

use super::augmented::{Augmented, AxisPath};
use super::design::{DesignError, Designer, LoopController, VibrationDesign};
use super::lq::lqg_closed;
use super::lqg::{discrete_kalman_filter, plant_part};
use super::sampled_loop::{transition, DigitalLaw, SampledPlant};
use crate::control::SignalChain;
use crate::erom::{Direction, LinearErom};
use crate::input::RotorSpec;
use crate::linalg::balance::balanced_eigen;
use crate::linalg::dense::solve_nonsingular;
use crate::modal::Whirl;
use crate::plant::{rotor_plant, velocity_state, PlantError, PlantKind};
use crate::statespace::StateSpace;
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// A cross-coupled stiffness `q` (N/m, `k_xy = q`, `k_yx = −q`) at station `z` (m).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CrossCoupling {
    pub z: f64,
    pub q_n_per_m: f64,
}

/// The station rows `(t_x, t_y)` at `z`.
fn rows(lin: &LinearErom, z: f64) -> Result<(Vec<f64>, Vec<f64>), PlantError> {
    let tx = lin
        .station_row(z, Direction::X)
        .ok_or(PlantError::Station(z))?;
    let ty = lin
        .station_row(z, Direction::Y)
        .ok_or(PlantError::Station(z))?;
    Ok((tx, ty))
}

/// `plant` (a [`rotor_plant`] of `lin`) with the cross-coupled stiffnesses `cc` added (module
/// doc); inputs, outputs and state names unchanged.
pub fn with_cross_coupling(
    plant: &StateSpace,
    lin: &LinearErom,
    cc: &[CrossCoupling],
) -> Result<StateSpace, DesignError> {
    let n = lin.n_dof();
    let mut k = Mat::<f64>::zeros(n, n);
    for c in cc {
        let (tx, ty) = rows(lin, c.z)?;
        for i in 0..n {
            for j in 0..n {
                k[(i, j)] += c.q_n_per_m * (ty[i] * tx[j] - tx[i] * ty[j]);
            }
        }
    }
    let mk = solve_nonsingular(lin.m.as_ref(), k.as_ref()).ok_or(PlantError::SingularMass)?;
    let mut pos = Vec::with_capacity(n);
    let mut vel = Vec::with_capacity(n);
    for name in &lin.coordinates {
        pos.push(plant.state_index(name)?);
        vel.push(plant.state_index(&velocity_state(name))?);
    }
    let mut a = plant.a().to_owned();
    for i in 0..n {
        for j in 0..n {
            a[(vel[i], pos[j])] += mk[(i, j)];
        }
    }
    Ok(StateSpace::new(
        a,
        plant.b().to_owned(),
        plant.c().to_owned(),
        plant.d().to_owned(),
        None,
    )?
    .with_state_names(plant.states())?
    .with_input_names(plant.inputs())?
    .with_output_names(plant.outputs())?)
}

/// One closed-loop mode (an eigenvalue with `Im λ > 0`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LoopMode {
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    /// `δ = −2π Re λ / Im λ`.
    pub log_decrement: f64,
    pub whirl: Whirl,
    /// The mode's participation share in the plant's states, 0..1 (module doc).
    pub rotor_share: f64,
}

/// The closed-loop modes at one cross-coupling, lowest first, and the loop's stability.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LoopModes {
    pub modes: Vec<LoopMode>,
    /// Every eigenvalue inside the unit circle (sampled) or the left half plane.
    pub stable: bool,
}

impl LoopModes {
    /// The lowest forward mode whose share in the rotor is at least `min_share`.
    pub fn first_forward(&self, min_share: f64) -> Option<&LoopMode> {
        self.modes
            .iter()
            .find(|m| m.whirl == Whirl::Forward && m.rotor_share >= min_share)
    }
}

/// The controller side of the loop, fixed by the nominal rotor.
enum Side {
    Sampled {
        /// The DSP's chain and its sample time.
        chain: SignalChain,
        ts: f64,
        law: Box<DigitalLaw>,
        paths: Vec<AxisPath>,
    },
    Continuous {
        nominal: Box<Augmented>,
        gains: Option<(Mat<f64>, Mat<f64>)>,
        paths: Vec<AxisPath>,
    },
}

/// The loop as built at one speed with controller `controller`, ready for cross-couplings.
pub struct StabilityLoop<'d, 'a> {
    designer: &'d Designer<'a>,
    spec: &'d RotorSpec,
    lin: LinearErom,
    omega_rad_s: f64,
    controller: LoopController,
    side: Side,
}

impl<'d, 'a> StabilityLoop<'d, 'a> {
    /// The loop of `designer` (made on `spec` and the EROM `lin` is of) at `speed_hz` with
    /// `controller`; `vib` (the design's LQ weight and Kalman filter) for PID + LQ and PID + LQG.
    pub fn new(
        designer: &'d Designer<'a>,
        spec: &'d RotorSpec,
        lin: LinearErom,
        speed_hz: f64,
        controller: LoopController,
        vib: Option<&VibrationDesign>,
    ) -> Result<Self, DesignError> {
        let vib = match (controller, vib) {
            (LoopController::Pid, _) => None,
            (_, Some(v)) => Some(v),
            (_, None) => return Err(DesignError::NoVibrationDesign),
        };
        let chain = &designer.chain;
        let side = match chain.sample_time_s() {
            Some(ts) => {
                let dsp = designer.dsp_augmented(speed_hz)?;
                let d = designer.discrete_law(&dsp, chain)?;
                let k = match vib {
                    Some(v) => Some(designer.dsp_gain_on(&dsp, v.weight, chain)?),
                    None => None,
                };
                let observer = match (controller, vib) {
                    (LoopController::Lqg, Some(v)) => {
                        let kal = discrete_kalman_filter(&dsp, &v.estimator(), ts)?;
                        Some((kal.phi_o, kal.gamma_o))
                    }
                    _ => None,
                };
                let law = DigitalLaw {
                    phi_c: d.a().to_owned(),
                    gamma_c: d.b().to_owned(),
                    c_c: d.c().to_owned(),
                    d_c: d.d().to_owned(),
                    k,
                    observer,
                };
                let paths = designer
                    .loops
                    .iter()
                    .map(|l| AxisPath {
                        measurement: l.filter.iter().cloned().collect(),
                        controller: l.law.clone(),
                        actuation: Vec::new(),
                    })
                    .collect();
                Side::Sampled {
                    chain: chain.clone(),
                    ts,
                    law: Box::new(law),
                    paths,
                }
            }
            None => {
                let nominal = designer.augmented(speed_hz)?;
                let gains = match vib {
                    Some(v) => Some(designer.scheduled(&nominal, v.weight, &v.estimator())?),
                    None => None,
                };
                let paths = super::radial::paths(&designer.loops)?;
                Side::Continuous {
                    nominal: Box::new(nominal),
                    gains,
                    paths,
                }
            }
        };
        Ok(Self {
            designer,
            spec,
            lin,
            omega_rad_s: 2.0 * PI * speed_hz,
            controller,
            side,
        })
    }

    /// True for the DSP's sampled-data loop.
    pub fn sampled(&self) -> bool {
        matches!(self.side, Side::Sampled { .. })
    }

    /// The sampled continuous part of the loop with `cc` (plant states after the amplifier
    /// lags) and the DSP's law; None for a continuous loop.
    fn sampled_part(
        &self,
        cc: &[CrossCoupling],
    ) -> Result<Option<(SampledPlant, &DigitalLaw, f64)>, DesignError> {
        let Side::Sampled {
            chain,
            ts,
            law,
            paths,
        } = &self.side
        else {
            return Ok(None);
        };
        let plant = rotor_plant(&self.lin, self.spec, self.omega_rad_s, PlantKind::Amb)?;
        let plant = with_cross_coupling(&plant, &self.lin, cc)?;
        let axes = &self.designer.axes;
        let aug = Augmented::from_paths(&plant, axes, paths)?;
        let (a_p, c_p, _) = plant_part(&aug);
        let na = axes.len();
        let part = StateSpace::new(a_p, aug.b_i.clone(), c_p, Mat::zeros(na, na), None)?;
        let sp = super::rejection::sampled_part(&part, chain, *ts)?;
        Ok(Some((sp, law, *ts)))
    }

    /// The loop's state matrix with `cc` (one-sample transition for a sampled loop) and the
    /// indices of the plant's states in it (plant order: coordinates, then velocities).
    fn loop_matrix(&self, cc: &[CrossCoupling]) -> Result<(Mat<f64>, Vec<usize>), DesignError> {
        if let Some((sp, law, _)) = self.sampled_part(cc)? {
            let m = transition(&sp, law);
            return Ok((m, sp.plant_states));
        }
        let Side::Continuous {
            nominal,
            gains,
            paths,
        } = &self.side
        else {
            unreachable!("a loop is sampled or continuous")
        };
        let plant = rotor_plant(&self.lin, self.spec, self.omega_rad_s, PlantKind::Amb)?;
        let plant = with_cross_coupling(&plant, &self.lin, cc)?;
        let aug = Augmented::from_paths(&plant, &self.designer.axes, paths)?;
        let a = match (self.controller, gains) {
            (LoopController::Lq, Some((k, _))) => aug.closed(Some(k)),
            (LoopController::Lqg, Some((k, l))) => lqg_closed(&aug, nominal, k, l)?.a().to_owned(),
            _ => aug.closed(None),
        };
        Ok((a, aug.plant_states.clone()))
    }

    /// The loop without cross-coupling in the block form of the notch filter's analysis
    /// ([`super::rejection::LoopBlocks`]). The continuous PID + LQG loop is not offered (its
    /// observer's current input is the design model's): analyse it sampled.
    pub fn blocks(&self) -> Result<super::rejection::LoopBlocks, DesignError> {
        use super::rejection::LoopBlocks;
        if let Some((sp, law, ts)) = self.sampled_part(&[])? {
            return Ok(LoopBlocks::sampled(&sp, law, ts));
        }
        let Side::Continuous { gains, paths, .. } = &self.side else {
            unreachable!("a loop is sampled or continuous")
        };
        let plant = rotor_plant(&self.lin, self.spec, self.omega_rad_s, PlantKind::Amb)?;
        let aug = Augmented::from_paths(&plant, &self.designer.axes, paths)?;
        match (self.controller, gains) {
            (LoopController::Lqg, _) => Err(DesignError::NeedsSampledLoop {
                analysis: "the notch filter's analysis of PID + LQG",
            }),
            (LoopController::Lq, Some((k, _))) => Ok(LoopBlocks::continuous(&aug, Some(k))),
            _ => Ok(LoopBlocks::continuous(&aug, None)),
        }
    }

    /// The closed-loop modes with the cross-couplings `cc` (module doc).
    pub fn modes(&self, cc: &[CrossCoupling]) -> Result<LoopModes, DesignError> {
        let (m, plant) = self.loop_matrix(cc)?;
        let (values, v) = balanced_eigen(m.as_ref()).map_err(|source| DesignError::Eigen {
            of: "the loop",
            source,
        })?;
        let w = v.partial_piv_lu().inverse();
        let t = match &self.side {
            Side::Sampled { ts, .. } => Some(*ts),
            Side::Continuous { .. } => None,
        };
        let lambda = |z: c64| match t {
            Some(t) => c64::new(z.norm().ln() / t, z.arg() / t),
            None => z,
        };
        let stable = match t {
            Some(_) => values.iter().all(|z| z.norm() < 1.0),
            None => values.iter().all(|z| z.re < 0.0),
        };
        let mut stations: Vec<f64> = self.spec.ambs.iter().map(|a| a.z).collect();
        stations.extend(self.spec.sensors.iter().map(|s| s.z));
        stations.extend(cc.iter().map(|c| c.z));
        let station_rows: Vec<_> = stations
            .iter()
            .map(|&z| rows(&self.lin, z))
            .collect::<Result<_, _>>()?;
        let whirl = WhirlForm {
            rows: station_rows,
            positions: plant[..plant.len() / 2].to_vec(),
        };
        let osc: Vec<(usize, c64)> = values
            .iter()
            .enumerate()
            .map(|(k, &z)| (k, lambda(z)))
            .filter(|(_, l)| l.im > 1e-9 * l.norm() && l.re.is_finite())
            .collect();
        let share = |k: usize| {
            let p: Vec<f64> = (0..m.nrows())
                .map(|i| (w[(k, i)] * v[(i, k)]).norm())
                .collect();
            let total: f64 = p.iter().sum();
            let rotor: f64 = plant.iter().map(|&i| p[i]).sum();
            if total > 0.0 {
                rotor / total
            } else {
                0.0
            }
        };
        let mut modes = Vec::new();
        for (i, &(k, l)) in osc.iter().enumerate() {
            let partner = osc
                .iter()
                .enumerate()
                .find(|&(j, &(_, o))| j != i && (o - l).norm() <= DEGENERATE * l.norm())
                .map(|(_, &(kj, _))| kj);
            let (turn, rotor_share) = match partner {
                None => (whirl.form(&v, k, k).re, share(k)),
                Some(j) => (whirl.pair_turn(&v, k, j), 0.5 * (share(k) + share(j))),
            };
            modes.push(LoopMode {
                frequency_hz: l.im / (2.0 * PI),
                damping_ratio: -l.re / l.norm(),
                log_decrement: crate::standards::api617_level1::log_decrement(l.re, l.im),
                whirl: if turn < 0.0 {
                    Whirl::Forward
                } else {
                    Whirl::Backward
                },
                rotor_share,
            });
        }
        modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        Ok(LoopModes { modes, stable })
    }
}

/// Two eigenvalues closer than this (relative) are one repeated eigenvalue: its eigenvectors are
/// any basis of its eigenspace (an isotropic rotor at rest, or its cylindrical pair without
/// cross-coupling), so each one's whirl is not defined but the pair's forward and backward
/// combinations are ([`WhirlForm::pair_turn`]).
const DEGENERATE: f64 = 1e-7;

/// The whirl form `t(v) = Σ_z Im(X̄(z) Y(z)) = v* B v`, `B = Σ_z (a bᵀ − b aᵀ)/(2i)` with
/// `X = aᵀ v`, `Y = bᵀ v` the station displacements (negative: forward).
struct WhirlForm {
    rows: Vec<(Vec<f64>, Vec<f64>)>,
    /// The plant's position states in the loop's state vector, in coordinate order.
    positions: Vec<usize>,
}

impl WhirlForm {
    /// `v_k* B v_j`.
    fn form(&self, v: &Mat<c64>, k: usize, j: usize) -> c64 {
        let at = |t: &[f64], col: usize| -> c64 {
            self.positions
                .iter()
                .enumerate()
                .map(|(i, &s)| v[(s, col)] * t[i])
                .sum()
        };
        self.rows
            .iter()
            .map(|(tx, ty)| {
                let (xk, yk, xj, yj) = (at(tx, k), at(ty, k), at(tx, j), at(ty, j));
                (xk.conj() * yj - yk.conj() * xj) / c64::new(0.0, 2.0)
            })
            .sum()
    }

    /// The turn of `v_k` as one of the pair `v_k`, `v_j` of a repeated eigenvalue: the 2×2 form
    /// on their span has eigenvalues `low ≤ high`, its forward and backward combinations when
    /// `low < 0 < high` (a rotor's x-y pair): the lower-indexed vector then stands for the
    /// forward one (`low`), the other for the backward one (`high`); otherwise both whirl alike
    /// (the mean).
    fn pair_turn(&self, v: &Mat<c64>, k: usize, j: usize) -> f64 {
        let (a, b) = (self.form(v, k, k).re, self.form(v, j, j).re);
        let c = self.form(v, k, j);
        let mean = 0.5 * (a + b);
        let radius = (0.25 * (a - b) * (a - b) + c.norm_sqr()).sqrt();
        let (low, high) = (mean - radius, mean + radius);
        match (low < 0.0 && high > 0.0, k < j) {
            (true, true) => low,
            (true, false) => high,
            (false, _) => mean,
        }
    }
}
