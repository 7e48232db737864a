//! Contact of the rotor with a backup (touchdown) bearing, and the touchdowns read from it.
//!
//! Penalty law (clearance c, stiffness k, damping d, friction μ, journal radius R): with the
//! station's radial displacement `r`, unit normal `n` and velocity `v`, penetration `δ = r − c`,
//!
//! ```text
//! F_n = max(0, k δ + d δ̇)  for δ > 0 (zero inside the clearance),   δ̇ = v·n
//! F_t = −μ F_n tanh(v_s / v_0),   v_s = v·t + Ω R,   t = e_z × n
//! ```
//!
//! `v_s` is the slip speed of the rotor surface over the ring; `ω_r` the ring's spin (a ball
//! bearing's inner race, `v_s = v·t + Ω R − ω_r R`; 0 for a ring that does not turn). The race
//! spins up under the friction, `J_r ω̇_r = μ F_n R tanh(v_s / v_0)`; with its small inertia
//! (a few 1e-6 kg m²) it follows the journal within a millisecond, a rate far beyond the
//! rotor's, so it is advanced by backward Euler after each RK4 step ([`race_step`],
//! unconditionally stable; the rotor's step holds the race speed of the step's start).
//! `v_0` regularises Coulomb's sign: [`SLIP_SCALE`], raised for a sample whose normal force
//! can be large to `2 μ F̂_n h / m_eff` ([`slip_scale`]), so that the regularised friction's
//! rate `μ F_n / (v_0 m_eff)` stays at `λ h ≤ 0.5` with the contact's own step `h`: a sliding
//! or rolling contact costs no more steps than an impact. Coulomb's law is then represented to
//! within slip speeds `v_0` (stated per run as the largest `v_0 / (Ω R)`). The power the friction turns into heat is
//! `−F_t v_s ≥ 0` (its energy is the run's `friction_energy_j`); the normal force's power on the
//! rotor is `−F_n δ̇`. With the rotor rolling on the ring without slip (`v_s = 0`) its centre
//! whirls backward at the kinematic rate `ψ̇ = −(Ω − ω_r) R / (c + δ)` (`−Ω R / (c + δ)` on a
//! ring that does not turn).
//!
//! Why a penalty with fixed smaller steps and not an event-located or implicit integrator (e.g.
//! the `diffsol` crate): the loop is sampled-data, the input is held over each sample and the
//! sample is the natural restart of any integrator, so an adaptive solver would restart 10⁴
//! times a second; the contact's stiffness and the rotor's effective mass at the bearing are
//! known before the run, so the contact frequency `√(k/m_eff)` fixes the step that resolves an
//! impact (RK4 at `ω h ≤ 0.4`: at least 8 steps per contact half-period) and the friction's
//! regularisation follows that step (above); [`crate::sim::engine`] takes the smaller steps for
//! a sample that starts near or in contact, so the state stays finite through every touchdown.

use serde::Serialize;

/// Slip speed scale of the friction regularisation, m/s.
pub const SLIP_SCALE: f64 = 1e-2;

/// Contacts of one bearing less than this apart (s) are one touchdown (a bouncing rotor is one
/// event, not a row per bounce).
pub const EPISODE_GAP_S: f64 = 0.01;

/// The contact force of one backup bearing at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    pub fx: f64,
    pub fy: f64,
    /// Normal force, N (≥ 0).
    pub normal: f64,
    /// Slip speed `v_s`, m/s.
    pub slip: f64,
    /// Spin of the journal relative to the ring, `Ω − ω_r`, rad/s.
    pub relative_spin: f64,
    /// Heat rate of the friction `−F_t v_s` (W, ≥ 0) and power of the normal force on the rotor
    /// `−F_n δ̇` (W).
    pub friction_power: f64,
    pub normal_power: f64,
}

impl super::rotor::NonlinearRotor {
    /// The normal contact forces (N, per backup bearing) at state `x`: the penalty law of
    /// the stations' positions and speeds (no other force enters it).
    pub fn contact_at(&mut self, x: &[f64]) -> &[f64] {
        self.observe(x);
        self.contact_observed(x)
    }

    /// [`Self::contact_at`] of the state of the last [`Self::observe`] (its outputs reused).
    /// The stations' speeds are evaluated only when one of them is beyond its clearance
    /// (otherwise every contact force is zero whatever the speed).
    #[inline(always)]
    pub fn contact_observed(&mut self, x: &[f64]) -> &[f64] {
        let yb = self.n_sensor_outputs + self.actuators.len();
        let beyond = self
            .backups
            .iter()
            .enumerate()
            .any(|(b, bb)| self.y[yb + 2 * b].hypot(self.y[yb + 2 * b + 1]) > bb.clearance);
        if beyond {
            self.model.radial_state(x, &mut self.radial);
            self.contact_forces(x);
        } else {
            self.contact.fill(0.0);
            self.contact_detail.fill(ContactForce::default());
        }
        &self.contact
    }

    /// The contact force of every backup bearing at state `x` (outputs observed, the radial
    /// rates of `x` in `self.radial`) into [`Self::contact`] and [`Self::contact_detail`].
    #[inline(always)]
    pub(super) fn contact_forces(&mut self, x: &[f64]) {
        let nr = self.radial.len() / 2;
        let rates = &self.radial[nr..];
        let v = |row: &[f64]| -> f64 { row.iter().zip(rates).map(|(a, b)| a * b).sum() };
        let yb = self.n_sensor_outputs + self.actuators.len();
        let race0 = self.energy_offset() + 2 * self.backups.len() + 1;
        for (b, bb) in self.backups.iter().enumerate() {
            let (dx, dy) = (self.y[yb + 2 * b], self.y[yb + 2 * b + 1]);
            if dx * dx + dy * dy < 0.99 * bb.clearance * bb.clearance {
                // Well inside the clearance: no force whatever the station's speed.
                self.contact[b] = 0.0;
                self.contact_detail[b] = ContactForce::default();
                continue;
            }
            let rows = &self.backup_rows[b];
            let c = contact_force(
                bb,
                (dx, dy),
                (v(&rows[0]), v(&rows[1])),
                x[5],
                x[race0 + b],
                self.slip_scale[b],
            );
            self.contact[b] = c.normal;
            self.contact_detail[b] = c;
        }
    }
}

/// The penalty contact of one bearing (module doc): station displacement `(dx, dy)` (m) and
/// velocity `(vx, vy)` (m/s), spin `omega` (rad/s).
#[inline(always)]
pub fn contact_force(
    b: &crate::input::BackupBearing,
    (dx, dy): (f64, f64),
    (vx, vy): (f64, f64),
    omega: f64,
    race: f64,
    v0: f64,
) -> ContactForce {
    // Well inside the clearance (by far the common case) the square test decides alone.
    if dx * dx + dy * dy < 0.99 * b.clearance * b.clearance {
        return ContactForce::default();
    }
    let r = dx.hypot(dy);
    if r <= b.clearance || !r.is_finite() {
        return ContactForce::default();
    }
    let (nx, ny) = (dx / r, dy / r);
    let dr = vx * nx + vy * ny;
    let normal = (b.stiffness * (r - b.clearance) + b.damping * dr).max(0.0);
    let (tx, ty) = (-ny, nx);
    let slip = vx * tx + vy * ty + (omega - race) * b.journal_radius;
    let ft = -b.friction * normal * (slip / v0).tanh();
    ContactForce {
        fx: -normal * nx + ft * tx,
        fy: -normal * ny + ft * ty,
        normal,
        slip,
        relative_spin: omega - race,
        friction_power: -ft * slip,
        normal_power: -normal * dr,
    }
}

/// The friction's regularisation speed for a sample (module doc): `max(SLIP_SCALE,
/// 2 μ F̂_n h w)`, `F̂_n` the largest normal force the sample can reach, `h` the inner step and
/// `w = 1 / m_eff` of the station, m/s.
pub fn slip_scale(b: &crate::input::BackupBearing, peak_normal: f64, h: f64, w: f64) -> f64 {
    SLIP_SCALE.max(2.0 * b.friction * peak_normal * h * w)
}

/// The race speed after a step `h` (s) from `race` (rad/s) by backward Euler with the normal
/// force `normal` and the slip `slip` (m/s) at the race speed `race`: with `u` the slip after
/// the step, `J (s − u) / (R² h) = μ F_n tanh(u / v_0)`, solved by bisection (the left side
/// falls and the right rises with `u`: one root between 0 and `s`).
#[inline(always)]
pub fn race_step(
    b: &crate::input::BackupBearing,
    race: f64,
    slip: f64,
    normal: f64,
    h: f64,
    v0: f64,
) -> f64 {
    let (Some(j), true) = (b.race_inertia, normal > 0.0 && b.friction > 0.0) else {
        return race;
    };
    let r = b.journal_radius;
    let a = j / (r * r * h);
    let g = |u: f64| a * (slip - u) - b.friction * normal * (u / v0).tanh();
    let (mut lo, mut hi) = if slip >= 0.0 {
        (0.0, slip)
    } else {
        (slip, 0.0)
    };
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    race + (slip - 0.5 * (lo + hi)) / r
}

/// How the rotor moved around a bearing while touching it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whirl {
    /// Less than one orbit around the clearance: impacts and rebounds.
    Bouncing,
    Forward,
    Backward,
}

/// A touchdown on a backup bearing: contacts of one bearing less than [`EPISODE_GAP_S`] apart.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Touchdown {
    pub time_s: f64,
    pub speed_hz: f64,
    /// The backup bearing's name.
    pub station: String,
    /// Largest normal contact force, N.
    pub peak_force_n: f64,
    /// From the first contact to the end of the last, s.
    pub duration_s: f64,
    /// Separate contacts (impacts) in the touchdown.
    pub impacts: usize,
    pub whirl: Whirl,
    /// Mean whirl rate of the station around the bearing while it touched, Hz (+: with the
    /// spin); `null` for a bouncing touchdown.
    pub whirl_frequency_hz: Option<f64>,
    /// The kinematic rate of rolling without slip at the touchdown's mean spin relative to
    /// the ring and mean penetration, `−(Ω − ω_r) R / (c + δ)`, Hz (`ω_r = 0` for a ring that
    /// does not turn; a race that has spun up with the journal leaves little to roll on).
    pub rolling_whirl_hz: f64,
    /// The whirl rate while in contact, Hz: the angle the station turned between consecutive
    /// samples both in contact over the time in contact (`null` for a bouncing touchdown).
    /// Rolling without slip makes it `rolling_whirl_hz`.
    pub contact_whirl_hz: Option<f64>,
    /// Mean `|v_s| / (Ω R)` over the samples in contact (0: rolling; `null` at rest).
    pub slip_fraction: Option<f64>,
    pub friction_energy_j: f64,
    /// Largest penetration `r − c` of the station into the bearing, m.
    pub max_penetration_m: f64,
}

/// What one bearing's touchdown in progress has accumulated.
#[derive(Clone, Debug, Default)]
struct Open {
    index: usize,
    last_contact_s: f64,
    angle: f64,
    /// Turned since the last contact sample (counted when the station touches again).
    pending: f64,
    /// Turned between consecutive samples both in contact.
    contact_angle: f64,
    /// Time between consecutive samples both in contact, s.
    contact_pair_s: f64,
    last_angle: f64,
    contact_time_s: f64,
    speed_sum: f64,
    relative_spin_sum: f64,
    slip_sum: f64,
    penetration_sum: f64,
    samples: usize,
    friction_start_j: f64,
    in_contact: bool,
}

/// Reads the touchdowns of every bearing from the samples of a run.
#[derive(Clone, Debug, Default)]
pub struct TouchdownLog {
    pub touchdowns: Vec<Touchdown>,
    open: Vec<Option<Open>>,
    names: Vec<String>,
    /// Per bearing: clearance and journal radius, m.
    geometry: Vec<(f64, f64)>,
}

/// One sample of one bearing, as the log reads it.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub time_s: f64,
    pub speed_hz: f64,
    /// Station displacement, m.
    pub position: (f64, f64),
    pub force: ContactForce,
    /// The bearing's friction energy so far, J.
    pub friction_energy_j: f64,
}

impl TouchdownLog {
    pub fn new(bearings: &[crate::input::BackupBearing]) -> Self {
        Self {
            touchdowns: Vec::new(),
            open: vec![None; bearings.len()],
            names: bearings.iter().map(|b| b.name.clone()).collect(),
            geometry: bearings
                .iter()
                .map(|b| (b.clearance, b.journal_radius))
                .collect(),
        }
    }

    /// Opens a touchdown of bearing `b` at sample `s` (the journal at `angle`).
    fn start(&mut self, b: usize, s: &Sample, angle: f64) {
        self.open[b] = Some(Open {
            index: self.touchdowns.len(),
            last_angle: angle,
            friction_start_j: s.friction_energy_j,
            ..Default::default()
        });
        self.touchdowns.push(Touchdown {
            time_s: s.time_s,
            speed_hz: s.speed_hz,
            station: self.names[b].clone(),
            peak_force_n: 0.0,
            duration_s: 0.0,
            impacts: 0,
            whirl: Whirl::Bouncing,
            whirl_frequency_hz: None,
            contact_whirl_hz: None,
            rolling_whirl_hz: 0.0,
            slip_fraction: None,
            friction_energy_j: 0.0,
            max_penetration_m: 0.0,
        });
    }

    /// Takes sample `s` of bearing `b` (`t_s`: the sample time of the run).
    #[inline(always)]
    pub fn record(&mut self, b: usize, s: &Sample, t_s: f64) {
        let touching = s.force.normal > 0.0;
        let angle = s.position.1.atan2(s.position.0);
        let (c, radius) = self.geometry[b];
        let stale = self.open[b]
            .as_ref()
            .is_some_and(|o| !o.in_contact && s.time_s - o.last_contact_s > EPISODE_GAP_S);
        if stale {
            self.open[b] = None;
        }
        if touching && self.open[b].is_none() {
            self.start(b, s, angle);
        }
        let Some(o) = self.open[b].as_mut() else {
            return;
        };
        let mut d = angle - o.last_angle;
        d -= (2.0 * std::f64::consts::PI) * (d / (2.0 * std::f64::consts::PI)).round();
        o.pending += d;
        o.last_angle = angle;
        let td = &mut self.touchdowns[o.index];
        if touching {
            if !o.in_contact {
                td.impacts += 1;
            }
            let r = s.position.0.hypot(s.position.1);
            if o.in_contact {
                o.contact_angle += o.pending;
                o.contact_pair_s += t_s;
            }
            o.angle += o.pending;
            o.pending = 0.0;
            o.last_contact_s = s.time_s;
            o.contact_time_s += t_s;
            o.samples += 1;
            o.speed_sum += s.speed_hz;
            o.relative_spin_sum += s.force.relative_spin / (2.0 * std::f64::consts::PI);
            o.penetration_sum += r - c;
            let surface = 2.0 * std::f64::consts::PI * s.speed_hz * radius;
            if surface > 0.0 {
                o.slip_sum += s.force.slip.abs() / surface;
            }
            td.peak_force_n = td.peak_force_n.max(s.force.normal);
            td.max_penetration_m = td.max_penetration_m.max(r - c);
            td.duration_s = s.time_s + t_s - td.time_s;
        }
        o.in_contact = touching;
        td.friction_energy_j = s.friction_energy_j - o.friction_start_j;
        let n = o.samples.max(1) as f64;
        let mean_speed = o.speed_sum / n;
        td.rolling_whirl_hz = -(o.relative_spin_sum / n) * radius / (c + o.penetration_sum / n);
        td.slip_fraction = (mean_speed > 0.0 && o.slip_sum > 0.0).then_some(o.slip_sum / n);
        let turns = o.angle / (2.0 * std::f64::consts::PI);
        td.whirl = if turns.abs() < 1.0 {
            Whirl::Bouncing
        } else if turns > 0.0 {
            Whirl::Forward
        } else {
            Whirl::Backward
        };
        td.whirl_frequency_hz =
            (td.whirl != Whirl::Bouncing).then_some(turns / td.duration_s.max(t_s));
        td.contact_whirl_hz = (td.whirl != Whirl::Bouncing)
            .then(|| o.contact_angle / (2.0 * std::f64::consts::PI) / o.contact_pair_s.max(t_s));
    }
}
