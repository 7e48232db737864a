//! The 1× (synchronous) response read from a time simulation: amplitude and phase of every
//! sensor signal and every AMB axis current, the transmitted bearing force and the orbit, with
//! the residual of the fit that shows whether the response is steady.
//!
//! Over a window of whole revolutions of the rotor angle `θ(t) = 2π ∫ Ω dt` (θ = 0 at t = 0,
//! the reference of an unbalance's `angle_deg`), each signal is fitted by least squares as
//!
//! ```text
//! v(t) ≈ c + a cos θ + b sin θ = c + Re(P e^{jθ}),   P = a − j b,
//! amplitude |P|,  phase arg P   (v = c + |P| cos(θ + arg P)),
//! residual = RMS(v − fit) / (|P| / √2)
//! ```
//!
//! (the offset `c` takes the static current of a horizontal rotor). The residual is small when
//! the response is steady and synchronous; a transient still decaying, a sub-harmonic or a
//! run-away shows there. `change` compares the fits over the two halves of the window: the
//! largest relative difference of a sensor amplitude, near zero once the run has settled. The
//! response is called steady when the residual is at most [`STEADY_RESIDUAL`] (what is not 1×
//! carries at most a tenth of the 1× RMS) and the change at most [`STEADY_CHANGE`].
//!
//! The transmitted force of an AMB axis is the linearised bearing force `k_i I + k_s X` of the
//! phasors, `X` the displacement at the AMB station read off the straight line through the two
//! nearest sensors of that direction (a rigid-shaft estimate between the sensors; the sensor
//! itself when there is one). At the end of a constant-speed run one window is fitted
//! ([`SteadyOneX::at_end`]); along a run-up, consecutive windows give the 1× against speed
//! ([`SteadyOneX::windows`]).

use crate::input::RotorSpec;
use crate::sim::one_x::{fit, rotor_angle};
use crate::sim::{History, Simulation};
use faer::c64;
use serde::Serialize;
use std::f64::consts::PI;

/// The largest fit residual of a steady response (module doc).
pub const STEADY_RESIDUAL: f64 = 0.1;

/// The largest change of a steady response's amplitude between the window's halves.
pub const STEADY_CHANGE: f64 = 0.05;

/// The 1× response over one window of whole revolutions (module doc).
#[derive(Clone, Debug, Serialize)]
pub struct SteadyOneX {
    /// Mean measured speed over the window, Hz.
    pub speed_hz: f64,
    pub start_s: f64,
    pub end_s: f64,
    pub revolutions: f64,
    /// The sensor signals (x, y of each sensor in file order) and the AMB axes, by name.
    pub signals: Vec<String>,
    pub axes: Vec<String>,
    /// Per sensor signal: 1× amplitude (m) and phase (degrees, against the rotor angle).
    pub sensor_amplitude_m: Vec<f64>,
    pub sensor_phase_deg: Vec<f64>,
    /// Per AMB axis: 1× current amplitude (A) and phase (degrees).
    pub current_amplitude_a: Vec<f64>,
    pub current_phase_deg: Vec<f64>,
    /// Per AMB: the larger 1× current amplitude of its two axes, A.
    pub current_1x_a: Vec<f64>,
    /// Per AMB: the larger 1× transmitted force amplitude of its two axes, N.
    pub force_1x_n: Vec<f64>,
    /// Per sensor: the larger 1× displacement amplitude of x and y, m.
    pub orbit_1x_m: Vec<f64>,
    /// The largest fit residual over the sensor signals (module doc).
    pub residual: f64,
    /// The largest relative change of a sensor amplitude between the window's two halves.
    pub change: f64,
    /// The residual and the change within [`STEADY_RESIDUAL`] and [`STEADY_CHANGE`]: a steady
    /// synchronous response (otherwise a transient, a sub-harmonic or a limit cycle remains, and
    /// the amplitudes are not a steady state).
    pub steady: bool,
}

/// The straight-line weights of the sensors for station `z` (the two nearest sensors).
fn station_weights(sensor_z: &[f64], z: f64) -> Vec<(usize, f64)> {
    let mut idx: Vec<usize> = (0..sensor_z.len()).collect();
    idx.sort_by(|&a, &b| (sensor_z[a] - z).abs().total_cmp(&(sensor_z[b] - z).abs()));
    match idx.as_slice() {
        [] => Vec::new(),
        [only] => vec![(*only, 1.0)],
        [a, b, ..] if (sensor_z[*a] - sensor_z[*b]).abs() < 1e-12 => vec![(*a, 1.0)],
        [a, b, ..] => {
            let t = (z - sensor_z[*a]) / (sensor_z[*b] - sensor_z[*a]);
            vec![(*a, 1.0 - t), (*b, t)]
        }
    }
}

fn phase_deg(p: c64) -> f64 {
    p.im.atan2(p.re).to_degrees()
}

impl SteadyOneX {
    /// The fit over samples `a..b` of the history (`theta` from [`rotor_angle`]); None when the
    /// window is too short to fit.
    pub fn over(
        sim: &Simulation,
        spec: &RotorSpec,
        h: &History,
        theta: &[f64],
        (a, b): (usize, usize),
    ) -> Option<SteadyOneX> {
        if b < a + 8 || b > h.len() {
            return None;
        }
        let mid = (a + b) / 2;
        let mut sensor = Vec::new();
        let (mut residual, mut change) = (0.0f64, 0.0f64);
        for v in &h.sensor_m {
            let (p, rms) = fit(v, theta, (a, b))?;
            let (p0, _) = fit(v, theta, (a, mid))?;
            let (p1, _) = fit(v, theta, (mid, b))?;
            let amp = p.norm().max(f64::MIN_POSITIVE);
            residual = residual.max(rms / (amp / 2f64.sqrt()));
            change = change.max((p1.norm() - p0.norm()).abs() / amp);
            sensor.push(p);
        }
        let sensor_z: Vec<f64> = spec.sensors.iter().map(|s| s.z).collect();
        let na = spec.ambs.len();
        let (mut current, mut cur_1x, mut force) = (Vec::new(), vec![0.0f64; na], vec![0.0f64; na]);
        for (k, ax) in sim.design.axes.iter().enumerate() {
            let (i, _) = fit(&h.current_a[k], theta, (a, b))?;
            let amb = &spec.ambs[ax.amb_index];
            let dir = usize::from(ax.name.ends_with("_y"));
            let x: c64 = station_weights(&sensor_z, amb.z)
                .iter()
                .map(|&(s, w)| sensor[2 * s + dir] * w)
                .sum();
            let f = i * amb.current_gain + x * amb.negative_stiffness;
            cur_1x[ax.amb_index] = cur_1x[ax.amb_index].max(i.norm());
            force[ax.amb_index] = force[ax.amb_index].max(f.norm());
            current.push(i);
        }
        let n = (b - a) as f64;
        Some(SteadyOneX {
            speed_hz: h.speed_hz[a..b].iter().sum::<f64>() / n,
            start_s: h.time_s[a],
            end_s: h.time_s[b - 1],
            revolutions: (theta[b - 1] - theta[a]) / (2.0 * PI),
            signals: sim
                .sensors
                .iter()
                .flat_map(|s| [format!("{s}_x"), format!("{s}_y")])
                .collect(),
            axes: sim.design.axes.iter().map(|a| a.name.clone()).collect(),
            sensor_amplitude_m: sensor.iter().map(|p| p.norm()).collect(),
            sensor_phase_deg: sensor.iter().map(|&p| phase_deg(p)).collect(),
            current_amplitude_a: current.iter().map(|p| p.norm()).collect(),
            current_phase_deg: current.iter().map(|&p| phase_deg(p)).collect(),
            current_1x_a: cur_1x,
            force_1x_n: force,
            orbit_1x_m: sensor
                .chunks(2)
                .map(|xy| xy.iter().map(|p| p.norm()).fold(0.0, f64::max))
                .collect(),
            residual,
            change,
            steady: residual <= STEADY_RESIDUAL && change <= STEADY_CHANGE,
        })
    }

    /// The fit over the last `revolutions` whole revolutions of a run (at most the last half of
    /// the history, at least one revolution).
    pub fn at_end(
        sim: &Simulation,
        spec: &RotorSpec,
        h: &History,
        revolutions: f64,
    ) -> Option<SteadyOneX> {
        let theta = rotor_angle(h);
        let last = *theta.last()?;
        let revs = revolutions.min((0.5 * last / (2.0 * PI)).floor()).max(1.0);
        let from = last - 2.0 * PI * revs;
        let a = theta.iter().position(|&t| t >= from - 1e-9)?;
        Self::over(sim, spec, h, &theta, (a, h.len()))
    }

    /// Consecutive windows of `revolutions` whole revolutions over the whole history (a
    /// run-up's 1× against speed).
    pub fn windows(
        sim: &Simulation,
        spec: &RotorSpec,
        h: &History,
        revolutions: f64,
    ) -> Vec<SteadyOneX> {
        let theta = rotor_angle(h);
        let mut out = Vec::new();
        let mut start = 0;
        for k in 1..h.len() {
            if theta[k] - theta[start] >= 2.0 * PI * revolutions {
                out.extend(Self::over(sim, spec, h, &theta, (start, k)));
                start = k;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sinusoid with an offset, sampled at a rate that is no multiple of its frequency
    /// (10 kHz at 123.4 Hz: 81.04 samples a revolution): the fit returns its amplitude, phase and
    /// offset to round-off, with a residual at round-off; a 2× component of a tenth of the
    /// amplitude leaves the 1× amplitude within 2e-3 and shows as a residual of 0.1 (its RMS
    /// over the 1× RMS) within 5e-3 (the 49.4 revolutions are not whole: the 2× leaks by
    /// about 0.1 / (2π · 49) into the 1×).
    #[test]
    fn fit_recovers_a_sinusoid_and_its_residual() {
        let (f, fs, n) = (123.4, 1e4, 4000);
        let theta: Vec<f64> = (0..n).map(|k| 2.0 * PI * f * k as f64 / fs).collect();
        let (amp, phase, offset) = (2.5e-6, 0.7, 3e-5);
        let v: Vec<f64> = theta
            .iter()
            .map(|t| offset + amp * (t + phase).cos())
            .collect();
        let (p, rms) = fit(&v, &theta, (0, n)).expect("fit");
        assert!((p.norm() - amp).abs() < 1e-12 * amp, "{}", p.norm());
        assert!((p.im.atan2(p.re) - phase).abs() < 1e-10);
        assert!(rms < 1e-12 * amp);
        let w: Vec<f64> = v
            .iter()
            .zip(&theta)
            .map(|(x, t)| x + 0.1 * amp * (2.0 * t).sin())
            .collect();
        let (q, rms) = fit(&w, &theta, (0, n)).expect("fit");
        assert!((q.norm() - amp).abs() < 2e-3 * amp, "{}", q.norm());
        let residual = rms / (q.norm() / 2f64.sqrt());
        assert!((residual - 0.1).abs() < 5e-3, "{residual}");
    }
}
