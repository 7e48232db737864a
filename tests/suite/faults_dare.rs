//! The DSP's discrete LQ (the doubling/Riccati solver, `linalg::dare`) on a new user's kind of
//! rotor: the horizontal overhung compressor of `examples/compressor.toml` (PID with amplifier,
//! sensor and delay in its chain), with 1, 2 and 3 EROM modes, at rest and at the top of the
//! operating range, over four decades of LQ weight and at three DSP rates. Every solve must
//! succeed with a Riccati residual `‖FᵀXF − X − FᵀXG K + Q‖/‖X‖` below 1e-9 (the solver refines
//! to 1e-11 where it can; 1e-9 is the tolerance of the other discrete-LQ tests), a Schur-stable
//! `F − G K` and a symmetric positive semi-definite `X` (eigenvalues ≥ −1e-10 of the largest).

use ambrotor::closedloop::Designer;
use ambrotor::erom::Erom;
use ambrotor::fe::FeModel;

#[test]
fn discrete_lq_solves_on_the_compressor_with_1_2_and_3_modes() {
    let text = std::fs::read_to_string("examples/compressor.toml").unwrap();
    assert!(text.contains("modes = 2"));
    let mut worst: f64 = 0.0;
    for modes in [1, 2, 3] {
        let case = text.replacen("modes = 2", &format!("modes = {modes}"), 1);
        let spec = ambrotor::input::parse_rotor(&case, "compressor.toml").unwrap();
        let erom = Erom::identify_checked(&spec, &FeModel::new(&spec)).unwrap();
        let d = Designer::new(&spec, &erom, &spec.controller.design).unwrap();
        assert!(d.chain.is_sampled());
        for rate_hz in [5e3, 1e4, 2e4] {
            let lp = d.chain.clone().with_sample_rate(rate_hz);
            for speed_hz in [0.0, spec.operating.as_ref().unwrap().max_speed_hz] {
                let aug = d.dsp_augmented(speed_hz).unwrap();
                for w in [1e-4, 1e-3, 1e-2, 1e-1] {
                    let at = format!("{modes} modes, {rate_hz} Hz, {speed_hz} Hz spin, w {w}");
                    let s = d
                        .discrete_lq(&aug, w, &lp)
                        .unwrap_or_else(|e| panic!("{at}: {e}"));
                    assert!(s.residual <= 1e-9, "{at}: residual {:e}", s.residual);
                    let rho = s.closed_loop.spectral_radius;
                    assert!(rho < 1.0, "{at}: ρ {rho}");
                    let asym = (&s.x - s.x.transpose()).norm_l2() / s.x.norm_l2();
                    assert!(asym <= 1e-12, "{at}: asymmetry {asym:e}");
                    let ev = s.x.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
                    let max = ev.iter().copied().fold(0.0, f64::max);
                    assert!(ev.iter().all(|e| *e >= -1e-10 * max), "{at}: {ev:?}");
                    worst = worst.max(s.residual);
                }
            }
        }
    }
    eprintln!("largest DARE residual: {worst:e}");
}
