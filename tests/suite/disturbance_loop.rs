//! Disturbance responses of the loop as built (`control::DisturbanceLoop`): exact in
//! the delay against the closed form of the 1-DOF AMB, and in the sampling against a time
//! simulation of the sampled loop.

use crate::control_laws::{grid, jw, one_axis, pid, KI, KS, M};
use ambrotor::control::{zoh_fundamental, Controller, DisturbanceLoop};
use ambrotor::control::{AxisChain, SignalChain};
use ambrotor::input::Discretisation::Tustin;
use ambrotor::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// `m ẍ = k_s x + k_i i + f`: inputs (i, f), outputs (x as the sensor sees it, x).
fn one_dof_disturbed() -> StateSpace {
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => 1.0,
        (1, 0) => KS / M,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (1, 0) => KI / M,
        (1, 1) => 1.0 / M,
        _ => 0.0,
    });
    let c = Mat::from_fn(2, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
    StateSpace::new(a, b, c, Mat::zeros(2, 2), None).unwrap()
}

fn response(chain: SignalChain, hz: &[f64]) -> Vec<c64> {
    let ctl = Controller::Pid(pid()).state_space("x").unwrap();
    let dl = DisturbanceLoop::new(&one_dof_disturbed(), 1, &ctl, &chain).unwrap();
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    dl.response(&w).unwrap().iter().map(|h| h[(0, 0)]).collect()
}

/// With an amplifier lag, a sensor lag and a delay, the compliance `x/f` equals the closed form
/// `1/(m s² − k_s + k_i A(s) e^{−sτ} C(s) S(s))` from 1 Hz to 10 kHz, to 1e-10 relative (the
/// conditioning of the 4-state Hessenberg solves near the rigid resonance).
#[test]
fn analog_disturbance_response_is_the_closed_form() {
    let (fa, fs, tau) = (2500.0, 8000.0, 60e-6);
    let chain = one_axis(
        AxisChain {
            amplifier_bandwidth_hz: Some(fa),
            sensor_bandwidth_hz: Some(fs),
            delay_s: tau,
            ..AxisChain::default()
        },
        None,
        Tustin,
    );
    let hz = grid(1.0, 1e4, 200);
    let p = pid();
    let lag = |s: c64, fc: f64| c64::new(2.0 * PI * fc, 0.0) / (s + 2.0 * PI * fc);
    for (f, h) in hz.iter().zip(response(chain, &hz)) {
        let s = jw(*f);
        let delay = c64::from_polar(1.0, -2.0 * PI * f * tau);
        let exact = c64::new(1.0, 0.0)
            / (s * s * M - KS + p.transfer(s) * lag(s, fa) * lag(s, fs) * delay * KI);
        assert!(
            (h - exact).norm() / exact.norm() < 1e-10,
            "{f} Hz: {h} vs {exact}"
        );
    }
}

/// The sampled loop's fundamental response tends to the analog one as the rate grows: the
/// largest relative difference over 1-500 Hz falls at least 5× per decade of rate (first order
/// in T: the hold's half-sample delay) and is below 1 % at 1 MHz.
#[test]
fn sampled_disturbance_response_converges_to_analog() {
    let hz = grid(1.0, 500.0, 120);
    let exact = response(one_axis(AxisChain::default(), None, Tustin), &hz);
    let mut previous = f64::INFINITY;
    for fs in [1e4, 1e5, 1e6] {
        let h = response(one_axis(AxisChain::default(), Some(fs), Tustin), &hz);
        let err = h
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).norm() / b.norm())
            .fold(0.0, f64::max);
        assert!(err < previous / 5.0, "fs {fs}: {err} after {previous}");
        previous = err;
    }
    assert!(previous < 1e-2, "{previous}");
    // H₀ → 1 and its small-argument branch joins the closed form.
    let (a, b) = (
        zoh_fundamental(0.999e-6, 1.0),
        zoh_fundamental(1.001e-6, 1.0),
    );
    assert!((a - b).norm() < 1e-8, "{a} {b}");
}

/// At a finite rate (5 kHz, delay 1.25 samples, amplifier 2 kHz, sensor 6 kHz) the fundamental
/// response agrees with a time simulation of the loop: rotor, amplifier and sensor lags by RK4 at
/// T/16 with the force `cos ωt` evaluated at each stage, the current command held and switched τ
/// after each sample, the digital controller run as its difference equations; the component of
/// `x(t)` at ω by a DFT over whole periods of the fine grid (its aliases fall on ω only from
/// `ω ± 16 ω_s`, ~1e-8 of the fundamental here). Measured 1.8e-9 relative; tolerance 1e-7 (RK4's
/// error at the amplifier's ω_a h ≈ 0.16 rad, and the transient decayed by e^{−20} or more),
/// while the analog loop's response is 1e-2 or more away.
#[test]
fn sampled_disturbance_response_agrees_with_simulation() {
    let fs = 5000.0;
    let t = 1.0 / fs;
    let (fa, fsen, tau) = (2000.0, 6000.0, 1.25 * t);
    let chain = one_axis(
        AxisChain {
            delay_s: tau,
            amplifier_bandwidth_hz: Some(fa),
            sensor_bandwidth_hz: Some(fsen),
            ..AxisChain::default()
        },
        Some(fs),
        Tustin,
    );
    let period = 40; // samples: f = 125 Hz
    let f = fs / period as f64;
    let w = 2.0 * PI * f;
    let theory = response(chain.clone(), &[f])[0];

    let kd = Controller::Pid(pid())
        .state_space("x")
        .unwrap()
        .c2d_tustin(t, None)
        .unwrap();
    let n = kd.nstates();
    let mut z = vec![0.0; n];
    let (wa, ws) = (2.0 * PI * fa, 2.0 * PI * fsen);
    // State (x, v, amplifier current, sensor output).
    let deriv = |s: [f64; 4], i_cmd: f64, time: f64| {
        [
            s[1],
            (KS * s[0] + KI * s[2] + (w * time).cos()) / M,
            wa * (i_cmd - s[2]),
            ws * (s[0] - s[3]),
        ]
    };
    let add = |s: [f64; 4], k: [f64; 4], h: f64| std::array::from_fn(|i| s[i] + h * k[i]);
    let mut s = [0.0f64; 4];
    let sub = 16;
    let h = t / sub as f64;
    let samples = period * 400;
    let mut commands: Vec<f64> = Vec::with_capacity(samples);
    let mut acc = c64::new(0.0, 0.0);
    let mut count = 0usize;
    for k in 0..samples {
        let e = s[3];
        let u = (0..n).map(|j| kd.c()[(0, j)] * z[j]).sum::<f64>() + kd.d()[(0, 0)] * e;
        z = (0..n)
            .map(|i| (0..n).map(|j| kd.a()[(i, j)] * z[j]).sum::<f64>() + kd.b()[(i, 0)] * e)
            .collect();
        commands.push(-u);
        for m in 0..sub {
            let time = k as f64 * t + m as f64 * h;
            if k >= samples / 2 {
                acc += c64::from_polar(s[0], -w * time);
                count += 1;
            }
            // τ = 1.25 T: the command of sample k − 2 until kT + T/4, then that of k − 1.
            let lag = if m < sub / 4 { 2 } else { 1 };
            let i = if k >= lag { commands[k - lag] } else { 0.0 };
            let k1 = deriv(s, i, time);
            let k2 = deriv(add(s, k1, h / 2.0), i, time + h / 2.0);
            let k3 = deriv(add(s, k2, h / 2.0), i, time + h / 2.0);
            let k4 = deriv(add(s, k3, h), i, time + h);
            s = std::array::from_fn(|q| {
                s[q] + h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
            });
        }
    }
    let sim = acc * (2.0 / count as f64);
    assert!(
        (sim - theory).norm() / theory.norm() < 1e-7,
        "simulation {sim} vs theory {theory}"
    );
    // The sampling matters at this rate: the analog loop's response is far off.
    let mut analog = chain;
    analog.sample_rate_hz = None;
    let analog = response(analog, &[f])[0];
    assert!(
        (sim - analog).norm() / theory.norm() > 1e-2,
        "{sim} {analog}"
    );
}
