//! The radial controller kinds and the signal chain against closed forms (validation).

use ambrotor::control::{AxisChain, SignalChain};
use ambrotor::control::{Controller, LeadLag, LoopTransfer, Pid, TransferFunction};
use ambrotor::input::{ControllerLaw, Discretisation, PidSpec};
use ambrotor::standards::stability_margins;
use ambrotor::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// The 1-DOF AMB of the control tests: m = 5 kg, k_s = 2.5077e5 N/m, k_i = 83.591 N/A.
pub const M: f64 = 5.0;
pub const KS: f64 = 2.5077e5;
pub const KI: f64 = 83.591;

/// `m ẍ = k_s x + k_i i`, input current, output x: `P(s) = k_i/(m s² − k_s)`.
pub fn one_dof() -> StateSpace {
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => 1.0,
        (1, 0) => KS / M,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { KI / M } else { 0.0 });
    let c = Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
    StateSpace::new(a, b, c, Mat::zeros(1, 1), None).unwrap()
}

pub fn plant_tf(s: c64) -> c64 {
    c64::new(KI, 0.0) / (s * s * M - KS)
}

/// A PID that levitates it: k_p = 11501 A/m (k_i k_p = 3.8 k_s), k_i = 2e4 A/(m s),
/// k_d = 13.53 A s/m, ω_d/2π = 1500 Hz.
pub fn pid() -> Pid {
    Pid::new(11501.0, 2.0e4, 13.53, Some(1500.0)).unwrap()
}

pub fn jw(hz: f64) -> c64 {
    c64::new(0.0, 2.0 * PI * hz)
}

pub fn grid(from: f64, to: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| from * (to / from).powf(k as f64 / (n - 1) as f64))
        .collect()
}

fn rad(hz: &[f64]) -> Vec<f64> {
    hz.iter().map(|f| 2.0 * PI * f).collect()
}

/// One axis with the elements `axis`, sampled at `fs` by `rule` (None: the analog loop).
pub fn one_axis(axis: AxisChain, fs: Option<f64>, rule: Discretisation) -> SignalChain {
    SignalChain {
        sample_rate_hz: fs,
        discretisation: rule,
        axes: vec![axis],
    }
}

/// The analog loop of one ideal axis.
fn analog_ideal() -> SignalChain {
    SignalChain::analog_loop(vec![AxisChain::default()])
}

fn loop_of(controller: &Controller, chain: SignalChain) -> LoopTransfer {
    LoopTransfer::new(&one_dof(), &controller.state_space("x").unwrap(), &chain).unwrap()
}

/// "pid" on the 1-DOF AMB: every closed-loop pole is a root of the closed-form characteristic
/// polynomial of `(m s² − k_s) s (s + ω_d) + k_i [k_p s (s + ω_d) + k_I (s + ω_d) + k_d ω_d s²]`
/// (relative residual below 1e-12: a 4×4 eigenproblem), and the sensitivity equals
/// `1/(1 + P C)` with `C = k_p + k_I/s + k_d s/(1 + s/ω_d)` to 1e-12 from 1 Hz to 10 kHz.
#[test]
fn pid_on_one_dof_amb_poles_and_sensitivity() {
    let p = pid();
    let wd = 2.0 * PI * 1500.0;
    let (kp, kint, kd) = (p.kp, p.ki, p.kd);
    let coeffs = [
        M,
        M * wd,
        KI * kp + KI * kd * wd - KS,
        KI * kp * wd + KI * kint - KS * wd,
        KI * kint * wd,
    ];
    let ctl = Controller::Pid(p.clone());
    let closed = one_dof()
        .feedback_neg(&ctl.state_space("x").unwrap())
        .unwrap();
    let poles = closed.poles().unwrap();
    assert_eq!(poles.len(), 4);
    for l in &poles {
        let value = coeffs
            .iter()
            .fold(c64::new(0.0, 0.0), |acc, &a| acc * l + a);
        let scale: f64 = coeffs
            .iter()
            .enumerate()
            .map(|(k, a)| a.abs() * l.norm().powi(4 - k as i32))
            .sum();
        assert!(
            value.norm() / scale < 1e-12,
            "pole {l}: residual {}",
            value.norm() / scale
        );
        assert!(l.re < 0.0, "the PID levitates the rotor: {l}");
    }
    let hz = grid(1.0, 1e4, 200);
    let s = loop_of(&ctl, analog_ideal())
        .axis_sensitivity(0, &rad(&hz))
        .unwrap();
    for (f, s) in hz.iter().zip(&s) {
        let exact = c64::new(1.0, 0.0) / (plant_tf(jw(*f)) * p.transfer(jw(*f)) + 1.0);
        assert!(
            (s - exact).norm() / exact.norm() < 1e-12,
            "{f} Hz: {s} vs {exact}"
        );
    }
}

fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let at = |p: &[f64], k: usize| {
        if k + p.len() >= n {
            p[k + p.len() - n]
        } else {
            0.0
        }
    };
    (0..n).map(|k| at(a, k) + at(b, k)).collect()
}

/// Eq. 27 expanded by hand: `K [(α1T1 s + 1)(α2T2 s + 1) T_i s + (T1 s + 1)(T2 s + 1)] /
/// [T_i s (T1 s + 1)(T2 s + 1)]`.
fn lead_lag_coefficients(p: &PidSpec) -> (Vec<f64>, Vec<f64>) {
    let ti = p.integral_time.unwrap();
    let lead = mul(&[p.alpha1 * p.t1, 1.0], &[p.alpha2 * p.t2, 1.0]);
    let lag = mul(&[p.t1, 1.0], &[p.t2, 1.0]);
    (add(&mul(&lead, &[ti, 0.0]), &lag), mul(&lag, &[ti, 0.0]))
}

/// "transfer" given the lead-lag's coefficients equals "leadlag" to round-off (1e-12 relative,
/// 0.1 Hz to 10 kHz: both realisations are exact, 3 states).
#[test]
fn transfer_with_lead_lag_coefficients_equals_lead_lag() {
    let spec = PidSpec::default();
    let gain = 7000.0;
    let (num, den) = lead_lag_coefficients(&spec);
    let law = ControllerLaw::Transfer {
        numerator: num,
        denominator: den,
        gain,
    };
    let tf = Controller::new(&law, &spec, 0.0).unwrap();
    let ll = Controller::new(&ControllerLaw::LeadLag, &spec, gain).unwrap();
    let (a, b) = (tf.state_space("x").unwrap(), ll.state_space("x").unwrap());
    assert_eq!(a.nstates(), b.nstates());
    let hz = grid(0.1, 1e4, 101);
    let (fa, fb) = (
        a.freqresp(&rad(&hz)).unwrap(),
        b.freqresp(&rad(&hz)).unwrap(),
    );
    for (k, &f) in hz.iter().enumerate() {
        let (x, y) = (fa.data[k][(0, 0)], fb.data[k][(0, 0)]);
        assert!((x - y).norm() / y.norm() < 1e-12, "{f} Hz: {x} vs {y}");
        let exact = LeadLag::new(&spec, gain).transfer(jw(f));
        assert!((x - exact).norm() / exact.norm() < 1e-12);
    }
}

/// "statespace" equals "transfer" for the same controller: the controllable canonical form,
/// written out by hand, against the transfer kind's (scaled observable) realisation of
/// `C(s) = 3e3 (s² + 600 s + 4e5)/(s³ + 2e3 s² + 3e6 s + 1e8)`; 1e-12 relative (both exact).
#[test]
fn statespace_equals_transfer() {
    let (num, den) = ([3e3, 1.8e6, 1.2e9], [1.0, 2e3, 3e6, 1e8]);
    let tf = TransferFunction::new(&num, &den, 1.0).unwrap();
    let law = ControllerLaw::StateSpace {
        a: vec![
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![-1e8, -3e6, -2e3],
        ],
        b: vec![0.0, 0.0, 1.0],
        c: vec![1.2e9, 1.8e6, 3e3],
        d: 0.0,
    };
    let ss = Controller::new(&law, &PidSpec::default(), 0.0).unwrap();
    let tfc = Controller::Transfer(tf.clone());
    for f in grid(0.1, 1e5, 61) {
        let (x, y) = (ss.transfer(jw(f)).unwrap(), tfc.transfer(jw(f)).unwrap());
        let z = tfc.state_space("x").unwrap().evaluate(jw(f)).unwrap()[(0, 0)];
        assert!((x - y).norm() / y.norm() < 1e-12, "{f} Hz: {x} vs {y}");
        assert!(
            (z - y).norm() / y.norm() < 1e-12,
            "{f} Hz: realisation {z} vs {y}"
        );
    }
    assert!(
        TransferFunction::new(&[1.0, 0.0, 0.0], &[1.0, 1.0], 1.0).is_err(),
        "improper"
    );
    assert!(
        TransferFunction::new(&[1.0], &[0.0, 1.0], 1.0).is_err(),
        "zero leading a_0"
    );
}

/// A pure delay τ lowers the phase margin by exactly ω_c τ (in degrees, 1e-7) at an unchanged
/// crossover (1e-10 relative): |e^{−jωτ}| = 1. Refinement by bisection makes both exact to
/// round-off whatever the grid.
#[test]
fn delay_lowers_phase_margin_by_omega_c_tau() {
    let ctl = Controller::Pid(pid());
    let hz = grid(1.0, 1e4, 400);
    let margins = |chain: SignalChain| {
        let lt = loop_of(&ctl, chain);
        let l = lt.axis_loop(0, &rad(&hz)).unwrap();
        stability_margins(&hz, &l, |f| lt.axis_loop(0, &[2.0 * PI * f]).map(|v| v[0])).unwrap()
    };
    let ideal = margins(analog_ideal());
    let tau = 60e-6;
    let delayed = margins(one_axis(
        AxisChain {
            delay_s: tau,
            ..AxisChain::default()
        },
        None,
        Discretisation::Tustin,
    ));
    let (fc, pm) = (
        ideal.phase_margin_hz.unwrap(),
        ideal.phase_margin_deg.unwrap(),
    );
    let (fd, pmd) = (
        delayed.phase_margin_hz.unwrap(),
        delayed.phase_margin_deg.unwrap(),
    );
    assert!(pm > 20.0, "the PID loop has a real margin: {pm}°");
    assert!((fd / fc - 1.0).abs() < 1e-10, "crossover {fc} vs {fd} Hz");
    let drop = (2.0 * PI * fc * tau).to_degrees();
    assert!(
        (pm - pmd - drop).abs() < 1e-7,
        "PM {pm} → {pmd}, ω_c τ = {drop}°"
    );
    // The open-loop-unstable AMB has a lower gain margin (gain may fall) from the integrator
    // and negative stiffness: a negative GM.
    assert!(ideal.phase_crossovers.iter().any(|&(_, gm)| gm < 0.0));
}

/// A first-order amplifier ω_a/(s + ω_a) and sensor ω_s/(s + ω_s) change the sensitivity as
/// `1/(1 + P C ω_a/(s + ω_a) ω_s/(s + ω_s))` (1e-12 relative, 1 Hz to 10 kHz).
#[test]
fn amplifier_and_sensor_change_sensitivity_per_closed_form() {
    let p = pid();
    let (fa, fs) = (2500.0, 8000.0);
    let chain = one_axis(
        AxisChain {
            amplifier_bandwidth_hz: Some(fa),
            sensor_bandwidth_hz: Some(fs),
            ..AxisChain::default()
        },
        None,
        Discretisation::Tustin,
    );
    let hz = grid(1.0, 1e4, 150);
    let s = loop_of(&Controller::Pid(p.clone()), chain)
        .axis_sensitivity(0, &rad(&hz))
        .unwrap();
    let lag = |f: f64, fc: f64| c64::new(2.0 * PI * fc, 0.0) / (jw(f) + 2.0 * PI * fc);
    for (f, s) in hz.iter().zip(&s) {
        let l = plant_tf(jw(*f)) * p.transfer(jw(*f)) * lag(*f, fa) * lag(*f, fs);
        let exact = c64::new(1.0, 0.0) / (l + 1.0);
        assert!(
            (s - exact).norm() / exact.norm() < 1e-12,
            "{f} Hz: {s} vs {exact}"
        );
    }
}

/// The sampled-data loop converges to the continuous one as the sample rate grows: the largest
/// |S_d − S| over 1-500 Hz falls at least 5× per decade of rate (ZOH + Tustin: first order in T,
/// ideally 10×), and is below 1 % of |S| at 1 MHz.
#[test]
fn sampled_loop_converges_to_continuous() {
    let ctl = Controller::Pid(pid());
    let w = rad(&grid(1.0, 500.0, 120));
    let exact = loop_of(&ctl, analog_ideal())
        .axis_sensitivity(0, &w)
        .unwrap();
    let mut previous = f64::INFINITY;
    for fs in [1e4, 1e5, 1e6] {
        for rule in [Discretisation::Tustin, Discretisation::Zoh] {
            let lt = loop_of(&ctl, one_axis(AxisChain::default(), Some(fs), rule));
            assert!(lt.is_sampled());
            let s = lt.axis_sensitivity(0, &w).unwrap();
            let err = s
                .iter()
                .zip(&exact)
                .map(|(a, b)| (a - b).norm() / b.norm())
                .fold(0.0, f64::max);
            if rule == Discretisation::Tustin {
                assert!(err < previous / 5.0, "fs {fs}: {err} after {previous}");
                previous = err;
            }
            if fs == 1e6 {
                assert!(err < 1e-2, "{rule:?} at 1 MHz: {err}");
            }
        }
    }
}

/// At a finite rate (5 kHz, delay 1.25 samples) the sampled loop's `S(e^{jωT})` agrees with a
/// time simulation of the loop: the plant integrated by RK4 at T/8 with the current held and
/// switched τ after each sample, the digital controller run as its difference equation, a sine
/// added to the sensor signal; the steady-state ratio of the controller input to the sine by
/// DFT over whole periods. Tolerance 1e-6: RK4's error at ω h ≈ 0.2 rad is ~1e-8 per step and
/// the transient has decayed by e^{−20}.
#[test]
fn sampled_loop_agrees_with_zoh_simulation() {
    let fs = 5000.0;
    let t = 1.0 / fs;
    let tau = 1.25 * t;
    let p = pid();
    let chain = one_axis(
        AxisChain {
            delay_s: tau,
            ..AxisChain::default()
        },
        Some(fs),
        Discretisation::Tustin,
    );
    let ctl = Controller::Pid(p);
    let period = 50; // samples: f = 100 Hz
    let f = fs / period as f64;
    let s_theory = loop_of(&ctl, chain)
        .axis_sensitivity(0, &[2.0 * PI * f])
        .unwrap()[0];

    let kd = ctl.state_space("x").unwrap().c2d_tustin(t, None).unwrap();
    let n = kd.nstates();
    let mut z = vec![0.0; n];
    let (mut x, mut v) = (0.0f64, 0.0f64);
    let deriv = |x: f64, v: f64, i: f64| (v, (KS * x + KI * i) / M);
    let rk4 = |x: f64, v: f64, i: f64, h: f64| {
        let (k1x, k1v) = deriv(x, v, i);
        let (k2x, k2v) = deriv(x + h / 2.0 * k1x, v + h / 2.0 * k1v, i);
        let (k3x, k3v) = deriv(x + h / 2.0 * k2x, v + h / 2.0 * k2v, i);
        let (k4x, k4v) = deriv(x + h * k3x, v + h * k3v, i);
        (
            x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        )
    };
    let samples = period * 600;
    let mut commands: Vec<f64> = Vec::with_capacity(samples);
    let (mut re, mut im, mut dre, mut dim) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..samples {
        let d = (2.0 * PI * k as f64 / period as f64).sin();
        let e = x + d;
        let u = (0..n).map(|j| kd.c()[(0, j)] * z[j]).sum::<f64>() + kd.d()[(0, 0)] * e;
        let znew: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| kd.a()[(i, j)] * z[j]).sum::<f64>() + kd.b()[(i, 0)] * e)
            .collect();
        z = znew;
        commands.push(-u);
        if k >= samples / 2 {
            let ph = 2.0 * PI * k as f64 / period as f64;
            re += e * ph.cos();
            im -= e * ph.sin();
            dre += d * ph.cos();
            dim -= d * ph.sin();
        }
        // Over [kT, (k+1)T] in 8 substeps: the current is the command of sample k − 2 until
        // kT + 0.25 T (τ = 1.25 T), then that of sample k − 1.
        for sub in 0..8 {
            let lag = if sub < 2 { 2 } else { 1 };
            let i = if k >= lag { commands[k - lag] } else { 0.0 };
            (x, v) = rk4(x, v, i, t / 8.0);
        }
    }
    let s_sim = c64::new(re, im) / c64::new(dre, dim);
    assert!(
        (s_sim - s_theory).norm() / s_theory.norm() < 1e-6,
        "simulation {s_sim} vs unit circle {s_theory}"
    );
}

/// The ZOH discretisation with an input delay against the exact solution of
/// `ẋ = −x + u(t − τ)`, `y = x + 2 u(t − τ)` (feed-through delayed too) for held inputs:
/// `x(t + h) = e^{−h} x + (1 − e^{−h}) u` over each interval where the delayed input is constant.
/// τ = 0, 0.3 T, T and 2.7 T; 1e-13 (closed form against a 2-4 state recursion).
#[test]
fn zoh_with_delay_matches_exact_solution() {
    use ambrotor::control::zoh_with_delays;
    let one = |v: f64| Mat::from_fn(1, 1, |_, _| v);
    let sys = StateSpace::new(one(-1.0), one(1.0), one(1.0), one(2.0), None).unwrap();
    let t = 0.1;
    let u: Vec<f64> = (0..40).map(|k| ((k * 7919) % 13) as f64 - 6.0).collect();
    for tau in [0.0, 0.3 * t, t, 2.7 * t] {
        let d = zoh_with_delays(&sys, t, &[tau]).unwrap();
        let n = d.nstates();
        let mut z = vec![0.0; n];
        // The delayed input at time s: u[k] for s − τ in [kT, (k+1)T), 0 before.
        let held = |s: f64| {
            let q = ((s - tau) / t + 1e-9).floor();
            if q < 0.0 {
                0.0
            } else {
                u[q as usize]
            }
        };
        let mut x = 0.0;
        for (k, &uk) in u.iter().enumerate() {
            let y = (0..n).map(|j| d.c()[(0, j)] * z[j]).sum::<f64>() + d.d()[(0, 0)] * uk;
            let exact = x + 2.0 * held(k as f64 * t);
            assert!(
                (y - exact).abs() < 1e-13,
                "τ {tau} sample {k}: {y} vs {exact}"
            );
            z = (0..n)
                .map(|i| (0..n).map(|j| d.a()[(i, j)] * z[j]).sum::<f64>() + d.b()[(i, 0)] * uk)
                .collect();
            // Exact over [kT, (k+1)T], split where the delayed input switches.
            let frac = tau - (tau / t + 1e-9).floor() * t;
            let cuts = if frac > 1e-12 {
                vec![0.0, frac, t]
            } else {
                vec![0.0, t]
            };
            for w in cuts.windows(2) {
                let h = w[1] - w[0];
                let uin = held(k as f64 * t + w[0]);
                x = (-h).exp() * x + (1.0 - (-h).exp()) * uin;
            }
        }
    }
}

/// Eigenvalue analyses: with the delay by its Padé approximant of order 2 (`analog_plant` with
/// `pade = true`), every closed-loop pole λ with |λτ| < 0.2 is a root of the exact
/// characteristic equation `1 + P(λ) C(λ) e^{−λτ} = 0` to 1e-6 of |P C| (the approximant's error
/// is (λτ)⁵/720 ≈ 4e-7 there). With the discrete loop at 100 kHz (ZOH plant, Tustin
/// controller), the poles `ln z / T` of the sampled closed loop nearest the continuous ones
/// (no delay) match them to 1 % (the hold's T/2 lag shifts them by ~ωT).
#[test]
fn eigenvalue_paths_pade_and_discrete() {
    use ambrotor::control::{analog_plant, discrete_controller, sampled_plant};
    let p = pid();
    let ctl = Controller::Pid(p.clone());
    let k = ctl.state_space("x").unwrap();
    let tau = 60e-6;
    let chain = one_axis(
        AxisChain {
            delay_s: tau,
            pade_order: 2,
            ..AxisChain::default()
        },
        None,
        Discretisation::Tustin,
    );
    let g = analog_plant(&one_dof(), &chain, true).unwrap();
    let poles = k.feedback(&g, -1.0).unwrap().poles().unwrap();
    let mut checked = 0;
    for l in poles.iter().filter(|l| l.norm() * tau < 0.2) {
        let pc = plant_tf(*l) * p.transfer(*l);
        let r = (pc * (-*l * tau).exp() + 1.0).norm();
        assert!(
            r < 1e-6 * pc.norm(),
            "λ {l}: residual {r} of |PC| {}",
            pc.norm()
        );
        checked += 1;
    }
    assert!(checked >= 3, "{checked} poles checked");

    let t = 1e-5;
    let gd = sampled_plant(&one_dof(), &analog_ideal(), t).unwrap();
    let kd = discrete_controller(&k, t, Discretisation::Tustin).unwrap();
    let zpoles = kd.feedback(&gd, -1.0).unwrap().poles().unwrap();
    assert!(zpoles.iter().all(|z| z.norm() < 1.0), "sampled loop stable");
    let continuous = one_dof().feedback_neg(&k).unwrap().poles().unwrap();
    for s in continuous {
        let nearest = zpoles
            .iter()
            .map(|z| c64::new(z.norm().ln(), z.arg()) / t)
            .min_by(|a, b| (a - s).norm().total_cmp(&(b - s).norm()))
            .unwrap();
        assert!((nearest - s).norm() < 1e-2 * s.norm(), "{s} vs {nearest}");
    }
}

/// The overall gain a tuning scales: `scaled(f)` multiplies C(s) by f for every kind (1e-14).
#[test]
fn scaled_controllers_scale_their_transfer() {
    let spec = PidSpec::default();
    let laws = [
        ControllerLaw::LeadLag,
        ControllerLaw::Pid {
            kp: 5e3,
            ki: 1e3,
            kd: 4.0,
            derivative_filter_hz: Some(800.0),
        },
        ControllerLaw::Transfer {
            numerator: vec![1.0, 50.0],
            denominator: vec![1.0, 500.0],
            gain: 3e3,
        },
        ControllerLaw::StateSpace {
            a: vec![vec![-300.0]],
            b: vec![1.0],
            c: vec![2e5],
            d: 1e3,
        },
    ];
    for law in &laws {
        let c = Controller::new(law, &spec, 2500.0).unwrap();
        let c2 = c.scaled(1.7).unwrap();
        for f in [1.0, 37.0, 900.0] {
            let (a, b) = (c.transfer(jw(f)).unwrap(), c2.transfer(jw(f)).unwrap());
            let r = c2.state_space("x").unwrap().evaluate(jw(f)).unwrap()[(0, 0)];
            assert!((b - a * 1.7).norm() < 1e-14 * b.norm(), "{law:?} at {f} Hz");
            assert!(
                (r - b).norm() < 1e-12 * b.norm(),
                "{law:?} realised at {f} Hz"
            );
        }
    }
}
