//! The thrust axis with its PD controller (paper §7, eq. 34) as a study result, on the loop as
//! built: the PD sampled by the DSP with the signal chain ([`sampled_loop`]) where the study's
//! loop is sampled, the analog PD of eq. 34 where it is not (asked for, or no rate anywhere).
//! A vertical rotor's thrust AMB carries its weight ([`ThrustStaticPoint`]); the loop is then
//! linearised at that point when the file gives the bias current. The result: the analog
//! natural frequency, damping and static compliance at the centre (the paper's numbers), the
//! stability verdict (the sampled loop's spectral radius and its levitation mode), the
//! frequency response `|z / F_z|` (Fig. 14) on [`FREQUENCY_POINTS`] log-spaced frequencies from
//! 1 Hz to 1 kHz (or to just below the Nyquist frequency of a slower DSP) and the response to a
//! force step (Fig. 15) over ten periods of the loop's natural frequency, at
//! [`SAMPLES_PER_PERIOD`] samples a period for the analog loop (its exact zero-order hold) and
//! at every sample of the DSP (at most [`STEP_POINTS`] kept) for the sampled one.

use crate::closedloop::analysis::{log_grid, magnitude};
use crate::closedloop::thrust::sampled::{sampled_loop, SampledThrust};
use crate::closedloop::thrust::step_of;
use crate::closedloop::thrust::weight::ThrustStaticPoint;
use crate::closedloop::{DesignError, ThrustAxis};
use crate::control::AxisChain;
use crate::input::Discretisation;
use serde::Serialize;
use std::f64::consts::PI;

/// Points of the frequency response, 1 Hz to 1 kHz.
pub const FREQUENCY_POINTS: usize = 800;
/// Samples per period of the natural frequency in the analog step response (ten periods).
pub const SAMPLES_PER_PERIOD: usize = 200;
/// Largest number of samples kept of the sampled loop's step response (evenly strided).
pub const STEP_POINTS: usize = 2000;

/// The DSP that runs the thrust PD: the chain elements of its axis, its rate (Hz) and rule.
#[derive(Clone, Debug, PartialEq)]
pub struct ThrustDsp {
    pub chain: AxisChain,
    pub sample_rate_hz: f64,
    pub discretisation: Discretisation,
}

/// What the thrust study is made of: the axis of the file, its DSP (None: the analog loop)
/// and, for a vertical rotor, its static point.
#[derive(Clone, Debug)]
pub struct ThrustSetup {
    pub axis: ThrustAxis,
    pub dsp: Option<ThrustDsp>,
    pub static_point: Option<ThrustStaticPoint>,
}

/// The step response's part of [`ThrustResponse`].
#[derive(Clone, Debug, Serialize)]
pub struct ThrustStep {
    pub force_n: f64,
    pub time_s: Vec<f64>,
    pub z_m: Vec<f64>,
    pub current_a: Vec<f64>,
}

/// The thrust axis's figures (module doc; the document of `ambrotor thrust --json`).
#[derive(Clone, Debug, Serialize)]
pub struct ThrustResponse {
    pub rotor: String,
    /// The loop of the verdict and the figures, in words.
    pub loop_line: String,
    /// The axis as the file gives it.
    pub axis: ThrustAxis,
    /// The analog loop at the centre (eq. 34).
    pub natural_frequency_hz: f64,
    pub damping_ratio: f64,
    pub static_compliance_m_per_n: f64,
    /// A vertical rotor's static point under its weight (None: horizontal).
    pub static_point: Option<ThrustStaticPoint>,
    /// The axis the loop is analysed on: the file's, or linearised at the static point.
    pub analysed_axis: ThrustAxis,
    /// The analog `ω_n`, `ζ` of [`ThrustResponse::analysed_axis`].
    pub analysed_natural_frequency_hz: f64,
    pub analysed_damping_ratio: f64,
    /// The DSP's loop (None: the analog loop).
    pub sampled: Option<SampledThrust>,
    pub stable: bool,
    /// The verdict in words.
    pub verdict: String,
    pub frequency_hz: Vec<f64>,
    pub magnitude_m_per_n: Vec<f64>,
    pub step: ThrustStep,
}

/// The verdict in words of the loop `sampled` (None: the analog PD, stable when it levitates).
fn verdict(sampled: Option<&SampledThrust>, analog: &ThrustAxis) -> String {
    match sampled {
        None => format!(
            "thrust PD (analog): stable, ω_n {:.3} Hz, ζ {:.4}",
            analog.natural_frequency() / (2.0 * PI),
            analog.damping_ratio()
        ),
        Some(s) => {
            let (l, w) = (&s.levitation, &s.least_damped);
            let word = if s.stable { "stable" } else { "UNSTABLE" };
            format!(
                "thrust PD as built: {word}, spectral radius {:.6}; levitation mode {:.3} Hz, \
                 ζ {:.4}; least damped mode {:.3} Hz, ζ {:.4} (|z| {:.6})",
                s.spectral_radius,
                l.frequency_hz,
                l.damping_ratio,
                w.frequency_hz,
                w.damping_ratio,
                w.z_abs
            )
        }
    }
}

/// The loop of `setup` in words.
fn loop_line(setup: &ThrustSetup) -> String {
    let lag = |f: Option<f64>| f.map_or("ideal".to_string(), |f| format!("{f} Hz lag"));
    match &setup.dsp {
        None => "thrust loop: ANALOG, the PD of eq. 34 (ideal derivative, no chain)".into(),
        Some(d) => format!(
            "thrust loop as built: the PD sampled at {} Hz ({}), derivative filter {:.1} Hz, \
             delay {:.1} µs, amplifier {}, sensor {}",
            d.sample_rate_hz,
            match d.discretisation {
                Discretisation::Tustin => "Tustin",
                Discretisation::Zoh => "zero-order hold",
            },
            setup.axis.derivative_filter_hz,
            1e6 * d.chain.delay_s,
            lag(d.chain.amplifier_bandwidth_hz),
            lag(d.chain.sensor_bandwidth_hz)
        ),
    }
}

/// Frequency response, step response and verdict of `axis` on `dsp` (module doc).
type Figures = (Vec<f64>, Vec<f64>, ThrustStep, Option<SampledThrust>);

fn figures(
    axis: &ThrustAxis,
    dsp: Option<&ThrustDsp>,
    step_n: f64,
) -> Result<Figures, DesignError> {
    let period = 2.0 * PI / axis.natural_frequency();
    let (top, sys, r, sampled) = match dsp {
        None => {
            let sys = axis.closed_loop()?;
            let dt = period / SAMPLES_PER_PERIOD as f64;
            let r = step_of(&sys.c2d_zoh(dt)?, step_n, 10 * SAMPLES_PER_PERIOD, 1);
            (1000.0, sys, r, None)
        }
        Some(d) => {
            let lp = sampled_loop(axis, &d.chain, d.sample_rate_hz, d.discretisation)?;
            let steps = (10.0 * period * d.sample_rate_hz).ceil() as usize;
            let every = steps.div_ceil(STEP_POINTS).max(1);
            let r = step_of(&lp.system, step_n, steps, every);
            let top = 1000.0f64.min(0.999 * d.sample_rate_hz / 2.0);
            (top, lp.system, r, Some(lp.verdict))
        }
    };
    let hz = log_grid(1.0, top, FREQUENCY_POINTS);
    let mag = magnitude(&sys, 0, 0, &hz)?;
    let step = ThrustStep {
        force_n: step_n,
        time_s: r.time,
        z_m: r.z,
        current_a: r.current,
    };
    Ok((hz, mag, step, sampled))
}

impl ThrustResponse {
    /// The figures of `setup` (of the rotor `rotor`) under a force step of `step_n` N; refused
    /// for a statically unstable loop (`k_i k_p ≤ k_s`, at the static point when linearised
    /// there: no equilibrium to respond about) or a step that is not finite.
    pub fn new(rotor: &str, setup: &ThrustSetup, step_n: f64) -> Result<Self, DesignError> {
        if !step_n.is_finite() {
            return Err(DesignError::ThrustStepNotFinite { step_n });
        }
        let axis = &setup.axis;
        let analysed = match &setup.static_point {
            Some(p) => p.loaded_axis(axis),
            None => axis.clone(),
        };
        for a in [axis, &analysed] {
            if a.stiffness() <= 0.0 {
                return Err(DesignError::ThrustStaticallyUnstable {
                    ki_kp: a.current_gain * a.kp,
                    ks: a.negative_stiffness,
                });
            }
        }
        let (hz, mag, step, sampled) = figures(&analysed, setup.dsp.as_ref(), step_n)?;
        Ok(Self {
            rotor: rotor.into(),
            loop_line: loop_line(setup),
            axis: axis.clone(),
            natural_frequency_hz: axis.natural_frequency() / (2.0 * PI),
            damping_ratio: axis.damping_ratio(),
            static_compliance_m_per_n: 1.0 / axis.stiffness(),
            static_point: setup.static_point.clone(),
            analysed_natural_frequency_hz: analysed.natural_frequency() / (2.0 * PI),
            analysed_damping_ratio: analysed.damping_ratio(),
            stable: sampled.as_ref().is_none_or(|s| s.stable),
            verdict: verdict(sampled.as_ref(), &analysed),
            analysed_axis: analysed,
            sampled,
            frequency_hz: hz,
            magnitude_m_per_n: mag,
            step,
        })
    }

    /// The step's final (static) displacement `F / k`, with `k = k_i k_p − k_s` of the
    /// analysed axis, m.
    pub fn step_final_m(&self) -> f64 {
        self.step.force_n / self.analysed_axis.stiffness()
    }

    /// The step response's largest displacement `max_t |z(t)|`, m.
    pub fn step_peak_m(&self) -> f64 {
        self.step.z_m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    }
}
