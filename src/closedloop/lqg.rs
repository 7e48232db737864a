//! The realisable vibration controller: PID + LQ with the plant states estimated by a Kalman
//! filter, and loop-transfer recovery (Doyle & Stein) of the full-state LQ.
//!
//! *Filter*: on the plant part `(A_p, B_i, C_p)` of the augmented system (the states a DSP cannot
//! measure; the filter, PID and signal-chain states are its own or driven only by its own
//! outputs, so it knows them),
//!
//! ```text
//! x̂̇ = A_p x̂ + B_i i + L (y − C_p x̂),   L = P C_pᵀ V⁻¹,
//! A_p P + P A_pᵀ − P C_pᵀ V⁻¹ C_p P + W = 0,
//! W = σ_f² B_d B_dᵀ + σ_i² B_i B_iᵀ,   V = σ_y² I
//! ```
//!
//! (σ_f: force noise at the disturbance inputs, N; σ_y: sensor noise, m; σ_i: the *recovery*
//! current noise at the axis currents, A). With `x̃ = x_p − x̂` the loop is
//! `x̃̇ = (A_p − L C_p) x̃ + B_dp f` and the LQG response from `f` is the LQ response plus the
//! LQ term driven by `x̃`: as σ_i → ∞ the filter gain grows so that `(sI − A_p + L C_p)⁻¹ B_i → 0`
//! for a minimum-phase `(A_p, B_i, C_p)`, and PID + LQG tends to PID + LQ. The disturbances of
//! the AMB plant are forces at the AMB stations, so `B_dp` is a multiple of `B_i` and the
//! recovery holds for them too.
//!
//! *Why it is needed* (`tests/suite/lqg.rs` on `examples/seed_rotor.toml`): with the physical
//! noise figures alone the filter poles stay close to the plant's lightly damped modes: the
//! filter trusts its model, the disturbance-driven motion stays in `x̃`, and the LQ term fed
//! with `x̂` raises the rigid-mode band and cuts the elastic peaks far less than PID + LQ does.
//! The transmission zeros of `(A_p, B_i, C_p)` (non-collocated sensors) are all in the left
//! half-plane, so the recovery is possible: as σ_i grows the filter poles move onto those zeros
//! and to higher frequencies.
//!
//! *Degree of stability* (Anderson & Moore, *Optimal Control*, §3.5): those zeros are lightly
//! damped, and a filter pole that lands on one is a mode of the loop that rings: excited from
//! the sensor signal it raises the sensitivity peak there (an ISO 14839-3 zone C or D loop) and
//! the loop decays far slower than with PID + LQ. So the filter is designed with a
//! prescribed degree of stability α ([`Estimator::min_decay_per_s`]): the Riccati equation of
//! `A_p + α I` (continuous) or of `e^{αT} Φ` (discrete, the gain scaled back by `e^{−αT}`),
//! whose stabilising gain puts every pole of `A_p − L C_p` left of `−α` (inside the circle of
//! radius `e^{−αT}`). A zero right of `−α` is then approached from its mirror image about
//! `−α`, not landed on, and the filter mode there is damped at `ζ ≳ α/ω`. How the design picks α
//! (the largest of a few steps below the lowest rigid mode's `ω` that still meets the targets)
//! and why: [`crate::closedloop::design`]'s `recovery` stage; the figures on the example are
//! in BENCHMARKS.md and `tests/suite/lqg.rs`.
//!
//! *Recovery search* ([`choose_recovery`]): σ_i = 0 (the physical noise model), then
//! `10^{e/2}` A for `e` in [`RECOVERY_EXPONENTS`], the first that meets the targets at every
//! critical speed (every elastic peak cut by ≥ the target reduction, the rigid-mode band within
//! ±[`RIGID_BAND_TOLERANCE_DB`]) with a loop as built that passes [`LoopCheck::accepted`] (the
//! design model's loop and, when judged there, the whole rotor's); the smallest σ_i keeps the
//! filter as slow (as little noise amplification) as the targets allow.

use super::analysis::{magnitude, peak_in};
use super::augmented::Augmented;
pub use super::loop_check::{continuous_check, LoopCheck, DECAY_TOLERANCE};
use super::lq::lqg_closed;
use crate::linalg::care::Care;
use crate::linalg::dare::{Dare, DareError};
use crate::linalg::expm::try_expm;
use crate::linalg::CareError;
use crate::statespace::StateSpace;
use crate::statespace::StateSpaceError;
use faer::Mat;

/// The largest change of the rigid-mode band (peak over the band, PID + LQG over PID) the
/// recovery search accepts, dB.
pub const RIGID_BAND_TOLERANCE_DB: f64 = 3.0;
/// Exponents `e` of the recovery current noise `σ_i = 10^{e/2}` A tried after σ_i = 0.
pub const RECOVERY_EXPONENTS: [i32; 2] = [-4, 10];

/// The noise model of the Kalman filter.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Estimator {
    /// σ_f, force noise at each disturbance input (the AMB stations), N.
    pub force_noise_n: f64,
    /// σ_y, sensor noise, m.
    pub sensor_noise_m: f64,
    /// σ_i, recovery current noise at each axis current, A (0: plain Kalman filter).
    pub recovery_current_a: f64,
    /// α, the prescribed degree of stability of the filter, 1/s: every filter pole decays at
    /// least this fast (0: none; module doc, *Degree of stability*).
    pub min_decay_per_s: f64,
}

/// A Kalman filter of the plant part.
#[derive(Clone, Debug)]
pub struct Kalman {
    /// `L`, plant states × axes.
    pub l: Mat<f64>,
    /// `P`, the filter Riccati solution.
    pub p: Mat<f64>,
    /// Relative residual of the filter Riccati equation.
    pub residual: f64,
}

/// The plant part of `aug`: `(A_p, C_p, B_d)` on the plant states.
pub fn plant_part(aug: &Augmented) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let ps = &aug.plant_states;
    let ap = Mat::from_fn(ps.len(), ps.len(), |i, j| aug.a[(ps[i], ps[j])]);
    let cp = Mat::from_fn(aug.c.nrows(), ps.len(), |i, j| aug.c[(i, ps[j])]);
    let bd = Mat::from_fn(ps.len(), aug.b_d.ncols(), |i, j| aug.b_d[(ps[i], j)]);
    (ap, cp, bd)
}

/// The filter problem `(A_p, C_p, W, V)` of the module doc.
pub fn filter_problem(design: &Augmented, est: &Estimator) -> [Mat<f64>; 4] {
    let (ap, cp, bd) = plant_part(design);
    let (sf, si, sy) = (
        est.force_noise_n,
        est.recovery_current_a,
        est.sensor_noise_m,
    );
    let w = &bd * bd.transpose() * (sf * sf) + &design.b_i * design.b_i.transpose() * (si * si);
    let w = Mat::from_fn(w.nrows(), w.ncols(), |i, j| 0.5 * (w[(i, j)] + w[(j, i)]));
    let ny = cp.nrows();
    let v = Mat::from_fn(ny, ny, |i, j| if i == j { sy * sy } else { 0.0 });
    [ap, cp, w, v]
}

/// The Kalman filter of the plant part of `design` (the augmented system at the speed it is
/// used at) for the noise model `est`: the dual CARE `(A_pᵀ + α I, C_pᵀ, W, V)` (α the degree
/// of stability, module doc).
pub fn kalman_filter(design: &Augmented, est: &Estimator) -> Result<Kalman, CareError> {
    let [ap, cp, w, v] = filter_problem(design, est);
    let alpha = est.min_decay_per_s;
    let shifted = Mat::from_fn(ap.ncols(), ap.nrows(), |i, j| {
        ap[(j, i)] + if i == j { alpha } else { 0.0 }
    });
    let care = Care::solve(shifted.as_ref(), cp.transpose(), w.as_ref(), v.as_ref())?;
    // care.k = V⁻¹ C P  →  L = (V⁻¹ C P)ᵀ = P Cᵀ V⁻¹
    Ok(Kalman {
        l: care.k.transpose().to_owned(),
        p: care.x,
        residual: care.residual,
    })
}

/// The Kalman filter of the sampled plant part (one-step predictor), for a DSP that samples
/// `y[k]` and holds `i[k]` over `T`:
///
/// ```text
/// x̂[k+1] = Φ x̂[k] + Γ i[k] + L_d (y[k] − C_p x̂[k])  =  Φ_o x̂[k] + Γ_o [i[k]; y[k]],
/// (Φ, Γ) = ZOH(A_p, B_i),  Φ_o = Φ − L_d C_p,  Γ_o = [Γ, L_d],
/// L_d = Φ P C_pᵀ (C_p P C_pᵀ + V_d)⁻¹,   P the dual DARE (Φᵀ, C_pᵀ, W_d, V_d),
/// W_d = ∫₀ᵀ e^{A_p τ} W e^{A_pᵀ τ} dτ (Van Loan),   V_d = V / T,
/// ```
///
/// (with a degree of stability α the DARE is that of `e^{αT} Φ` and `L_d` its gain times
/// `e^{−αT}`, so that `ρ(Φ_o) ≤ e^{−αT}`: module doc),
///
/// with the continuous noise model `(W, V)` of [`filter_problem`] (force noise, recovery current
/// noise, sensor noise): as `T → 0` it tends to the continuous filter. `Φ_o` is Schur stable by
/// construction, so on the ZOH-sampled plant the filter error decays whatever the gain (the
/// separation principle in discrete time).
#[derive(Clone, Debug)]
pub struct DiscreteKalman {
    /// `L_d`, plant states × axes.
    pub l: Mat<f64>,
    /// `P`, the predicted error covariance (the DARE solution; of the scaled problem with α).
    pub p: Mat<f64>,
    /// `Φ_o` (plant states²) and `Γ_o` (plant states × 2 axes), as [`crate::closedloop::sampled_loop::DigitalLaw`] takes them.
    pub phi_o: Mat<f64>,
    pub gamma_o: Mat<f64>,
    /// Relative residual of the DARE.
    pub residual: f64,
    /// ρ(Φ_o) < e^{−αT}.
    pub spectral_radius: f64,
}

/// The discrete Kalman filter of [`DiscreteKalman`] on the plant part of `design` held over
/// `sample_time_s`.
pub fn discrete_kalman_filter(
    design: &Augmented,
    est: &Estimator,
    sample_time_s: f64,
) -> Result<DiscreteKalman, LqgError> {
    let [ap, cp, w, v] = filter_problem(design, est);
    let np = ap.nrows();
    let t = sample_time_s;
    let d = plant_zoh(&ap, &design.b_i, &cp, t)?;
    let phi = d.a().to_owned();
    // Van Loan: exp([[−A, W], [0, Aᵀ]] T) = [[·, F₁₂], [0, F₂₂]], W_d = F₂₂ᵀ F₁₂.
    let m = Mat::from_fn(2 * np, 2 * np, |i, j| match (i < np, j < np) {
        (true, true) => -ap[(i, j)] * t,
        (true, false) => w[(i, j - np)] * t,
        (false, true) => 0.0,
        (false, false) => ap[(j - np, i - np)] * t,
    });
    let e = try_expm(m.as_ref()).map_err(StateSpaceError::from)?;
    let f12 = e.submatrix(0, np, np, np);
    let f22 = e.submatrix(np, np, np, np);
    let wd = f22.transpose() * f12;
    let wd = Mat::from_fn(np, np, |i, j| 0.5 * (wd[(i, j)] + wd[(j, i)]));
    let vd = Mat::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)] / t);
    // Degree of stability: the DARE of e^{αT} Φ, its gain scaled back by e^{−αT}.
    let grow = (est.min_decay_per_s * t).exp();
    let phi_grown = phi.transpose() * grow;
    let dare = Dare::solve(phi_grown.as_ref(), cp.transpose(), wd.as_ref(), vd.as_ref())?;
    let l = dare.k.transpose() / grow;
    let (phi_o, gamma_o) = predictor_of(&d, &cp, &l);
    Ok(DiscreteKalman {
        l,
        p: dare.x,
        phi_o,
        gamma_o,
        residual: dare.residual,
        spectral_radius: dare.closed_loop.spectral_radius / grow,
    })
}

/// `(Φ_o, Γ_o) = (Φ − L_d C_p, [Γ, L_d])` with `(Φ, Γ) = ZOH(A_p, B_i)` over `t`: the predictor
/// of [`DiscreteKalman`] for the gain `l_d`, as the DSP steps it.
pub fn predictor_observer(
    a_p: &Mat<f64>,
    b_i: &Mat<f64>,
    c_p: &Mat<f64>,
    l_d: &Mat<f64>,
    t: f64,
) -> Result<(Mat<f64>, Mat<f64>), StateSpaceError> {
    Ok(predictor_of(&plant_zoh(a_p, b_i, c_p, t)?, c_p, l_d))
}

/// The plant part `(A_p, B_i, C_p)` held over `t` (ZOH): `(Φ, Γ, C_p)`.
pub fn plant_zoh(
    a_p: &Mat<f64>,
    b_i: &Mat<f64>,
    c_p: &Mat<f64>,
    t: f64,
) -> Result<StateSpace, StateSpaceError> {
    StateSpace::new(
        a_p.clone(),
        b_i.clone(),
        c_p.clone(),
        Mat::zeros(c_p.nrows(), b_i.ncols()),
        None,
    )?
    .c2d_zoh(t)
}

/// [`predictor_observer`] on the plant already held, `zoh` = [`plant_zoh`].
fn predictor_of(zoh: &StateSpace, c_p: &Mat<f64>, l_d: &Mat<f64>) -> (Mat<f64>, Mat<f64>) {
    let (np, na) = (zoh.nstates(), zoh.ninputs());
    let phi_o = zoh.a() - l_d * c_p;
    let gamma = zoh.b();
    let gamma_o = Mat::from_fn(np, 2 * na, |i, j| {
        if j < na {
            gamma[(i, j)]
        } else {
            l_d[(i, j - na)]
        }
    });
    (phi_o, gamma_o)
}

/// What the targets ask of PID + LQG at each critical speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqgTargets {
    /// Every elastic peak cut by at least this much, dB.
    pub reduction_db: f64,
    /// The rigid-mode band changed by at most this much either way, dB.
    pub rigid_band_db: f64,
    /// Band around each elastic mode where its peak is looked for, fractions of its frequency.
    pub peak_band: [f64; 2],
    /// The rigid-mode band, Hz.
    pub rigid_band_hz: [f64; 2],
}

/// One critical speed as the search sees it: the augmented system there, its LQ gain, the
/// elastic mode frequencies (Hz) and the PID response over `hz`.
pub struct LqgCase<'a> {
    pub speed_hz: f64,
    pub augmented: &'a Augmented,
    pub k: &'a Mat<f64>,
    pub modes_hz: &'a [f64],
    pub pid: &'a [f64],
}

/// PID + LQG at one critical speed: the reduction of each elastic peak and the rigid-band change.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LqgFigures {
    pub speed_hz: f64,
    /// PID peak over PID + LQG peak, per elastic mode, dB.
    pub reduction_db: Vec<f64>,
    /// Peak over the rigid-mode band, PID + LQG over PID, dB.
    pub rigid_band_change_db: f64,
}

fn db(a: f64, b: f64) -> f64 {
    20.0 * (a / b).log10()
}

/// The PID + LQG response of `case` on its design model (from the first disturbance to the
/// first axis sensor signal over `hz`, as the design's responses).
pub fn design_model_response(
    case: &LqgCase,
    est: &Estimator,
    hz: &[f64],
) -> Result<Vec<f64>, LqgError> {
    let kal = kalman_filter(case.augmented, est)?;
    let cl = lqg_closed(case.augmented, case.augmented, case.k, &kal.l)?;
    Ok(siso_magnitude(&cl, 0, 0, hz)?)
}

/// `|G_out,inp(j2πf)|` over `hz` from the one-input, one-output part of `sys`: the shifted
/// Hessenberg solve per frequency then has one right-hand side instead of one per input of
/// `sys` (the same transfer function, to round-off).
pub(crate) fn siso_magnitude(
    sys: &StateSpace,
    out: usize,
    inp: usize,
    hz: &[f64],
) -> Result<Vec<f64>, StateSpaceError> {
    let siso = StateSpace::new(
        sys.a().to_owned(),
        sys.b().subcols(inp, 1).to_owned(),
        sys.c().subrows(out, 1).to_owned(),
        sys.d().submatrix(out, inp, 1, 1).to_owned(),
        sys.dt(),
    )?;
    magnitude(&siso, 0, 0, hz)
}

/// The PID + LQG figures of `case` on its design model ([`design_model_response`]).
pub fn lqg_figures(
    case: &LqgCase,
    est: &Estimator,
    targets: &LqgTargets,
    hz: &[f64],
) -> Result<LqgFigures, LqgError> {
    Ok(figures_of(
        case,
        &design_model_response(case, est, hz)?,
        targets,
        hz,
    ))
}

/// The figures of a PID + LQG response `lqg` over `hz` against the PID response of `case`.
pub fn figures_of(case: &LqgCase, lqg: &[f64], targets: &LqgTargets, hz: &[f64]) -> LqgFigures {
    let [lo, hi] = targets.peak_band;
    let reduction_db = case
        .modes_hz
        .iter()
        .map(|&f| {
            db(
                peak_in(hz, case.pid, lo * f, hi * f),
                peak_in(hz, lqg, lo * f, hi * f),
            )
        })
        .collect();
    let [a, b] = targets.rigid_band_hz;
    LqgFigures {
        speed_hz: case.speed_hz,
        reduction_db,
        rigid_band_change_db: db(peak_in(hz, lqg, a, b), peak_in(hz, case.pid, a, b)),
    }
}

/// Why an LQG figure could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum LqgError {
    #[error("Kalman filter: {0}")]
    Care(#[from] CareError),
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
    #[error("discrete Kalman filter: {0}")]
    Dare(#[from] DareError),
}

/// One recovery current tried.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RecoveryTried {
    pub recovery_current_a: f64,
    /// The filter's degree of stability α, 1/s.
    pub min_decay_per_s: f64,
    /// Smallest elastic-peak reduction over the critical speeds, dB.
    pub worst_reduction_db: f64,
    /// Largest |rigid-band change| over the critical speeds, dB.
    pub worst_rigid_band_change_db: f64,
    /// The stability of the loop as built with this filter.
    pub loop_check: LoopCheck,
}

/// The outcome of the recovery search.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RecoveryChoice {
    pub estimator: Estimator,
    pub search: Vec<RecoveryTried>,
    /// The PID + LQG figures at each critical speed with the chosen estimator.
    pub figures: Vec<LqgFigures>,
    /// The stability of the loop as built with the chosen estimator.
    pub loop_check: LoopCheck,
    pub met: bool,
    /// Why the targets were not met (None when met).
    pub unmet: Option<String>,
}

/// How far `f` is from the targets (≥ 0: met): the smaller of the reduction margin and the
/// rigid-band margin, dB; and the worst reduction and rigid change.
fn score(figs: &[LqgFigures], t: &LqgTargets) -> (f64, f64, f64) {
    let worst_red = figs
        .iter()
        .flat_map(|f| f.reduction_db.iter().copied())
        .fold(f64::INFINITY, f64::min);
    let worst_rigid = figs
        .iter()
        .map(|f| f.rigid_band_change_db.abs())
        .fold(0.0, f64::max);
    let margin = (worst_red - t.reduction_db).min(t.rigid_band_db - worst_rigid);
    (
        if margin.is_nan() {
            f64::NEG_INFINITY
        } else {
            margin
        },
        worst_red,
        worst_rigid,
    )
}

/// The recovery search of the module doc, from the physical noise model `base` (its
/// `recovery_current_a` is ignored), each candidate judged by `judge` on the loop as built
/// ([`LoopCheck`]; [`continuous_check`] for an analog loop): a candidate meets the targets only
/// with a stable loop. A recovery current whose filter Riccati equation fails is skipped; with
/// no critical speed the plain filter is kept. The figures are those of the design model
/// ([`design_model_response`]); [`choose_recovery_with`] takes another response.
pub fn choose_recovery<E>(
    cases: &[LqgCase],
    base: Estimator,
    targets: &LqgTargets,
    hz: &[f64],
    judge: &dyn Fn(&Estimator) -> Result<LoopCheck, E>,
) -> Result<RecoveryChoice, E>
where
    E: From<LqgError>,
{
    let respond = |c: &LqgCase, e: &Estimator| Ok(design_model_response(c, e, hz)?);
    choose_recovery_with(cases, base, targets, hz, &respond, judge)
}

/// The PID + LQG response over the response grid of a case for a filter.
pub type LqgResponse<'a, E> = dyn Fn(&LqgCase, &Estimator) -> Result<Vec<f64>, E> + 'a;

/// [`choose_recovery`] with the PID + LQG response over `hz` of each case and filter given by
/// `respond` (e.g. on the loop as built, exact in the delay and the sampling); a filter for
/// which `respond` fails at some case is skipped. A filter is a candidate only when its loop
/// check is [`LoopCheck::accepted`]; among candidates the closest to the targets is kept, and
/// with none the rejected filter of the best [`LoopCheck::rejected_rank`] (the first of equals).
pub fn choose_recovery_with<E>(
    cases: &[LqgCase],
    base: Estimator,
    targets: &LqgTargets,
    hz: &[f64],
    respond: &LqgResponse<'_, E>,
    judge: &dyn Fn(&Estimator) -> Result<LoopCheck, E>,
) -> Result<RecoveryChoice, E>
where
    E: From<LqgError>,
{
    let [e0, e1] = RECOVERY_EXPONENTS;
    let currents = std::iter::once(0.0).chain((e0..=e1).map(|e| 10f64.powf(f64::from(e) / 2.0)));
    let mut search = Vec::new();
    let mut best: Option<(Rank, Estimator, Vec<LqgFigures>, LoopCheck)> = None;
    let mut last_err = None;
    for si in currents {
        let est = Estimator {
            recovery_current_a: si,
            ..base
        };
        let figs: Result<Vec<_>, E> = cases
            .iter()
            .map(|c| Ok(figures_of(c, &respond(c, &est)?, targets, hz)))
            .collect();
        let figs = match figs {
            Ok(f) => f,
            Err(e) => {
                last_err = Some(e);
                continue;
            }
        };
        let check = judge(&est)?;
        let (margin, red, rigid) = score(&figs, targets);
        search.push(RecoveryTried {
            recovery_current_a: si,
            min_decay_per_s: est.min_decay_per_s,
            worst_reduction_db: red,
            worst_rigid_band_change_db: rigid,
            loop_check: check.clone(),
        });
        let rank = Rank::of(&check, margin);
        let met = rank.met();
        if best.as_ref().is_none_or(|b| rank > b.0) || met {
            best = Some((rank, est, figs, check));
        }
        if met || cases.is_empty() {
            break;
        }
    }
    let Some((rank, estimator, figures, loop_check)) = best else {
        return Err(last_err.unwrap_or_else(|| LqgError::Care(CareError::NotStabilising).into()));
    };
    let unmet =
        (!rank.met()).then(|| unmet_reason(&search, &figures, &loop_check, targets, &estimator));
    Ok(RecoveryChoice {
        estimator,
        search,
        figures,
        loop_check,
        met: unmet.is_none(),
        unmet,
    })
}

/// How a filter ranks in the recovery search: an accepted filter by its margin to the targets
/// (dB, [`score`]), above every rejected one, ranked by [`LoopCheck::rejected_rank`].
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
struct Rank {
    accepted: bool,
    value: f64,
}

impl Rank {
    fn of(check: &LoopCheck, margin: f64) -> Self {
        let accepted = check.accepted();
        Self {
            accepted,
            value: if accepted {
                margin
            } else {
                check.rejected_rank()
            },
        }
    }

    fn met(&self) -> bool {
        self.accepted && self.value >= 0.0
    }
}

/// Why the kept filter of a search misses the targets, in words.
fn unmet_reason(
    search: &[RecoveryTried],
    figures: &[LqgFigures],
    loop_check: &LoopCheck,
    targets: &LqgTargets,
    estimator: &Estimator,
) -> String {
    let (_, red, rigid) = score(figures, targets);
    let rejected = search.iter().filter(|t| !t.loop_check.stable).count();
    let model = loop_check.loop_model;
    let decay = loop_check.required_decay_per_s;
    let tol = 100.0 * DECAY_TOLERANCE;
    let mut stability = if loop_check.stable {
        if rejected > 0 {
            format!(
                "; {rejected} of {} filters tried rejected: their {model} loop is unstable or decays slower than {decay:.3} 1/s (PID + LQ's less {tol:.0} %)",
                search.len(),
            )
        } else {
            String::new()
        }
    } else {
        format!(
            "; no filter tried gives a {model} loop that decays at {decay:.3} 1/s (PID + LQ's less {tol:.0} %): the closest decays at {:.3} 1/s",
            loop_check.worst_decay_per_s()
        )
    };
    if let Some(w) = loop_check.whole_rotor.as_ref().filter(|w| !w.stable) {
        let unstable = search
            .iter()
            .filter(|t| t.loop_check.whole_rotor.as_ref().is_some_and(|w| !w.stable))
            .count();
        stability.push_str(&format!(
            "; {unstable} of {} filters tried unstable on the whole rotor as built ({} plane modes), the one kept least: its least damped growing pole has damping ratio {:.3e}",
            search.len(),
            w.plane_modes,
            w.worst_damping()
        ));
    }
    let (e1, db, band) = (
        RECOVERY_EXPONENTS[1],
        targets.reduction_db,
        targets.rigid_band_db,
    );
    format!(
        "no recovery current up to 1e{} A meets the targets (≥ {db} dB at every elastic peak, rigid band within ±{band} dB); σ_i = {:.3e} A came closest: smallest reduction {red:.1} dB, largest rigid-band change {rigid:.1} dB{stability}",
        f64::from(e1) / 2.0,
        estimator.recovery_current_a
    )
}
