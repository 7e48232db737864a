//! The tables of the time simulation: `[[backup_bearing]]`, `[[unbalance]]` and `[runup]`
//! (keys in `docs/rotor-file.md`, section "Time simulation").
//!
//! An unbalance is given as an `amount` `U` (kg m) or as an ISO 21940-11 balance quality `grade`
//! `G` (mm/s): the permissible residual unbalance of the whole rotor is
//! `U_per = M G / Ω_max` (`M` the rotor mass, `Ω_max` the maximum service speed in rad/s,
//! `G` in m/s), shared equally by the planes given by grade (ISO 21940-11 §7, the simple
//! allocation for planes near the bearings). `Ω_max` is `max_speed_hz`, or `[runup] end_hz`.

use super::error::RotorFileError;
use super::raw::{RawFile, S};
use super::validate::Checker;
use serde::{Deserialize, Serialize};

type R<T> = Result<T, RotorFileError>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBackupBearing {
    pub name: Option<String>,
    pub z: S<f64>,
    pub clearance: S<f64>,
    pub stiffness: S<f64>,
    pub damping: Option<S<f64>>,
    pub friction: Option<S<f64>>,
    pub journal_radius: Option<S<f64>>,
    pub race_inertia: Option<S<f64>>,
    pub load_rating: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUnbalance {
    pub z: S<f64>,
    pub amount: Option<S<f64>>,
    pub grade: Option<S<f64>>,
    pub max_speed_hz: Option<S<f64>>,
    pub angle_deg: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRunup {
    pub start_hz: Option<S<f64>>,
    pub end_hz: Option<S<f64>>,
    pub rate_hz_per_s: Option<S<f64>>,
}

/// A backup (touchdown) bearing: a rigid ring of radial `clearance` around the rotor at `z`,
/// penalty contact `stiffness` (N/m) and `damping` (N s/m), Coulomb `friction` coefficient,
/// and the radial force the bearing is rated for.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackupBearing {
    pub name: String,
    pub z: f64,
    pub clearance: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub friction: f64,
    /// Radius of the rotor's surface in contact (m): the shaft's at `z` unless given.
    pub journal_radius: f64,
    /// Polar moment of inertia of the ring the rotor touches (kg m²): a ball bearing's inner
    /// race, free to spin up under the friction; `None`: a ring that does not turn (a bushing).
    pub race_inertia: Option<f64>,
    /// The radial load the bearing takes without damage (N): for a rolling bearing its static
    /// load rating `C0` (ISO 76: the load at which the permanent deformation of ball and race
    /// reaches 1e-4 of the ball diameter), the bound a touchdown's peak contact force is judged
    /// against. `None`: not given, so a touchdown's force cannot be judged.
    pub load_rating: Option<f64>,
}

/// How an unbalance was given.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum UnbalanceAmount {
    /// kg m
    Amount(f64),
    /// ISO 21940-11 grade G (mm/s) with the maximum speed (Hz).
    Grade { grade: f64, max_speed_hz: f64 },
}

/// A point unbalance at `z`: `amount` kg m at `angle_deg` from the rotor's x axis at θ = 0.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unbalance {
    pub z: f64,
    pub given: UnbalanceAmount,
    /// kg m; from a grade, 0 until [`SimSpec::resolve_unbalance`] gives this plane's share of
    /// `M G / Ω_max` (the rotor mass is known only after meshing).
    pub amount: f64,
    pub angle_deg: f64,
}

/// `[runup]`: a speed ramp (Hz, Hz/s). `end_hz = None`: 1.15 × the highest critical speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunupSpec {
    pub start_hz: f64,
    pub end_hz: Option<f64>,
    pub rate_hz_per_s: f64,
}

impl Default for RunupSpec {
    fn default() -> Self {
        Self {
            start_hz: 0.0,
            end_hz: None,
            rate_hz_per_s: 40.0,
        }
    }
}

/// The time-simulation tables of a rotor file.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SimSpec {
    pub backup_bearings: Vec<BackupBearing>,
    pub unbalances: Vec<Unbalance>,
    pub runup: RunupSpec,
}

/// The radius of the shaft section at `z` (the first one that holds it).
fn shaft_radius(raw: &RawFile, z: f64) -> f64 {
    let mut start = 0.0;
    for s in &raw.shaft {
        let s = s.get_ref();
        let end = start + *s.length.get_ref();
        if z <= end + 1e-12 {
            return 0.5 * *s.outer_diameter.get_ref();
        }
        start = end;
    }
    raw.shaft
        .last()
        .map_or(0.0, |s| 0.5 * *s.get_ref().outer_diameter.get_ref())
}

/// Validates the simulation tables; `length` is the rotor's length (m).
pub(super) fn simulation(c: &Checker, raw: &RawFile, length: f64) -> R<SimSpec> {
    let runup = runup(c, raw)?;
    let backup_bearings = (raw.backup_bearing.iter().enumerate())
        .map(|(i, b)| backup_bearing(c, raw, i, b.get_ref(), length))
        .collect::<R<Vec<_>>>()?;
    let unbalances = (raw.unbalance.iter().enumerate())
        .map(|(i, u)| unbalance(c, i, u, &runup, length))
        .collect::<R<Vec<_>>>()?;
    Ok(SimSpec {
        backup_bearings,
        unbalances,
        runup,
    })
}

/// The `[runup]` table (its defaults where absent).
fn runup(c: &Checker, raw: &RawFile) -> R<RunupSpec> {
    let mut runup = RunupSpec::default();
    if let Some(r) = &raw.runup {
        let r = r.get_ref();
        if let Some(v) = &r.start_hz {
            runup.start_hz = c.non_negative(v, "runup.start_hz")?;
        }
        if let Some(v) = &r.end_hz {
            let e = c.positive(v, "runup.end_hz")?;
            if e <= runup.start_hz {
                return Err(c.err(v.span(), "runup.end_hz", "must be above start_hz"));
            }
            runup.end_hz = Some(e);
        }
        if let Some(v) = &r.rate_hz_per_s {
            runup.rate_hz_per_s = c.positive(v, "runup.rate_hz_per_s")?;
        }
    }
    Ok(runup)
}

/// The `i`-th `[[backup_bearing]]` table.
fn backup_bearing(
    c: &Checker,
    raw: &RawFile,
    i: usize,
    b: &RawBackupBearing,
    length: f64,
) -> R<BackupBearing> {
    let k = |f: &str| format!("backup_bearing[{i}].{f}");
    let z = c.station(&b.z, &k("z"), length)?;
    let opt =
        |v: &Option<S<f64>>, f: &str| v.as_ref().map_or(Ok(0.0), |v| c.non_negative(v, &k(f)));
    Ok(BackupBearing {
        name: b.name.clone().unwrap_or_else(|| format!("backup{}", i + 1)),
        z,
        clearance: c.positive(&b.clearance, &k("clearance"))?,
        stiffness: c.positive(&b.stiffness, &k("stiffness"))?,
        damping: opt(&b.damping, "damping")?,
        friction: opt(&b.friction, "friction")?,
        journal_radius: match &b.journal_radius {
            Some(v) => c.positive(v, &k("journal_radius"))?,
            None => shaft_radius(raw, z),
        },
        race_inertia: b
            .race_inertia
            .as_ref()
            .map(|v| c.positive(v, &k("race_inertia")))
            .transpose()?,
        load_rating: b
            .load_rating
            .as_ref()
            .map(|v| c.positive(v, &k("load_rating")))
            .transpose()?,
    })
}

/// The `i`-th `[[unbalance]]` table; a grade without its own maximum speed takes the run-up's
/// end.
fn unbalance(
    c: &Checker,
    i: usize,
    u: &S<RawUnbalance>,
    runup: &RunupSpec,
    length: f64,
) -> R<Unbalance> {
    let span = u.span();
    let u = u.get_ref();
    let k = |f: &str| format!("unbalance[{i}].{f}");
    let z = c.station(&u.z, &k("z"), length)?;
    let given = match (&u.amount, &u.grade) {
        (Some(a), None) => UnbalanceAmount::Amount(c.non_negative(a, &k("amount"))?),
        (None, Some(g)) => {
            let grade = c.positive(g, &k("grade"))?;
            let max_speed_hz = match (&u.max_speed_hz, runup.end_hz) {
                (Some(v), _) => c.positive(v, &k("max_speed_hz"))?,
                (None, Some(e)) => e,
                (None, None) => {
                    return Err(c.err(
                        g.span(),
                        &k("grade"),
                        "a grade needs the maximum speed: give max_speed_hz or [runup] end_hz",
                    ))
                }
            };
            UnbalanceAmount::Grade {
                grade,
                max_speed_hz,
            }
        }
        _ => {
            return Err(c.err(
                span,
                &format!("unbalance[{i}]"),
                "give exactly one of `amount` (kg m) or `grade` (ISO 21940-11 G, mm/s)",
            ))
        }
    };
    let angle_deg = match &u.angle_deg {
        Some(v) => c.finite(v, &k("angle_deg"))?,
        None => 0.0,
    };
    let amount = match given {
        UnbalanceAmount::Amount(a) => a,
        UnbalanceAmount::Grade { .. } => 0.0,
    };
    Ok(Unbalance {
        z,
        given,
        amount,
        angle_deg,
    })
}

impl SimSpec {
    /// Fills in the amounts of the unbalances given by grade, for a rotor of `mass` kg: each of
    /// the `n` graded planes gets `M G / (n Ω_max)`.
    pub fn resolve_unbalance(&mut self, mass: f64) {
        let n = self
            .unbalances
            .iter()
            .filter(|u| matches!(u.given, UnbalanceAmount::Grade { .. }))
            .count();
        for u in &mut self.unbalances {
            u.amount = match u.given {
                UnbalanceAmount::Amount(a) => a,
                UnbalanceAmount::Grade {
                    grade,
                    max_speed_hz,
                } => mass * grade * 1e-3 / (2.0 * std::f64::consts::PI * max_speed_hz) / n as f64,
            };
        }
    }
}
