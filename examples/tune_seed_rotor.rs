//! Design of `examples/seed_rotor.toml`: the seed paper's rotor (method.md §7), whose geometry the
//! paper does not give, designed to match its figures (11 kg, CG at B6, free-free elastic modes
//! 160 / 390 Hz, 1× crossings 130 / 210 / 320 Hz).
//!
//! ```text
//! cargo run --release --example tune_seed_rotor            # check the bundled file
//! cargo run --release --example tune_seed_rotor -- tune    # Nelder–Mead on the free parameters
//! ```
//!
//! Free parameters: shaft diameter below and above z = ZS, flywheel outer diameter, width and
//! centre z, motor rotor centre z. Fixed: AMB laminations at B2 and B6, the motor rotor size.
//! `-- start` reports the starting point; `-- tune` prints the optimum (unrounded) and its report;
//! the bundled file holds it rounded. Any other argument is a rotor file to check.

use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::modal::{Campbell, ModalOptions, PlaneModes, ReducedRotor, Whirl};
use std::f64::consts::PI;

const ZS: f64 = 0.15; // step between the lower (flywheel) and upper shaft diameters
const NAMES: [&str; 6] = ["d_low", "d_up", "fw_od", "fw_width", "fw_z", "motor_z"];
const LO: [f64; 6] = [0.015, 0.015, 0.08, 0.01, 0.02, 0.26];
const HI: [f64; 6] = [0.045, 0.040, 0.20, 0.08, 0.14, 0.50];

fn rotor_toml(p: &[f64; 6]) -> String {
    let [d_low, d_up, fw_od, fw_w, fw_z, mot_z] = *p;
    let disk = |name: &str, z: f64, w: f64, od: f64, id: f64| {
        format!("[[disk]]\nname = \"{name}\"\nz = {z}\nwidth = {w}\nouter_diameter = {od}\ninner_diameter = {id}\nmaterial = \"steel\"\n")
    };
    let id_at = |z: f64| if z < ZS { d_low } else { d_up };
    let mut t = String::from(
        "[rotor]\nname = \"seed\"\n[[material]]\nname = \"steel\"\ndensity = 7850.0\nyoungs_modulus = 2.1e11\npoisson_ratio = 0.3\n",
    );
    t += &format!(
        "[[shaft]]\nlength = {ZS}\nouter_diameter = {d_low}\nmaterial = \"steel\"\nelements = 10\n"
    );
    t += &format!(
        "[[shaft]]\nlength = {}\nouter_diameter = {d_up}\nmaterial = \"steel\"\nelements = 30\n",
        0.6 - ZS
    );
    t += &disk("flywheel", fw_z, fw_w, fw_od, id_at(fw_z));
    t += &disk("B6 laminations", 0.19539, 0.03, 0.065, d_up);
    t += &disk("motor rotor", mot_z, 0.06, 0.06, d_up);
    t += &disk("B2 laminations", 0.5582, 0.03, 0.065, d_up);
    t
}

struct Figures {
    mass: f64,
    cg: f64,
    f1: f64,
    f2: f64,
    /// Frequencies of 1B at 130 Hz, 1F at 210 Hz, 2B at 320 Hz (equal to the speed at the crossing).
    at: [f64; 3],
}

fn figures(toml: &str) -> anyhow::Result<Figures> {
    let spec = parse_rotor(toml, "tune")?;
    let model = FeModel::new(&spec);
    let mp = model.mass_properties();
    let pm = PlaneModes::new(&model)?;
    let hz = |w: f64| w / (2.0 * PI);
    let red = ReducedRotor::new(&model, Some(24))?;
    let elastic = |speed: f64, whirl: Whirl, k: usize| -> anyhow::Result<f64> {
        let sm = red.solve(2.0 * PI * speed)?;
        // Elastic modes by frequency: the forward conical rigid-body whirl (Jp/Jd x spin, under
        // 40 Hz here) is not always flagged `rigid` by the solver, so it is skipped by frequency.
        let f: Vec<f64> = sm
            .modes
            .iter()
            .filter(|m| m.frequency_hz > 60.0 && m.whirl == whirl)
            .map(|m| m.frequency_hz)
            .collect();
        f.get(k)
            .copied()
            .ok_or_else(|| anyhow::anyhow!("no elastic mode {k}"))
    };
    Ok(Figures {
        mass: mp.mass,
        cg: mp.cg_z,
        f1: hz(pm.omega[pm.rigid]),
        f2: hz(pm.omega[pm.rigid + 1]),
        at: [
            elastic(130.0, Whirl::Backward, 0)?,
            elastic(210.0, Whirl::Forward, 0)?,
            elastic(320.0, Whirl::Backward, 1)?,
        ],
    })
}

/// Sum of squared errors, each relative to its tolerance (crossings: to a third of ±15 %).
fn cost(p: &[f64; 6]) -> f64 {
    let out = p
        .iter()
        .zip(LO.iter().zip(HI))
        .map(|(v, (l, h))| ((l - v).max(0.0) + (v - h).max(0.0)) / (h - l))
        .sum::<f64>();
    let Ok(f) = figures(&rotor_toml(p)) else {
        return 1e9;
    };
    let e = [
        (f.mass / 11.0 - 1.0) / 0.02,
        (f.cg - 0.1954) / 0.003,
        (f.f1 / 160.0 - 1.0) / 0.005,
        (f.f2 / 390.0 - 1.0) / 0.005,
        (f.at[0] / 130.0 - 1.0) / 0.05,
        (f.at[1] / 210.0 - 1.0) / 0.05,
        (f.at[2] / 320.0 - 1.0) / 0.05,
    ];
    e.iter().map(|x| x * x).sum::<f64>() + 1e6 * out * out
}

fn nelder_mead(x0: [f64; 6], iters: usize) -> [f64; 6] {
    let n = 6;
    let mut s: Vec<([f64; 6], f64)> = vec![(x0, cost(&x0))];
    for i in 0..n {
        let mut x = x0;
        x[i] += 0.08 * (HI[i] - LO[i]);
        s.push((x, cost(&x)));
    }
    let comb = |a: &[f64; 6], b: &[f64; 6], t: f64| -> [f64; 6] {
        std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
    };
    for it in 0..iters {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        if it % 20 == 0 {
            eprintln!("{it:4} cost {:.4e}", s[0].1);
        }
        let c: [f64; 6] =
            std::array::from_fn(|i| s[..n].iter().map(|v| v.0[i]).sum::<f64>() / n as f64);
        let w = s[n].0;
        let r = comb(&c, &w, -1.0);
        let fr = cost(&r);
        if fr < s[0].1 {
            let e = comb(&c, &w, -2.0);
            let fe = cost(&e);
            s[n] = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < s[n - 1].1 {
            s[n] = (r, fr);
        } else {
            let k = comb(&c, &w, 0.5);
            let fk = cost(&k);
            if fk < s[n].1 {
                s[n] = (k, fk);
            } else {
                let best = s[0].0;
                for v in s.iter_mut().skip(1) {
                    v.0 = comb(&best, &v.0, 0.5);
                    v.1 = cost(&v.0);
                }
            }
        }
    }
    s.sort_by(|a, b| a.1.total_cmp(&b.1));
    s[0].0
}

fn report(toml: &str) -> anyhow::Result<()> {
    let spec = parse_rotor(toml, "seed_rotor.toml")?;
    let model = FeModel::new(&spec);
    let mp = model.mass_properties();
    let pm = PlaneModes::new(&model)?;
    let hz = |w: f64| w / (2.0 * PI);
    println!(
        "elements {}, length {:.4} m",
        model.elements.len(),
        spec.length()
    );
    println!(
        "mass {:.3} kg, cg {:.4} m, Jd(cg) {:.4} kg m², Jp {:.4} kg m²",
        mp.mass, mp.cg_z, mp.diametral_inertia, mp.polar_inertia
    );
    let el: Vec<f64> = pm.omega[pm.rigid..]
        .iter()
        .take(3)
        .map(|&w| hz(w))
        .collect();
    println!("free-free elastic modes {:.2?} Hz", el);
    // Mesh convergence: the same rotor with every section's elements doubled.
    let mut fine = spec.clone();
    fine.sections.iter_mut().for_each(|s| s.elements *= 2);
    let fm = FeModel::new(&fine);
    let pf = PlaneModes::new(&fm)?;
    for k in 0..2 {
        let (a, b) = (hz(pm.omega[pm.rigid + k]), hz(pf.omega[pf.rigid + k]));
        println!(
            "  mode {}: {} elements {:.3} Hz, {} elements {:.3} Hz, change {:.4} %",
            k + 1,
            model.elements.len(),
            a,
            fm.elements.len(),
            b,
            100.0 * (b / a - 1.0)
        );
    }
    let speeds: Vec<f64> = (0..=400).map(|k| k as f64).collect();
    let c = Campbell::compute(
        &model,
        &speeds,
        &ModalOptions {
            count: 6,
            basis: None,
        },
        None,
    )?;
    for b in &c.branches {
        let at = |s: usize| b.frequency_hz[s];
        println!("branch {:3} {:8} rigid {:5}: {:7.2} Hz at 0, {:7.2} at 100, {:7.2} at 200, {:7.2} at 400", b.label, b.whirl.to_string(), b.rigid, at(0), at(100), at(200), at(400));
    }
    for cs in &c.critical_speeds {
        println!(
            "critical speed {:7.2} Hz: branch {} ({}, rigid {})",
            cs.speed_hz, cs.branch, cs.whirl, cs.rigid
        );
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let start = [0.025, 0.025, 0.16, 0.04, 0.09, 0.37];
    if std::env::args().nth(1).as_deref() == Some("start") {
        return report(&rotor_toml(&start));
    }
    if std::env::args().nth(1).as_deref() == Some("tune") {
        let mut x = start;
        for round in 0..3 {
            x = nelder_mead(x, 300);
            eprintln!("round {round}: cost {:.4e}", cost(&x));
        }
        for (n, v) in NAMES.iter().zip(x) {
            println!("{n} = {v:.5}");
        }
        let f = figures(&rotor_toml(&x))?;
        println!(
            "mass {:.3} cg {:.4} f1 {:.2} f2 {:.2} 1B(130) {:.1} 1F(210) {:.1} 2B(320) {:.1}",
            f.mass, f.cg, f.f1, f.f2, f.at[0], f.at[1], f.at[2]
        );
        report(&rotor_toml(&x))
    } else {
        let path = std::env::args()
            .nth(1)
            .unwrap_or("examples/seed_rotor.toml".into());
        report(&std::fs::read_to_string(path)?)
    }
}
