//! The DSP's discrete LQ gain (`Designer::discrete_lq`): it tends to the continuous gain as the
//! sample time goes to 0, and it holds the sampled loop where the continuous gain run by the DSP
//! does not (the UFU rig at 10 kHz).

use ambrotor::closedloop::Designer;
use ambrotor::control::SignalChain;
use ambrotor::erom::Erom;
use ambrotor::fe::FeModel;
use ambrotor::input::{Discretisation, RotorSpec};

fn designer(spec: &RotorSpec) -> Designer<'_> {
    let erom = Erom::identify_checked(spec, &FeModel::new(spec)).unwrap();
    Designer::new(spec, &erom, &spec.controller.design).unwrap()
}

fn ideal_loop(fs: f64, rule: Discretisation) -> SignalChain {
    SignalChain::ideal(fs).with_discretisation(rule)
}

fn rel(a: &faer::Mat<f64>, b: &faer::Mat<f64>) -> f64 {
    (a - b).norm_l2() / b.norm_l2()
}

/// On the example at rest (LQ weight 1e-3), the discrete gain tends to the continuous one as
/// `T → 0`, first order in T (the cost `Σ (zᵀ Q z + vᵀ R v) T` and the hold): the relative
/// difference falls at least 5× per decade of rate from 10 kHz to 1 MHz, and is below 1 % at
/// 1 MHz (measured with ZOH: 69 %, 8.8 %, 0.90 % at 10 kHz, 100 kHz, 1 MHz); every DARE
/// residual below 1e-9 (measured ≤ 5.3e-16).
#[test]
fn discrete_lq_tends_to_the_continuous_gain() {
    let spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
    let d = designer(&spec);
    let aug = d.dsp_augmented(0.0).unwrap();
    let w = 1e-3;
    let k = d.dsp_gain(&aug, w).unwrap();
    let mut previous = f64::INFINITY;
    for fs in [1e4, 1e5, 1e6] {
        for rule in [Discretisation::Tustin, Discretisation::Zoh] {
            let lp = ideal_loop(fs, rule);
            let dare = d.discrete_lq(&aug, w, &lp).unwrap();
            assert!(dare.residual < 1e-9, "{fs} Hz {rule:?}: {}", dare.residual);
            assert!(dare.closed_loop.spectral_radius < 1.0);
            let e = rel(&dare.k, &k);
            if rule == Discretisation::Zoh {
                assert!(e < previous / 5.0, "{fs} Hz: {e:e} after {previous:e}");
                previous = e;
            }
            if fs == 1e6 {
                assert!(e < 1e-2, "{rule:?} at 1 MHz: {e:e}");
            }
        }
    }
}

/// The UFU rig's controllers give its continuous PID + LQ real poles near −5e4 and −2e5 1/s,
/// beyond a 10 kHz DSP's Nyquist frequency (3.1e4 rad/s). Run by the DSP at 10 kHz (law by ZOH,
/// full state measured), that gain is unstable (measured spectral radius 22.7 at rest and at
/// 316.5 Hz: the simulation ran away within a millisecond), while the discrete gain holds the
/// same sampled loop there (ρ = 0.9935 and 0.9938; < 1 by construction on this model).
#[test]
fn discrete_lq_holds_the_ufu_rig_at_10_khz() {
    let spec = ambrotor::input::load("examples/ufu_amb_rig.toml").unwrap();
    let d = designer(&spec);
    let lp = ideal_loop(1e4, Discretisation::Zoh);
    let w = 1e-3;
    for s in [0.0, 316.5] {
        let mut case = d.sampled_case(s, w, &lp).unwrap();
        let rho = d.sampled_radius(&case, None, &lp).unwrap();
        assert!(rho < 1.0, "{s} Hz: discrete LQ ρ = {rho}");
        case.k = d.dsp_gain(&case.augmented, w).unwrap();
        let rho_c = d.sampled_radius(&case, None, &lp).unwrap();
        assert!(rho_c > 1.0, "{s} Hz: continuous LQ ρ = {rho_c}");
    }
}
