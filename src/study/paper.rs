//! The seed paper's numbers beside ours, for the bundled example rotor (`[rotor] name = "seed"`).
//!
//! The paper's values are its printed figures (docs/method.md §7: Fig. 2, 4, 6, Table 1, eq. 27);
//! ours are computed from the rotor file every time: total mass and centre of gravity
//! (`FeModel::mass_properties`), free-free elastic modes (`PlaneModes`), critical speeds (1×
//! crossings of the study's FE Campbell diagram, interpolated), the
//! lead-lag's α and T (the `[controller.pid]` table), the station positions, and the
//! closed-loop rigid modes at rest when the caller has them (from the control design).
//! Deviation = ours / paper − 1 (an absolute difference in mm for positions).

use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::modal::{Campbell, ModalError, PlaneModes, Whirl};
use std::f64::consts::PI;

/// One number of the paper and ours.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PaperRow {
    pub quantity: String,
    pub unit: String,
    pub paper: f64,
    pub ours: f64,
    /// `ours / paper − 1`, or for positions `ours − paper` in mm.
    pub deviation: f64,
    /// `"relative"` or `"mm"`.
    pub deviation_kind: &'static str,
    /// Where the paper states it.
    pub source: String,
}

/// Station positions of Table 1 / Fig. 3 as distance above B5, m (docs/method.md §7).
pub const PAPER_STATIONS: [(&str, f64); 9] = [
    ("B1", 0.3767),
    ("B2", 0.3349),
    ("B3", 0.23721),
    ("B4", 0.1116),
    ("B5", 0.0),
    ("B6", -0.02791),
    ("B7", -0.05581),
    ("B8", -0.09767),
    ("B9", -0.2233),
];
/// z of B5 above the bottom end in the paper's rotor, m.
pub const PAPER_B5_Z: f64 = 0.2233;

/// The paper's rotor: 0.6 m long (Fig. 3), 11.01 kg (the sum of Table 1), m.
const PAPER_LENGTH_M: f64 = 0.6;
const PAPER_MASS_KG: f64 = 11.01;

/// Is this the paper's rotor, for which the comparison applies? Judged on the machine, not its
/// name: the paper's length to 1 mm, its mass to 2 % (Table 1's masses are given to 0.01 kg per
/// body and the shaft's density is not), and two AMBs at B2 and B6 to 1 mm.
pub fn is_paper_rotor(spec: &RotorSpec) -> bool {
    let station = |n: &str| {
        PAPER_STATIONS
            .iter()
            .find(|(k, _)| *k == n)
            .map(|(_, z)| PAPER_B5_Z + z)
    };
    let near = |a: f64, b: Option<f64>| b.is_some_and(|b| (a - b).abs() <= 1e-3);
    let ambs_at_b2_b6 = spec.ambs.len() == 2
        && ["B2", "B6"]
            .iter()
            .all(|n| spec.ambs.iter().any(|a| near(a.z, station(n))));
    ambs_at_b2_b6
        && near(spec.length(), Some(PAPER_LENGTH_M))
        && (FeModel::new(spec).mass_properties().mass_kg / PAPER_MASS_KG - 1.0).abs() <= 0.02
}

fn rel(q: &str, unit: &str, paper: f64, ours: f64, source: &str) -> PaperRow {
    PaperRow {
        quantity: q.into(),
        unit: unit.into(),
        paper,
        ours,
        deviation: ours / paper - 1.0,
        deviation_kind: "relative",
        source: source.into(),
    }
}

/// The peaks Fig. 4 names (paper §4.1), Hz, and what they are.
pub const PAPER_FIG4_PEAKS: [(f64, &str); 4] = [
    (35.0, "parallel rigid mode"),
    (85.0, "conical rigid mode"),
    (160.0, "1st elastic mode"),
    (390.0, "2nd elastic mode"),
];

/// Every number the paper states, with ours; `campbell`: the FE Campbell diagram (its critical
/// speeds are read); `rigid_modes_hz`: the closed-loop rigid modes at rest from the control
/// design; `fig4_peaks_hz`: the response peaks at rest of the Fig. 4-5 model (the rotor on
/// springs with the loop's rigid frequencies, `closedloop::equivalent`), each paper peak read
/// as the nearest of ours (rows left out when `None`).
pub fn paper_comparison(
    spec: &RotorSpec,
    model: &FeModel,
    campbell: &Campbell,
    rigid_modes_hz: Option<&[f64]>,
    fig4_peaks_hz: Option<&[f64]>,
) -> Result<Vec<PaperRow>, ModalError> {
    let mut rows = Vec::new();
    let mp = model.mass_properties();
    rows.push(rel("total mass", "kg", 11.01, mp.mass_kg, "Table 1 (sum)"));
    let pm = PlaneModes::new(model)?;
    for (k, paper) in [160.0, 390.0].into_iter().enumerate() {
        if let Some(w) = pm.omega.get(pm.rigid + k) {
            rows.push(rel(
                &format!("free-free elastic mode {}", k + 1),
                "Hz",
                paper,
                w / (2.0 * PI),
                "Fig. 2, Fig. 4",
            ));
        }
    }
    rows.extend(rest_rows(rigid_modes_hz, fig4_peaks_hz));
    rows.extend(critical_rows(campbell));
    rows.extend(lead_lag_rows(spec));
    rows.extend(station_rows(spec, mp.cg_z_m));
    Ok(rows)
}

/// The closed-loop rigid modes at rest and the Fig. 4 response peaks against the paper's.
fn rest_rows(rigid_modes_hz: Option<&[f64]>, fig4_peaks_hz: Option<&[f64]>) -> Vec<PaperRow> {
    let mut rows = Vec::new();
    if let Some(r) = rigid_modes_hz {
        for (k, (paper, name)) in [(35.0, "parallel"), (85.0, "conical")].iter().enumerate() {
            if let Some(&ours) = r.get(k) {
                rows.push(rel(
                    &format!("closed-loop rigid mode ({name}) at rest"),
                    "Hz",
                    *paper,
                    ours,
                    "Fig. 4",
                ));
            }
        }
    }
    if let Some(peaks) = fig4_peaks_hz {
        for (paper, what) in PAPER_FIG4_PEAKS {
            let near = peaks
                .iter()
                .min_by(|a, b| (*a - paper).abs().total_cmp(&(*b - paper).abs()));
            if let Some(&ours) = near {
                rows.push(rel(
                    &format!("Fig. 4 response peak: {what}"),
                    "Hz",
                    paper,
                    ours,
                    "Fig. 4, §4.1",
                ));
            }
        }
    }
    rows
}

/// The elastic critical speeds of `campbell` nearest the paper's Fig. 6 ones, whirl by whirl.
fn critical_rows(campbell: &Campbell) -> Vec<PaperRow> {
    let mut rows = Vec::new();
    for (paper, whirl) in [
        (130.0, Whirl::Backward),
        (210.0, Whirl::Forward),
        (320.0, Whirl::Backward),
    ] {
        let near = campbell
            .critical_speeds
            .iter()
            .filter(|s| s.whirl == whirl && !s.rigid)
            .min_by(|a, b| {
                (a.speed_hz - paper)
                    .abs()
                    .total_cmp(&(b.speed_hz - paper).abs())
            });
        if let Some(s) = near {
            rows.push(rel(
                &format!("critical speed ({whirl}, branch {})", s.branch),
                "Hz",
                paper,
                s.speed_hz,
                "Fig. 6",
            ));
        }
    }
    rows
}

/// The lead-lag parameters of eq. 27 in the rotor file against the paper's.
fn lead_lag_rows(spec: &RotorSpec) -> Vec<PaperRow> {
    let pid = &spec.controller.pid;
    vec![
        rel("lead-lag α1", "", 5.77511299392671, pid.alpha1, "eq. 27"),
        rel("lead-lag α2", "", 3.22442479388603, pid.alpha2, "eq. 27"),
        rel("lead-lag T1", "s", 8e-3, pid.t1, "eq. 27"),
        rel("lead-lag T2", "s", 8e-3, pid.t2, "eq. 27"),
    ]
}

/// The centre of gravity (`cg_z_m`) and the named stations as positions above B5 (ours: the
/// rotor's B5 station, or the paper's z of B5) against Table 1's.
fn station_rows(spec: &RotorSpec, cg_z_m: f64) -> Vec<PaperRow> {
    let names = spec.erom.names.clone().unwrap_or_default();
    let stations = spec.erom.stations.clone().unwrap_or_default();
    let z_of = |n: &str| names.iter().position(|m| m == n).map(|i| stations[i]);
    let b5 = z_of("B5").unwrap_or(PAPER_B5_Z);
    let mm = |q: String, paper: f64, ours: f64, source: &str| PaperRow {
        quantity: q,
        unit: "m above B5".into(),
        paper,
        ours,
        deviation: 1000.0 * (ours - paper),
        deviation_kind: "mm",
        source: source.into(),
    };
    let mut rows = vec![mm(
        "centre of gravity".into(),
        PAPER_STATIONS[5].1,
        cg_z_m - b5,
        "Table 1 (on B6)",
    )];
    for (n, paper) in PAPER_STATIONS {
        if let Some(z) = z_of(n) {
            rows.push(mm(format!("station {n}"), paper, z - b5, "Table 1, Fig. 3"));
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The values are computed: a longer flywheel moves the mass, the CG, the elastic modes and
    /// the critical speeds; the lead-lag rows follow the file.
    #[test]
    fn values_follow_the_geometry() {
        let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
        let base = crate::input::parse_rotor(&text, "seed").unwrap();
        let changed = text.replacen("width = 0.", "width = 0.0", 1);
        assert_ne!(changed, text);
        let other = crate::input::parse_rotor(&changed, "seed").unwrap();
        let speeds: Vec<f64> = (0..=200).map(|i| 2.0 * i as f64).collect();
        let row = |spec: &RotorSpec, rigid: Option<&[f64]>| {
            let model = FeModel::new(spec);
            let opts = crate::modal::ModalOptions::default();
            let c = Campbell::compute(&model, &speeds, &opts, None).unwrap();
            paper_comparison(spec, &model, &c, rigid, None).unwrap()
        };
        let a = row(&base, Some(&[35.0, 85.0]));
        let b = row(&other, None);
        let get = |rows: &[PaperRow], q: &str| {
            rows.iter()
                .find(|r| r.quantity.starts_with(q))
                .map(|r| r.ours)
                .unwrap()
        };
        for q in [
            "total mass",
            "free-free elastic mode 1",
            "free-free elastic mode 2",
            "critical speed (backward",
            "centre of gravity",
        ] {
            assert!(
                (get(&a, q) / get(&b, q) - 1.0).abs() > 1e-3,
                "{q}: {} vs {}",
                get(&a, q),
                get(&b, q)
            );
        }
        assert_eq!(get(&a, "closed-loop rigid mode (parallel)"), 35.0);
        assert!(b.iter().all(|r| !r.quantity.starts_with("closed-loop")));
        assert!(is_paper_rotor(&base));
        let ufu = std::fs::read_to_string("examples/ufu_amb_rig.toml").unwrap();
        assert!(!is_paper_rotor(
            &crate::input::parse_rotor(&ufu, "ufu").unwrap()
        ));
        let renamed = text.replacen("name = \"seed\"", "name = \"my rotor\"", 1);
        assert!(is_paper_rotor(
            &crate::input::parse_rotor(&renamed, "r").unwrap()
        ));
        let mut moved = base.clone();
        moved.ambs[0].z += 2e-3;
        assert!(!is_paper_rotor(&moved), "an AMB 2 mm off B2");
        assert_eq!(
            a.iter()
                .filter(|r| r.quantity.starts_with("station"))
                .count(),
            9
        );
    }
}
