//! Gain tuning of the lead-lag PIDs: the gains (one per AMB, the same for its x and y axes) such
//! that the two lowest closed-loop modes at rest sit at the target frequencies of the parallel and
//! conical rigid modes (default 35 and 85 Hz, Fig. 4). Newton's method on `log f(log K)` with a
//! finite-difference Jacobian, from the rigid-rotor estimate `k_i K |C(jω)| − k_s = M ω² / n_AMB`.

use super::analysis::{closed_loop_modes, distinct};
use super::augmented::{Augmented, Axis, AxisPath};
use crate::control::LeadLag;
use crate::input::{Amb, PidSpec, RotorSpec};
use crate::statespace::StateSpace;
use faer::c64;
use std::f64::consts::PI;

/// Why the tuning failed.
#[derive(Debug, thiserror::Error)]
pub enum TuningError {
    #[error("the PID gain tuning did not reach the rigid-mode targets {targets:?} Hz: {} (after {iterations} iterations, with the gains {gains:?} A/m, one per AMB; the loop's poles at rest with those gains: {poles}); give [controller.pid] gains", missed_words(*.targets, .last))]
    NoConvergence {
        targets: [f64; 2],
        /// The two lowest modes with the last gains, Hz (in words: [`missed_words`]).
        last: Vec<f64>,
        iterations: usize,
        /// The last gains tried, A/m.
        gains: Vec<f64>,
        /// The PID loop's poles at rest with those gains (lowest frequency first), in words.
        poles: String,
    },
    #[error("the closed loop has no two oscillating modes above a quarter of the lowest target to tune (with the gains {gains:?} A/m, one per AMB, its poles at rest: {poles}); give [controller.pid] gains or other rigid_targets_hz")]
    NoModes {
        /// The gains tried, A/m.
        gains: Vec<f64>,
        /// The PID loop's poles at rest with those gains, in words.
        poles: String,
    },
    #[error("the PID gains {gains:?} A/m place the rigid modes at the targets {targets:?} Hz but the loop at rest is unstable: its pole at {pole_re:.3} {pole_im:+.3}i /s has a positive real part; {cause}")]
    Unstable {
        targets: [f64; 2],
        gains: Vec<f64>,
        pole_re: f64,
        pole_im: f64,
        cause: String,
    },
    #[error("the PID gain tuning toward the rigid-mode targets {targets:?} Hz ends statically unstable at rest: at AMB {amb}, k_i K(0) = {ki_k0:.4e} N/m is not above k_s = {ks:.4e} N/m, so the bearing's negative stiffness exceeds the law's static stiffness and the rotor has no equilibrium; it is held only with K(0) > k_s / k_i = {k0_needed:.4e} A/m at that AMB (the gains {gains:?} A/m, one per AMB). {detail}")]
    StaticallyUnstable {
        targets: [f64; 2],
        /// The first AMB where `k_i K(0) ≤ k_s`.
        amb: String,
        /// `k_i K(0)` there, N/m.
        ki_k0: f64,
        /// Its negative stiffness `k_s`, N/m.
        ks: f64,
        /// The static gain that would hold the rotor there, `k_s / k_i`, A/m.
        k0_needed: f64,
        /// The last gains tried, A/m.
        gains: Vec<f64>,
        /// The PID loop's poles at rest with those gains, why the targets ask for them and what
        /// to change ([`lead_advice`]), in words.
        detail: String,
    },
    #[error("{ambs} AMB(s) and {sensors} sensor(s): levitating the 4 rigid-body DOF (2 translations, 2 tilts) needs at least 2 AMBs and 2 sensors at distinct stations")]
    TooFewAxes { ambs: usize, sensors: usize },
}

/// The root cause of an unstable tuned loop: the static condition `k_i K > k_s` per AMB, else
/// a mode the PIDs do not damp (an elastic mode between an AMB and its sensor, non-collocated).
///
/// The tuning sets `k_i K |C(jω_t)| ≈ k_s + m ω_t²` (m = rotor mass per AMB), so `k_i K` does not
/// depend on `k_i` (the tuned K scales as 1/k_i): with a lead ratio `|C(jω_t)| / C(0)` the static
/// condition needs `m ω_t² > k_s (|C(jω_t)|/C(0) − 1)`, met above the frequency this finds.
fn instability_cause(rotor: &RotorSpec, gains: &[f64], mass: f64, pole: c64) -> String {
    for (a, g) in rotor.ambs.iter().zip(gains) {
        if a.current_gain * g <= a.negative_stiffness {
            return format!(
                "at AMB {}, k_i K = {:.3e} N/m is not above k_s = {:.3e} N/m (the static condition). {}",
                a.name,
                a.current_gain * g,
                a.negative_stiffness,
                lead_advice(rotor, mass, a.negative_stiffness),
            );
        }
    }
    format!(
        "k_i K > k_s holds at every AMB: the mode at {:.1} Hz is destabilised (sensor and AMB not \
         collocated, or the lead-lag gives phase lag there: its lead sits near the rigid modes): \
         move the sensor nearer the AMB, or change the lead-lag (pid.t1, pid.t2, pid.alpha1, \
         pid.alpha2) or the targets",
        pole.im.abs() / (2.0 * PI)
    )
}

/// Why a tuning toward the targets keeps the static stiffness `k_i K` below an AMB's `k_s`
/// (rotor mass `mass`), and what to change ([`instability_cause`]'s reasoning).
fn lead_advice(rotor: &RotorSpec, mass: f64, ks: f64) -> String {
    let lead = LeadLag::new(
        &PidSpec {
            integral_time: None,
            ..rotor.controller.pid.clone()
        },
        1.0,
    );
    let ratio = |f: f64| lead.transfer(c64::new(0.0, 2.0 * PI * f)).norm();
    let m = mass / rotor.ambs.len().max(1) as f64;
    let met = |f: f64| m * (2.0 * PI * f).powi(2) > ks * (ratio(f) - 1.0);
    let t = rotor.controller.pid.rigid_targets_hz[0];
    let needed = (1..=400)
        .map(|i| t * 1.02f64.powi(i))
        .find(|&f| met(f))
        .map_or(
            "no frequency below 2700× the target: lower the lead".to_string(),
            |f| format!("a lowest rigid-mode target above about {f:.0} Hz"),
        );
    format!(
        "The targets ask for k_i K |C(jω)| ≈ k_s + m ω² at the rigid mode, and this lead-lag \
         has |C(jω)|/C(0) = {:.1} at {t} Hz, so its static stiffness stays below k_s whatever \
         k_i is (the tuned K scales as 1/k_i). Change one of: {needed}; less lead \
         (pid.alpha1, pid.alpha2 nearer 1, or pid.t1, pid.t2 smaller); a lower k_s (bias \
         current)",
        ratio(t),
    )
}

/// The first AMB at which the lead-lag with `gains` (one per AMB) is statically unstable at
/// rest, with its gain: its static stiffness `k_i K(0)` (`K(0)` the gain, the lead-lag's sections
/// being 1 at `s = 0`) not above the negative stiffness `k_s`, so `m ẍ = (k_s − k_i K(0)) x` has
/// no restoring force. None with an integral action (`K(0)` unbounded) or when `k_i K(0) > k_s`
/// at every AMB.
fn static_shortfall<'r>(rotor: &'r RotorSpec, gains: &[f64]) -> Option<(&'r Amb, f64)> {
    if rotor.controller.pid.integral_time.is_some() {
        return None;
    }
    rotor
        .ambs
        .iter()
        .zip(gains.iter().copied())
        .find(|(a, g)| a.current_gain * g <= a.negative_stiffness)
}

/// Each target against the closed-loop mode the last gains give, `the 1st rigid mode at 22.24 Hz,
/// 2.76 Hz (11.0 %) below its 25.0 Hz target`.
fn missed_words(targets: [f64; 2], last: &[f64]) -> String {
    let words: Vec<String> = targets
        .iter()
        .zip(last)
        .enumerate()
        .map(|(i, (t, f))| {
            let side = if f < t { "below" } else { "above" };
            format!(
                "the {} rigid mode at {f:.2} Hz, {:.2} Hz ({:.1} %) {side} its {t:.1} Hz target",
                ["1st", "2nd"][i],
                (f - t).abs(),
                100.0 * (f - t).abs() / t
            )
        })
        .collect();
    if words.is_empty() {
        "no rigid mode found".to_string()
    } else {
        words.join("; ")
    }
}

/// The poles of the PID loop at rest with `gains`, oscillating ones once (positive imaginary
/// part), lowest frequency first, as `re ± im i 1/s`; at most 12.
fn poles_text(plant: &StateSpace, axes: &[Axis], paths: &PathsFor, gains: &[f64]) -> String {
    let eig = paths(gains)
        .and_then(|p| Augmented::from_paths(plant, axes, &p).ok())
        .and_then(|aug| {
            crate::linalg::balance::balanced_eigenvalues(aug.closed(None).as_ref()).ok()
        });
    let Some(mut eig) = eig else {
        return "not computable".into();
    };
    eig.retain(|p| p.im >= 0.0);
    eig.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
    let shown: Vec<String> = eig
        .iter()
        .take(12)
        .map(|p| {
            if p.im == 0.0 {
                format!("{:.4e}", p.re)
            } else {
                format!("{:.4e} ± {:.4e}i", p.re, p.im)
            }
        })
        .collect();
    let more = eig.len().saturating_sub(12);
    let tail = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!("{} 1/s{tail}", shown.join(", "))
}

/// The pole of largest real part of the PID loop at rest.
fn rightmost_pole(aug: &Augmented) -> Option<c64> {
    crate::linalg::balance::balanced_eigenvalues(aug.closed(None).as_ref())
        .ok()?
        .into_iter()
        .max_by(|a, b| a.re.total_cmp(&b.re))
}

/// One gain per AMB → one lead-lag per axis (the gain of the axis' AMB; with fewer gains than
/// AMBs, the last gain).
pub fn pids_for(spec: &PidSpec, axes: &[Axis], gains: &[f64]) -> Vec<LeadLag> {
    axes.iter()
        .map(|ax| LeadLag::new(spec, gains[ax.amb_index.min(gains.len() - 1)]))
        .collect()
}

/// The rigid rotor has 4 lateral DOF: it needs 2 AMBs (4 axes) and 2 sensor stations.
pub fn check_axes(rotor: &RotorSpec) -> Result<(), TuningError> {
    let mut z: Vec<f64> = rotor.sensors.iter().map(|s| s.z).collect();
    z.sort_by(f64::total_cmp);
    z.dedup();
    let mut za: Vec<f64> = rotor.ambs.iter().map(|a| a.z).collect();
    za.sort_by(f64::total_cmp);
    za.dedup();
    if za.len() < 2 || z.len() < 2 {
        return Err(TuningError::TooFewAxes {
            ambs: rotor.ambs.len(),
            sensors: rotor.sensors.len(),
        });
    }
    Ok(())
}

/// The axis paths of the loop for given lead-lag gains (A/m, one per AMB).
pub type PathsFor<'a> = dyn Fn(&[f64]) -> Option<Vec<AxisPath>> + 'a;

/// The two lowest closed-loop modes above a quarter of the lowest target: the rigid modes (the
/// slow modes of the integral action, near `1 / (2π T_i)`, are left out).
fn lowest_two(
    plant: &StateSpace,
    axes: &[Axis],
    paths: &PathsFor,
    spec: &PidSpec,
    gains: &[f64],
) -> Option<Vec<f64>> {
    let aug = Augmented::from_paths(plant, axes, &paths(gains)?).ok()?;
    let (modes, _) = closed_loop_modes(&aug.closed(None)).ok()?;
    let floor = 0.25 * spec.rigid_targets_hz[0];
    let d: Vec<_> = distinct(&modes)
        .into_iter()
        .filter(|m| m.frequency_hz > floor)
        .collect();
    (d.len() >= 2).then(|| vec![d[0].frequency_hz, d[1].frequency_hz])
}

/// The first gain of the tuning: the rigid rotor's estimate at the first target frequency
/// (each of the AMBs carrying its share of the mass, `(k_s + m ω² / n) / (k_i |C(jω)|)` with
/// the lead-lag at unit gain), never below the static requirement `k_i K > k_s` (1.2 k_s / k_i).
fn initial_gain(rotor: &RotorSpec, mass: f64) -> f64 {
    let spec = &rotor.controller.pid;
    let w = 2.0 * PI * spec.rigid_targets_hz[0];
    let amb = &rotor.ambs[0];
    let mag = LeadLag::new(
        &PidSpec {
            integral_time: None,
            ..spec.clone()
        },
        1.0,
    )
    .transfer(c64::new(0.0, w))
    .norm();
    ((amb.negative_stiffness + mass * w * w / rotor.ambs.len() as f64) / (amb.current_gain * mag))
        .max(1.2 * amb.negative_stiffness / amb.current_gain)
}

/// The Newton step of the log gains from the Jacobian `jac` (targets × gains) and the residual
/// `r`: Cramer's rule for two gains and two targets (None when singular); otherwise one target
/// (one AMB, or more AMBs sharing the first target) and a common gain.
fn newton_step(jac: &[Vec<f64>], r: &[f64], n_gains: usize) -> Option<Vec<f64>> {
    if n_gains == 2 && jac.len() == 2 {
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        if det.abs() < 1e-14 {
            return None;
        }
        Some(vec![
            -(jac[1][1] * r[0] - jac[0][1] * r[1]) / det,
            -(-jac[1][0] * r[0] + jac[0][0] * r[1]) / det,
        ])
    } else {
        let s: f64 = jac[0].iter().sum();
        Some(vec![-r[0] / s; n_gains])
    }
}

/// What a failed tuning says: the loop it tuned and the rotor's AMBs.
struct Failure<'a> {
    plant: &'a StateSpace,
    axes: &'a [Axis],
    paths: &'a PathsFor<'a>,
    rotor: &'a RotorSpec,
    mass: f64,
}

impl Failure<'_> {
    /// The loop at rest with `gains` statically unstable at an AMB ([`static_shortfall`]).
    fn statically(&self, gains: &[f64]) -> Option<TuningError> {
        let (a, g) = static_shortfall(self.rotor, gains)?;
        Some(TuningError::StaticallyUnstable {
            targets: self.rotor.controller.pid.rigid_targets_hz,
            amb: a.name.clone(),
            ki_k0: a.current_gain * g,
            ks: a.negative_stiffness,
            k0_needed: a.negative_stiffness / a.current_gain,
            gains: gains.to_vec(),
            detail: format!(
                "The loop's poles at rest with those gains: {}. {}",
                poles_text(self.plant, self.axes, self.paths, gains),
                lead_advice(self.rotor, self.mass, a.negative_stiffness)
            ),
        })
    }

    /// No two rigid modes to tune with `gains`: statically unstable, else [`TuningError::NoModes`].
    fn no_modes(&self, gains: &[f64]) -> TuningError {
        self.statically(gains)
            .unwrap_or_else(|| TuningError::NoModes {
                poles: poles_text(self.plant, self.axes, self.paths, gains),
                gains: gains.to_vec(),
            })
    }

    /// The targets not reached, the last modes `last` with `gains` after `iterations`:
    /// statically unstable, else [`TuningError::NoConvergence`].
    fn no_convergence(&self, last: Vec<f64>, gains: &[f64], iterations: usize) -> TuningError {
        let targets = self.rotor.controller.pid.rigid_targets_hz;
        self.statically(gains)
            .unwrap_or_else(|| TuningError::NoConvergence {
                targets,
                last,
                iterations,
                poles: poles_text(self.plant, self.axes, self.paths, gains),
                gains: gains.to_vec(),
            })
    }
}

/// Tunes the gains on the AMB plant at rest, the loop of each gain vector being `paths(gains)`
/// (the paper's filter and eq. 27, with the signal chain when the rotor file gives one).
pub fn tune(
    plant_at_rest: &StateSpace,
    axes: &[Axis],
    paths: &PathsFor,
    rotor: &RotorSpec,
    mass: f64,
) -> Result<Vec<f64>, TuningError> {
    let spec = &rotor.controller.pid;
    check_axes(rotor)?;
    let targets = spec.rigid_targets_hz;
    let mut x: Vec<f64> = vec![initial_gain(rotor, mass).ln(); rotor.ambs.len()];
    let nt = rotor.ambs.len().min(2);
    let eval = |x: &[f64]| -> Option<Vec<f64>> {
        let g: Vec<f64> = x.iter().map(|v| v.exp()).collect();
        lowest_two(plant_at_rest, axes, paths, spec, &g)
            .map(|f| (0..nt).map(|i| (f[i] / targets[i]).ln()).collect())
    };
    let mut last = vec![];
    let gains_of = |x: &[f64]| -> Vec<f64> { x.iter().map(|v| v.exp()).collect() };
    let why = Failure {
        plant: plant_at_rest,
        axes,
        paths,
        rotor,
        mass,
    };
    let no_modes = |x: &[f64]| why.no_modes(&gains_of(x));
    let failed = |last: Vec<f64>, x: &[f64], iterations: usize| {
        why.no_convergence(last, &gains_of(x), iterations)
    };
    for it in 0..60 {
        let r = eval(&x).ok_or_else(|| no_modes(&x))?;
        last = r.iter().zip(targets).map(|(v, t)| t * v.exp()).collect();
        if r.iter().all(|v| v.abs() < 1e-9) {
            let gains = gains_of(&x);
            // A tuning that reports success has checked stability.
            let aug = paths(&gains)
                .and_then(|p| Augmented::from_paths(plant_at_rest, axes, &p).ok())
                .ok_or_else(|| no_modes(&x))?;
            if let Some(p) = rightmost_pole(&aug).filter(|p| p.re >= 0.0) {
                return Err(TuningError::Unstable {
                    targets,
                    cause: instability_cause(rotor, &gains, mass, p),
                    gains,
                    pole_re: p.re,
                    pole_im: p.im,
                });
            }
            return Ok(gains);
        }
        // Jacobian by forward differences in log gain.
        let h = 1e-5;
        let mut jac = vec![vec![0.0; x.len()]; nt];
        for j in 0..x.len() {
            let mut xp = x.clone();
            xp[j] += h;
            let rp = eval(&xp).ok_or_else(|| no_modes(&xp))?;
            for i in 0..nt {
                jac[i][j] = (rp[i] - r[i]) / h;
            }
        }
        let Some(step) = newton_step(&jac, &r, x.len()) else {
            return Err(failed(last, &x, it));
        };
        let big = step.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let scale = if big > 0.5 { 0.5 / big } else { 1.0 };
        for (xi, si) in x.iter_mut().zip(&step) {
            *xi += scale * si;
        }
    }
    Err(failed(last, &x, 60))
}

#[cfg(test)]
mod tests {
    use super::missed_words;

    /// Each target with its mode, the gap in hertz and in per cent of the target, and its side.
    #[test]
    fn a_missed_target_is_said_with_its_shortfall() {
        let w = missed_words([25.0, 45.0], &[22.24, 51.03]);
        assert_eq!(
            w,
            "the 1st rigid mode at 22.24 Hz, 2.76 Hz (11.0 %) below its 25.0 Hz target; the 2nd \
             rigid mode at 51.03 Hz, 6.03 Hz (13.4 %) above its 45.0 Hz target"
        );
    }
}
