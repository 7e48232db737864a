//! The generalized notch filter on a 1-DOF rigid rotor on one AMB axis (`m ẍ = k_s x + k_i i +
//! F cos Ωt`) under a sampled PID: the phase parameter from the library's loop blocks, the
//! filter run by the DSP's own code ([`DspNotch`]), the plant integrated here by RK4 between
//! samples (an independent model of the plant, not the library's block matrices).

use ambrotor::closedloop::rejection::{rejection_point_with, LoopBlocks};
use ambrotor::closedloop::sampled_loop::{DigitalLaw, SampledPlant};
use ambrotor::control::notch::{
    converges_for_small_gain, phase_parameter, predicted_shifts, PhaseParameter,
};
use ambrotor::control::Pid;
use ambrotor::input::{RejectionMode, UnbalanceRejection};
use ambrotor::sim::notch::DspNotch;
use ambrotor::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

const M: f64 = 2.5;
const KS: f64 = 2.0e5;
const KI: f64 = 50.0;
const FS: f64 = 10_000.0;
const SPEED_HZ: f64 = 100.0;
const FORCE_N: f64 = 10.0;

fn pid() -> StateSpace {
    Pid::new(8000.0, 4.0e4, 8.0, Some(1000.0))
        .unwrap()
        .state_space()
        .unwrap()
}

fn plant() -> StateSpace {
    StateSpace::new(
        Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => KS / M,
            _ => 0.0,
        }),
        Mat::from_fn(2, 1, |i, _| if i == 1 { KI / M } else { 0.0 }),
        Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
        Mat::zeros(1, 1),
        None,
    )
    .unwrap()
}

fn sampled_blocks() -> (LoopBlocks, StateSpace) {
    let ts = 1.0 / FS;
    let d = plant().c2d_zoh(ts).unwrap();
    let sp = SampledPlant {
        phi: d.a().to_owned(),
        gamma: d.b().to_owned(),
        c: d.c().to_owned(),
        plant_states: vec![0, 1],
    };
    let law = pid().c2d_zoh(ts).unwrap();
    let dl = DigitalLaw {
        phi_c: law.a().to_owned(),
        gamma_c: law.b().to_owned(),
        c_c: law.c().to_owned(),
        d_c: law.d().to_owned(),
        k: None,
        observer: None,
    };
    (LoopBlocks::sampled(&sp, &dl, ts), law)
}

fn spec(mode: RejectionMode) -> UnbalanceRejection {
    UnbalanceRejection {
        on_above_hz: 10.0,
        off_bands_hz: Vec::new(),
        fade_hz: 1.0,
        mode,
        gain: Some(30.0),
    }
}

/// Amplitude of the 1× component of samples `v` (sample k at time k / FS) over the last
/// `n` samples (whole revolutions).
fn one_x(v: &[f64], n: usize) -> f64 {
    let start = v.len() - n;
    let s: c64 = v[start..]
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            let t = (start + k) as f64 / FS;
            c64::new(0.0, -2.0 * PI * SPEED_HZ * t).exp() * x
        })
        .sum();
    2.0 * s.norm() / n as f64
}

/// Runs the sampled loop for `seconds`: returns the sampled displacement and current.
fn simulate(notch: Option<DspNotch>, law: &StateSpace, seconds: f64) -> (Vec<f64>, Vec<f64>) {
    let mut notch = notch;
    let ts = 1.0 / FS;
    let steps = (seconds * FS).round() as usize;
    let sub = 20;
    let h = ts / sub as f64;
    let nc = law.nstates();
    let (mut x, mut v) = (0.0, 0.0);
    let mut xc = vec![0.0; nc];
    let (mut ys, mut is) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    let om = 2.0 * PI * SPEED_HZ;
    for k in 0..steps {
        let y = x;
        let e = -y;
        let mut i = law.d()[(0, 0)] * e;
        for (j, xj) in xc.iter().enumerate() {
            i += law.c()[(0, j)] * xj;
        }
        let next: Vec<f64> = (0..nc)
            .map(|r| (0..nc).map(|j| law.a()[(r, j)] * xc[j]).sum::<f64>() + law.b()[(r, 0)] * e)
            .collect();
        xc = next;
        if let Some(n) = notch.as_mut() {
            i -= n.estimate(SPEED_HZ)[0];
            let r = match n.mode {
                RejectionMode::ForceFree => i,
                RejectionMode::DisplacementFree => y,
            };
            n.update(&[r], SPEED_HZ);
        }
        ys.push(y);
        is.push(i);
        // RK4 of the plant over the sample, current held.
        let f = |t: f64, x: f64, v: f64| (v, (KS * x + KI * i + FORCE_N * (om * t).cos()) / M);
        for s in 0..sub {
            let t = k as f64 * ts + s as f64 * h;
            let (a1, b1) = f(t, x, v);
            let (a2, b2) = f(t + h / 2.0, x + h / 2.0 * a1, v + h / 2.0 * b1);
            let (a3, b3) = f(t + h / 2.0, x + h / 2.0 * a2, v + h / 2.0 * b2);
            let (a4, b4) = f(t + h, x + h * a3, v + h * b3);
            x += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            v += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
    }
    (ys, is)
}

fn chosen(blocks: &LoopBlocks, mode: RejectionMode) -> PhaseParameter {
    let om = 2.0 * PI * SPEED_HZ;
    phase_parameter(&blocks.to_filter(mode, om).unwrap(), om, blocks.ts).unwrap()
}

fn filter(blocks: &LoopBlocks, mode: RejectionMode) -> DspNotch {
    let t = chosen(blocks, mode);
    DspNotch::from_table(
        &spec(mode),
        30.0,
        1.0 / FS,
        vec![SPEED_HZ - 1.0, SPEED_HZ + 1.0],
        &[t.clone(), t],
    )
    .unwrap()
}

/// Force-free: the steady 1× current falls below 1e-3 of the run without the filter (the
/// filter's internal model makes it zero to round-off in the linear loop; 1e-3 is the issue's
/// bound, and the 2 s run with ε = 30 1/s leaves e^{−60} of the initial transient).
#[test]
fn force_free_removes_the_synchronous_current() {
    let (blocks, law) = sampled_blocks();
    let n = (0.2 * FS) as usize;
    let (_, i0) = simulate(None, &law, 2.0);
    let (_, i1) = simulate(Some(filter(&blocks, RejectionMode::ForceFree)), &law, 2.0);
    let (a0, a1) = (one_x(&i0, n), one_x(&i1, n));
    eprintln!("force-free: 1× current {a1:e} A with, {a0:e} A without");
    assert!(
        a0 > 1e-3,
        "the unbalance needs a 1× current without the filter: {a0} A"
    );
    assert!(a1 < 1e-3 * a0, "1× current {a1} A with, {a0} A without");
}

/// Displacement-free: the steady 1× of the measured displacement falls below 1e-3 of the run
/// without the filter (zero in the linear loop, the bound as above).
#[test]
fn displacement_free_removes_the_synchronous_displacement() {
    let (blocks, law) = sampled_blocks();
    let n = (0.2 * FS) as usize;
    let (y0, _) = simulate(None, &law, 2.0);
    let (y1, _) = simulate(
        Some(filter(&blocks, RejectionMode::DisplacementFree)),
        &law,
        2.0,
    );
    let (a0, a1) = (one_x(&y0, n), one_x(&y1, n));
    eprintln!("displacement-free: 1× displacement {a1:e} m with, {a0:e} m without");
    assert!(a0 > 1e-7, "1× displacement without the filter {a0} m");
    assert!(
        a1 < 1e-3 * a0,
        "1× displacement {a1} m with, {a0} m without"
    );
}

/// The loop's stability over the phase parameter `T = e^{jφ} T₀` equals the paper's closed form
/// for small gain (stable iff `Re(ε ρ T H) < 0`, here iff `cos φ > 0`), on the sampled loop and
/// at ε = 2 1/s (40 times below the loop's own decay rate, so the first-order condition decides;
/// the phases within 5° of ±90°, where the O(ε) correction decides, are left out).
#[test]
fn stability_over_the_phase_parameter_is_the_closed_form_condition() {
    let (blocks, _) = sampled_blocks();
    let om = 2.0 * PI * SPEED_HZ;
    for mode in [RejectionMode::ForceFree, RejectionMode::DisplacementFree] {
        let t0 = chosen(&blocks, mode).complex();
        let h = blocks.to_filter(mode, om).unwrap();
        for step in 0..72 {
            let phi = -180.0 + 5.0 * step as f64;
            if (phi.abs() - 90.0).abs() < 5.0 {
                continue;
            }
            let rot = c64::new(0.0, phi.to_radians()).exp();
            let t = PhaseParameter::from_complex(&Mat::from_fn(1, 1, |_, _| rot * t0[(0, 0)]));
            let shifts = predicted_shifts(&t, &h, om, blocks.ts, 2.0).unwrap();
            let closed_form = converges_for_small_gain(&shifts);
            assert_eq!(
                closed_form,
                phi.to_radians().cos() > 0.0,
                "{mode:?} φ = {phi}°"
            );
            let p = rejection_point_with(&blocks, mode, SPEED_HZ, 2.0, 1.0, t).unwrap();
            assert!(p.stable_without);
            assert_eq!(p.stable, closed_form, "{mode:?} φ = {phi}°: {p:?}");
        }
    }
}

/// With the chosen phase parameter the filter's poles decay at ε = 2 1/s to 2 % (the
/// first-order theory's error is of order ε over the loop's own decay rate, about 80 1/s here).
#[test]
fn chosen_phase_parameter_converges_at_the_gain() {
    let (blocks, _) = sampled_blocks();
    for mode in [RejectionMode::ForceFree, RejectionMode::DisplacementFree] {
        let t = chosen(&blocks, mode);
        let p = rejection_point_with(&blocks, mode, SPEED_HZ, 2.0, 1.0, t).unwrap();
        assert!(p.stable && p.converges_for_small_gain);
        assert!(
            (p.convergence_rate_per_s - 2.0).abs() < 0.04,
            "{mode:?}: rate {} 1/s",
            p.convergence_rate_per_s
        );
    }
}
