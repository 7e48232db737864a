//! The digital loop: stability of the sampled loop, discretisation, the exported C.

use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::sim::stability::spectral_radii;
use ambrotor::sim::{ControllerKind, DigitalController, Discretisation, SignalChain, Simulation};

#[test]
#[ignore = "diagnostic"]
fn diagnose_sampled_loop() {
    let base = std::fs::read_to_string("examples/seed_rotor.toml").expect("example rotor");
    let tables = std::fs::read_to_string("tests/data/sim_tables.toml").expect("tables");
    let spec = parse_rotor(&format!("{base}\n{tables}"), "seed.toml").expect("valid");
    let model = FeModel::new(&spec);
    let sim = Simulation::new(&spec, &model, SignalChain::default()).expect("simulation");
    let speeds: Vec<f64> = (0..=38).map(|i| 10.0 * i as f64).collect();
    {
        use ambrotor::closedloop::{axes, Augmented};
        use ambrotor::erom::LinearErom;
        use ambrotor::linalg::balance::balanced_eigenvalues;
        use ambrotor::plant::{rotor_plant, PlantKind};
        let lin = LinearErom::new(&sim.design.erom);
        for s in [0.0, 100.0, 300.0] {
            let plant =
                rotor_plant(&lin, &spec, 2.0 * std::f64::consts::PI * s, PlantKind::Amb).unwrap();
            let ax = axes(&plant, &spec).unwrap();
            let aug = Augmented::new(&plant, &ax, &sim.design.filter, &sim.design.pids).unwrap();
            let ev = balanced_eigenvalues(aug.closed(None).as_ref()).unwrap();
            let mut v: Vec<_> = ev
                .iter()
                .filter(|z| z.re > -30.0)
                .map(|z| (z.re, z.im / 6.283185307))
                .collect();
            v.sort_by(|a, b| b.0.total_cmp(&a.0));
            println!("continuous PID at {s} Hz: {:?}", &v[..v.len().min(6)]);
            for fs in [10_000.0, 40_000.0] {
                let c = DigitalController::new(
                    &sim.design,
                    ControllerKind::Pid,
                    &SignalChain::ideal(fs),
                    Discretisation::Zoh,
                )
                .unwrap();
                let m = ambrotor::sim::stability::transition(&sim.design, &c, s).unwrap();
                let ev = balanced_eigenvalues(m.as_ref()).unwrap();
                let mut v: Vec<_> = ev
                    .iter()
                    .filter(|z| z.norm() > 0.9995)
                    .map(|z| (z.norm(), z.im.atan2(z.re) * fs / 6.283185307))
                    .collect();
                v.sort_by(|a, b| b.0.total_cmp(&a.0));
                println!("  discrete ZOH {fs}: {:?}", &v[..v.len().min(6)]);
            }
        }
    }
    {
        let c = DigitalController::new(
            &sim.design,
            ControllerKind::Lq,
            &SignalChain::ideal(10_000.0),
            Discretisation::Zoh,
        )
        .expect("c");
        let fine: Vec<f64> = (0..=80).map(|i| 5.0 * i as f64).collect();
        let r = spectral_radii(&sim.design, &c, &fine).expect("radii");
        for (s, v) in fine.iter().zip(&r) {
            print!("{s}:{v:.5} ");
        }
        println!();
        // The plant at the opposite spin with the gain of +speed.
        let mut flipped = sim.design.clone();
        let s0 = flipped.schedule[0].a_p.clone();
        for p in &mut flipped.schedule {
            p.a_p = &s0 * faer::Scale(2.0) - &p.a_p;
        }
        let r = spectral_radii(&flipped, &c, &fine).expect("radii");
        for (s, v) in fine.iter().zip(&r) {
            print!("{s}:{v:.5} ");
        }
        println!();
    }
    for fs in [10_000.0, 20_000.0, 40_000.0] {
        for disc in [Discretisation::Zoh, Discretisation::Tustin] {
            for kind in [ControllerKind::Pid, ControllerKind::Lq, ControllerKind::Lqg] {
                let c = DigitalController::new(&sim.design, kind, &SignalChain::ideal(fs), disc)
                    .expect("controller");
                let r = spectral_radii(&sim.design, &c, &speeds).expect("radii");
                let (i, m) = r
                    .iter()
                    .enumerate()
                    .fold((0, 0.0), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
                let first = r.iter().position(|&v| v >= 1.0).map(|i| speeds[i]);
                println!(
                    "{fs:>6} {disc:?} {kind:?}: max rho {m:.6} at {} Hz, first unstable {first:?}",
                    speeds[i]
                );
            }
        }
    }
}
