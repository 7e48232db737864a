//! Unit plausibility of a validated rotor: values outside the range of real machines, most often
//! a file written in millimetres or in GPa instead of SI units.
//!
//! These are warnings, not errors: a valid file may describe an unusual machine. Each warning
//! names the key (`material[0].youngs_modulus`) and the likely cause. Ranges (SI units):
//!
//! | quantity | plausible range | what lies outside |
//! |---|---|---|
//! | density | 500 .. 25 000 kg/m³ | g/cm³ (7.85) or t/mm³ |
//! | Young's modulus E | 1e8 .. 1e12 Pa | GPa (210) or MPa (2.1e5) |
//! | shear modulus G | 4e7 .. 5e11 Pa | idem |
//! | rotor length | 5 mm .. 50 m | millimetres (600 for 0.6 m) |
//! | shaft diameter | under half the rotor length and under 5 m | millimetres |
//! | total mass | under 500 t | millimetres in every length (×1e9 in volume) |
//! | backup bearing clearance | below every AMB's air gap | the rotor would touch the poles first |
//! | `[runup] end_hz` | up to 5 kHz (300 000 rpm) | rpm typed for Hz |
//! | DSP sample rate | at least the amplifier's and sensor's bandwidth | a loop sampled slower than its chain responds |

use super::spec::RotorSpec;

/// The warnings for `spec`, one sentence each, naming the key; empty when every value is
/// within the ranges of the module documentation.
pub fn plausibility_warnings(spec: &RotorSpec) -> Vec<String> {
    let mut w = Vec::new();
    let range = |key: String, v: f64, lo: f64, hi: f64, unit: &str, hint: &str| {
        if !(lo..=hi).contains(&v) {
            Some(format!(
                "{key} = {v:e} {unit} is outside the range of real machines ({lo:e} .. {hi:e} {unit}); {hint}"
            ))
        } else {
            None
        }
    };
    for (i, m) in spec.materials.iter().enumerate() {
        let k = |f: &str| format!("material[{i}].{f}");
        w.extend(range(
            k("density"),
            m.density,
            500.0,
            25_000.0,
            "kg/m³",
            "the file must be in SI units (steel: 7850)",
        ));
        w.extend(range(
            k("youngs_modulus"),
            m.youngs_modulus,
            1e8,
            1e12,
            "Pa",
            "the file must be in Pa, not GPa (steel: 2.1e11)",
        ));
        w.extend(range(
            k("shear_modulus"),
            m.shear_modulus,
            4e7,
            5e11,
            "Pa",
            "the file must be in Pa, not GPa (steel: 8.1e10)",
        ));
    }
    let length = spec.length();
    w.extend(range(
        "shaft (total length)".into(),
        length,
        5e-3,
        50.0,
        "m",
        "lengths must be in metres, not millimetres",
    ));
    for (i, s) in spec.sections.iter().enumerate() {
        let key = format!("shaft[{i}].outer_diameter");
        if s.outer_diameter > 0.5 * length || s.outer_diameter > 5.0 {
            w.push(format!(
                "{key} = {} m against a rotor {length} m long: diameters must be in metres, not millimetres",
                s.outer_diameter
            ));
        }
    }
    let mass = spec
        .sections
        .iter()
        .map(|s| section_mass(spec, s))
        .sum::<f64>()
        + spec.disks.iter().map(|d| d.mass).sum::<f64>();
    w.extend(range(
        "total mass (shaft and disks)".into(),
        mass,
        0.0,
        5e5,
        "kg",
        "check the units of lengths, diameters and densities",
    ));
    w.extend(machine_warnings(spec));
    w
}

/// The highest plausible run-up end speed, Hz (300 000 rpm: the fastest AMB machines).
const MAX_PLAUSIBLE_RUNUP_HZ: f64 = 5000.0;

/// The machine's own consistency: backup bearings inside the air gap, a run-up end speed in Hz,
/// a DSP that samples at least as fast as its chain responds (module doc).
fn machine_warnings(spec: &RotorSpec) -> Vec<String> {
    let mut w = Vec::new();
    let gap = spec
        .ambs
        .iter()
        .filter_map(|a| a.circuit.as_ref().map(|c| (c.air_gap, a.name.as_str())))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    for (i, b) in spec.sim.backup_bearings.iter().enumerate() {
        if let Some((g, amb)) = gap.filter(|(g, _)| b.clearance >= *g) {
            w.push(format!(
                "backup_bearing[{i}].clearance = {:e} m is not below AMB {amb}'s air gap {g:e} m: \
                 the rotor would touch the pole faces before the backup bearing (backup \
                 clearances are usually about half the air gap)",
                b.clearance
            ));
        }
    }
    if let Some(end) = spec
        .sim
        .runup
        .end_hz
        .filter(|&e| e > MAX_PLAUSIBLE_RUNUP_HZ)
    {
        w.push(format!(
            "runup.end_hz = {end} Hz is {:.0} rpm, beyond the fastest AMB machines \
             ({MAX_PLAUSIBLE_RUNUP_HZ} Hz): Hz, not rpm? ({end} rpm is {:.1} Hz)",
            end * 60.0,
            end / 60.0
        ));
    }
    let chain = &spec.controller.radial.chain;
    let fs = chain
        .sample_rate_hz
        .unwrap_or(super::limits::DEFAULT_SAMPLE_RATE_HZ);
    let lags = [
        ("amplifier_bandwidth_hz", chain.amplifier_bandwidth_hz),
        ("sensor_bandwidth_hz", chain.sensor_bandwidth_hz),
    ];
    for (key, bw) in lags {
        if let Some(bw) = bw.filter(|&bw| fs < bw) {
            w.push(format!(
                "controller.chain.sample_rate_hz = {fs} Hz is below the chain's \
                 {key} = {bw} Hz: the DSP samples slower than the chain it drives responds \
                 (AMB DSPs usually sample at several times the amplifier's bandwidth)"
            ));
        }
    }
    w
}

/// `ρ π (d_o² − d_i²) L / 4` of one shaft section.
fn section_mass(spec: &RotorSpec, s: &super::spec::ShaftSection) -> f64 {
    let rho = spec.materials.get(s.material).map_or(0.0, |m| m.density);
    rho * std::f64::consts::PI * (s.outer_diameter.powi(2) - s.inner_diameter.powi(2)) * s.length
        / 4.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::parse_rotor;

    const STEEL: &str = "[rotor]\nname = \"t\"\n[[material]]\nname = \"steel\"\ndensity = 7850.0\nyoungs_modulus = 2.1e11\npoisson_ratio = 0.3\n";

    fn shaft(len: f64, d: f64) -> String {
        format!(
            "[[shaft]]\nlength = {len}\nouter_diameter = {d}\nmaterial = \"steel\"\nelements = 4\n"
        )
    }

    /// An SI file gives no warning; the same file in millimetres warns on the length, the
    /// diameter and the mass; E in GPa warns on E and G, naming the keys.
    #[test]
    fn warns_on_millimetres_and_gpa() {
        let si = parse_rotor(&(STEEL.to_string() + &shaft(0.6, 0.03)), "si.toml").unwrap();
        assert!(
            plausibility_warnings(&si).is_empty(),
            "{:?}",
            plausibility_warnings(&si)
        );
        let mm = parse_rotor(&(STEEL.to_string() + &shaft(600.0, 30.0)), "mm.toml").unwrap();
        let w = plausibility_warnings(&mm).join("\n");
        assert!(w.contains("shaft (total length)"), "{w}");
        assert!(w.contains("shaft[0].outer_diameter"), "{w}");
        assert!(w.contains("total mass"), "{w}");
        let gpa = STEEL.replace("2.1e11", "210.0") + &shaft(0.6, 0.03);
        let w = plausibility_warnings(&parse_rotor(&gpa, "gpa.toml").unwrap()).join("\n");
        assert!(
            w.contains("material[0].youngs_modulus") && w.contains("material[0].shear_modulus"),
            "{w}"
        );
        assert!(!w.contains("density"), "{w}");
    }

    /// The examples give no machine warning; a backup bearing wider than the air gap, rpm in
    /// `[runup]` and a DSP slower than its amplifier each warn, naming the key.
    #[test]
    fn warns_on_the_machine_s_own_inconsistencies() {
        let seed = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
        let ok = parse_rotor(&seed, "seed.toml").unwrap();
        assert!(
            machine_warnings(&ok).is_empty(),
            "{:?}",
            machine_warnings(&ok)
        );
        let gap = ok.ambs[0].circuit.as_ref().unwrap().air_gap;
        let mut bad = ok.clone();
        bad.sim.backup_bearings[0].clearance = 1.6 * gap;
        bad.sim.runup.end_hz = Some(13200.0);
        bad.controller.radial.chain.sample_rate_hz = Some(1000.0);
        let w = machine_warnings(&bad).join("\n");
        assert!(w.contains("backup_bearing[0].clearance"), "{w}");
        assert!(
            w.contains("runup.end_hz = 13200 Hz") && w.contains("220.0 Hz"),
            "{w}"
        );
        assert!(w.contains("amplifier_bandwidth_hz = 5000 Hz"), "{w}");
    }
}
