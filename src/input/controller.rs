//! The radial controller of each AMB and its signal chain (`[controller] kind = …`,
//! `[controller.chain]`, per-AMB overrides `[controller.amb.<name>]`): validated here, realised in
//! `control`.
//!
//! The controller maps the measured displacement of an axis (m) to its control current (A) as
//! `i = −C(s) x`. One law and one chain apply to every AMB; `[controller.amb.<name>]` replaces the
//! law (when it gives `kind`) and any chain key it gives, for the AMB of that name.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::error::RotorFileError;
use super::raw::{RawController, S};
use super::validate::Checker;

type R<T> = Result<T, RotorFileError>;

/// The `[controller.chain]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawChain {
    pub amplifier_bandwidth_hz: Option<S<f64>>,
    pub sensor_bandwidth_hz: Option<S<f64>>,
    pub delay_s: Option<S<f64>>,
    pub pade_order: Option<S<i64>>,
    pub sample_rate_hz: Option<S<f64>>,
    pub discretisation: Option<S<String>>,
}

/// The control law `C(s)` of one AMB (both axes).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ControllerLaw {
    /// Eq. 27 with the `[controller.pid]` constants and the tuned or given gain.
    LeadLag,
    /// `C(s) = k_p + k_i/s + k_d s/(1 + s/ω_d)`.
    Pid {
        /// A/m
        kp: f64,
        /// A/(m s)
        ki: f64,
        /// A s/m
        kd: f64,
        /// ω_d/2π, Hz (default `10 k_p / (2π k_d)`; None without a derivative).
        derivative_filter_hz: Option<f64>,
    },
    /// `C(s) = gain · numerator(s)/denominator(s)`, coefficients highest power first.
    Transfer {
        numerator: Vec<f64>,
        denominator: Vec<f64>,
        gain: f64,
    },
    /// `ẋ = A x + B e`, `i = C x + D e` (n states, SISO).
    StateSpace {
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
        c: Vec<f64>,
        d: f64,
    },
}

/// How a digital controller is obtained from the continuous `C(s)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Discretisation {
    /// Bilinear `s = (2/T)(z − 1)/(z + 1)` (the default).
    #[default]
    Tustin,
    /// Zero-order hold on the controller's input.
    Zoh,
}

/// The `[controller.chain]` table of one AMB as the rotor file gives it, the common table with
/// the AMB's override (`None` is an ideal element); the chain as built that every analysis and
/// the simulation run is [`crate::control::SignalChain`], resolved from these tables.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainSpec {
    /// First-order current loop `ω_a/(s + ω_a)`, ω_a/2π in Hz.
    pub amplifier_bandwidth_hz: Option<f64>,
    /// First-order sensor `ω_s/(s + ω_s)`, ω_s/2π in Hz.
    pub sensor_bandwidth_hz: Option<f64>,
    /// Computation and transport delay τ, s.
    pub delay_s: Option<f64>,
    /// Order (1 or 2) of the Padé approximant of the delay in eigenvalue analyses (default 2).
    pub pade_order: usize,
    /// Sample rate of the digital controller (zero-order hold), Hz.
    pub sample_rate_hz: Option<f64>,
    /// How the digital controller is obtained from `C(s)`.
    pub discretisation: Discretisation,
}

impl Default for ChainSpec {
    fn default() -> Self {
        Self {
            amplifier_bandwidth_hz: None,
            sensor_bandwidth_hz: None,
            delay_s: None,
            pade_order: 2,
            sample_rate_hz: None,
            discretisation: Discretisation::Tustin,
        }
    }
}

/// The controller of one AMB.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AmbController {
    pub amb: String,
    pub law: ControllerLaw,
    pub chain: ChainSpec,
}

/// Where the rotor file gives a law: the table (`controller`, `controller.amb.<name>`) and the
/// place of its `kind`, so that a later stage that cannot realise the law (the control stage's
/// check, [`crate::control::check_file_laws`]) names them as the input stage does.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct LawSource {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub table: String,
}

impl LawSource {
    /// The rotor-file error at this law's `kind`: `file:line:column: `table`: reason`.
    pub fn error(&self, reason: impl Into<String>) -> super::RotorFileError {
        super::RotorFileError::Invalid {
            file: self.file.clone(),
            line: self.line,
            column: self.column,
            key: self.table.clone(),
            reason: reason.into(),
        }
    }
}

/// The law and chain of every AMB, with the per-AMB overrides.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RadialControllers {
    pub law: ControllerLaw,
    pub chain: ChainSpec,
    /// AMBs with their own law or chain, in name order.
    pub overrides: Vec<AmbController>,
    /// `[controller.unbalance_rejection]` (None: no notch filter in the DSP).
    pub unbalance_rejection: Option<super::UnbalanceRejection>,
    /// `[[controller.notch_filter]]`, in the order written (empty: none).
    pub notch_filters: Vec<super::NotchFilter>,
    /// Where the file gives each law that is not a lead-lag (the common law's table, then the
    /// overrides' in name order), with the law; empty for a spec not read from a file.
    #[serde(skip)]
    pub law_sources: Vec<(LawSource, ControllerLaw)>,
}

impl Default for RadialControllers {
    fn default() -> Self {
        Self {
            law: ControllerLaw::LeadLag,
            chain: ChainSpec::default(),
            overrides: Vec::new(),
            unbalance_rejection: None,
            notch_filters: Vec::new(),
            law_sources: Vec::new(),
        }
    }
}

impl RadialControllers {
    /// The controller of the AMB named `amb`: its override, else the common law and chain.
    pub fn for_amb(&self, amb: &str) -> AmbController {
        self.overrides
            .iter()
            .find(|o| o.amb == amb)
            .cloned()
            .unwrap_or_else(|| AmbController {
                amb: amb.to_string(),
                law: self.law.clone(),
                chain: self.chain.clone(),
            })
    }
}

/// `[controller]`'s law, chain and `[controller.amb.<name>]` overrides. `ambs` are the AMB names.
pub(crate) fn radial(c: &Checker, ctl: &RawController, ambs: &[String]) -> R<RadialControllers> {
    let mut law_sources = Vec::new();
    let law = table_law(c, ctl, "controller", &mut law_sources)?.unwrap_or(ControllerLaw::LeadLag);
    let chain = chain(
        c,
        ctl.chain.as_ref(),
        ChainSpec::default(),
        "controller.chain",
    )?;
    let mut overrides = Vec::new();
    for (name, o) in ctl.amb.iter().flat_map(BTreeMap::iter) {
        let key = format!("controller.amb.{name}");
        if !ambs.contains(name) {
            return Err(c.err(
                o.span(),
                &key,
                format!("no AMB named \"{name}\" (known: {ambs:?})"),
            ));
        }
        let raw = o.get_ref();
        let nested = [
            (raw.pid.is_some(), "pid"),
            (raw.filter.is_some(), "filter"),
            (raw.lq.is_some(), "lq"),
            (raw.amb.is_some(), "amb"),
            (raw.unbalance_rejection.is_some(), "unbalance_rejection"),
            (raw.notch_filter.is_some(), "notch_filter"),
        ];
        if let Some((_, table)) = nested.iter().find(|(given, _)| *given) {
            return Err(c.err(
                o.span(),
                &format!("{key}.{table}"),
                "a per-AMB override gives only a law (kind and its keys) and chain keys",
            ));
        }
        overrides.push(AmbController {
            amb: name.clone(),
            law: table_law(c, raw, &key, &mut law_sources)?.unwrap_or_else(|| law.clone()),
            chain: self::chain(
                c,
                raw.chain.as_ref(),
                chain.clone(),
                &format!("{key}.chain"),
            )?,
        });
    }
    let unbalance_rejection = match &ctl.unbalance_rejection {
        Some(r) => Some(super::rejection::rejection(c, r)?),
        None => None,
    };
    let notch_filters = super::notch_filter::notch_filters(
        c,
        ctl.notch_filter.as_deref().unwrap_or_default(),
        ambs,
    )?;
    Ok(RadialControllers {
        law,
        chain,
        overrides,
        unbalance_rejection,
        notch_filters,
        law_sources,
    })
}

/// The law of one `[controller]`-like table (None when it gives no `kind` and no law key); a law
/// other than the lead-lag is listed in `sources` with the place of its `kind`.
fn table_law(
    c: &Checker,
    t: &RawController,
    table: &str,
    sources: &mut Vec<(LawSource, ControllerLaw)>,
) -> R<Option<ControllerLaw>> {
    let k = |f: &str| format!("{table}.{f}");
    let keys: [(&str, Option<std::ops::Range<usize>>); 11] = [
        ("kp", t.kp.as_ref().map(S::span)),
        ("ki", t.ki.as_ref().map(S::span)),
        ("kd", t.kd.as_ref().map(S::span)),
        (
            "derivative_filter_hz",
            t.derivative_filter_hz.as_ref().map(S::span),
        ),
        ("numerator", t.numerator.as_ref().map(S::span)),
        ("denominator", t.denominator.as_ref().map(S::span)),
        ("gain", t.gain.as_ref().map(S::span)),
        ("a", t.a.as_ref().map(S::span)),
        ("b", t.b.as_ref().map(S::span)),
        ("c", t.c.as_ref().map(S::span)),
        ("d", t.d.as_ref().map(S::span)),
    ];
    let Some(kind) = &t.kind else {
        return match keys.iter().find_map(|(n, s)| Some((n, s.clone()?))) {
            Some((name, at)) => Err(c.err(
                at,
                &k(name),
                "give `kind` (\"leadlag\", \"pid\", \"transfer\" or \"statespace\") with the law's keys",
            )),
            None => Ok(None),
        };
    };
    let allowed: &[&str] = match kind.get_ref().as_str() {
        "leadlag" => &[],
        "pid" => &["kp", "ki", "kd", "derivative_filter_hz"],
        "transfer" => &["numerator", "denominator", "gain"],
        "statespace" => &["a", "b", "c", "d"],
        other => {
            return Err(c.err(
                kind.span(),
                &k("kind"),
                format!("unknown kind \"{other}\": use \"leadlag\", \"pid\", \"transfer\" or \"statespace\""),
            ))
        }
    };
    if let Some((name, Some(at))) = keys
        .iter()
        .find(|(n, g)| g.is_some() && !allowed.contains(n))
    {
        return Err(c.err(
            at.clone(),
            &k(name),
            format!("not a key of kind \"{}\"", kind.get_ref()),
        ));
    }
    let law = match kind.get_ref().as_str() {
        "leadlag" => ControllerLaw::LeadLag,
        "pid" => pid(c, t, &k, kind.span())?,
        "transfer" => transfer(c, t, &k, kind.span())?,
        _ => statespace(c, t, &k, kind.span())?,
    };
    if law != ControllerLaw::LeadLag {
        let (line, column) = c.loc.line_col(kind.span().start);
        let at = LawSource {
            file: c.loc.file.to_string(),
            line,
            column,
            table: table.to_string(),
        };
        sources.push((at, law.clone()));
    }
    Ok(Some(law))
}

fn pid(
    c: &Checker,
    t: &RawController,
    k: &dyn Fn(&str) -> String,
    span: std::ops::Range<usize>,
) -> R<ControllerLaw> {
    let get =
        |v: &Option<S<f64>>, f: &str| v.as_ref().map_or(Ok(0.0), |v| c.non_negative(v, &k(f)));
    let (kp, ki, kd) = (get(&t.kp, "kp")?, get(&t.ki, "ki")?, get(&t.kd, "kd")?);
    if kp == 0.0 && ki == 0.0 && kd == 0.0 {
        return Err(c.err(
            span,
            &k("kp"),
            "a PID needs at least one of kp, ki, kd above zero",
        ));
    }
    let derivative_filter_hz = match &t.derivative_filter_hz {
        Some(v) => Some(c.positive(v, &k("derivative_filter_hz"))?),
        None if kd == 0.0 => None,
        None if kp > 0.0 => Some(10.0 * kp / (2.0 * std::f64::consts::PI * kd)),
        None => {
            return Err(c.err(
                span,
                &k("derivative_filter_hz"),
                "missing: with kp = 0 the default 10 kp/(2π kd) is zero; give the filter in Hz",
            ))
        }
    };
    Ok(ControllerLaw::Pid {
        kp,
        ki,
        kd,
        derivative_filter_hz,
    })
}

/// The first coefficient `a_i` (after the leading non-zero `a_0`) whose root scale
/// `|a_i / a_0|^(1/i)` (the size of the roots it can set) exceeds
/// [`super::limits::MAX_ROOT_RAD_S`], with that scale.
fn pole_scale_beyond(p: &[f64]) -> Option<(usize, f64)> {
    let lead = p.iter().position(|&x| x != 0.0)?;
    let a0 = p[lead];
    p.iter().enumerate().skip(lead + 1).find_map(|(i, &a)| {
        let power = (i - lead) as f64;
        let scale = ((a / a0).abs().ln() / power).exp();
        (scale > super::limits::MAX_ROOT_RAD_S || !scale.is_finite() && a != 0.0)
            .then_some((i, scale))
    })
}

fn transfer(
    c: &Checker,
    t: &RawController,
    k: &dyn Fn(&str) -> String,
    span: std::ops::Range<usize>,
) -> R<ControllerLaw> {
    let (Some(num), Some(den)) = (&t.numerator, &t.denominator) else {
        return Err(c.err(
            span,
            &k("numerator"),
            "kind \"transfer\" needs numerator and denominator",
        ));
    };
    let numerator = c.each(num, &k("numerator"), Checker::finite)?;
    let denominator = c.each(den, &k("denominator"), Checker::finite)?;
    if denominator.first().is_none_or(|&a| a == 0.0) {
        return Err(c.err(
            den.span(),
            &k("denominator"),
            "the leading (highest-power) coefficient must not be zero",
        ));
    }
    let degree = |p: &[f64]| {
        p.iter()
            .position(|&x| x != 0.0)
            .map_or(0, |f| p.len() - 1 - f)
    };
    if numerator.iter().all(|&x| x == 0.0) {
        return Err(c.err(
            num.span(),
            &k("numerator"),
            "the numerator is zero: no control",
        ));
    }
    if degree(&numerator) > degree(&denominator) {
        return Err(c.err(
            num.span(),
            &k("numerator"),
            format!(
                "improper: numerator degree {} above denominator degree {}",
                degree(&numerator),
                degree(&denominator)
            ),
        ));
    }
    coefficient_limits(c, k, (num, &numerator), (den, &denominator))?;
    let gain = t
        .gain
        .as_ref()
        .map_or(Ok(1.0), |g| c.finite(g, &k("gain")))?;
    Ok(ControllerLaw::Transfer {
        numerator,
        denominator,
        gain,
    })
}

/// A numerator or denominator as written and its values.
type Coefficients<'a> = (&'a S<Vec<S<f64>>>, &'a [f64]);

/// The limits of a transfer function's coefficients: no root beyond
/// [`super::limits::MAX_ROOT_RAD_S`], no order beyond [`super::limits::MAX_CONTROLLER_ORDER`].
fn coefficient_limits(
    c: &Checker,
    k: &dyn Fn(&str) -> String,
    (num, numerator): Coefficients,
    (den, denominator): Coefficients,
) -> R<()> {
    for (v, key, p) in [
        (den, "denominator", denominator),
        (num, "numerator", numerator),
    ] {
        if let Some((i, scale)) = pole_scale_beyond(p) {
            return Err(c.err(
                v.get_ref()[i].span(),
                &format!("{}[{i}]", k(key)),
                format!(
                    "sets a root of magnitude about {scale:.1e} rad/s (|a_{i}/a_0|^(1/{i}) of the \
                     coefficients after the leading one), above the limit of {:.0e} rad/s: the \
                     controller's matrices would overflow",
                    super::limits::MAX_ROOT_RAD_S
                ),
            ));
        }
    }
    let max = super::limits::MAX_CONTROLLER_ORDER;
    if denominator.len() > max + 1 || numerator.len() > max + 1 {
        let (v, key, n) = if denominator.len() > max + 1 {
            (den, "denominator", denominator.len())
        } else {
            (num, "numerator", numerator.len())
        };
        return Err(c.err(
            v.span(),
            &k(key),
            format!(
                "{n} coefficients: a controller of order {} (as many states on every axis), \
                 above the limit of order {max}",
                n - 1
            ),
        ));
    }
    Ok(())
}

fn statespace(
    c: &Checker,
    t: &RawController,
    k: &dyn Fn(&str) -> String,
    span: std::ops::Range<usize>,
) -> R<ControllerLaw> {
    let (Some(a), Some(b), Some(cm)) = (&t.a, &t.b, &t.c) else {
        return Err(c.err(
            span,
            &k("a"),
            "kind \"statespace\" needs a (n×n), b (n), c (n) and optionally d",
        ));
    };
    let max = super::limits::MAX_CONTROLLER_ORDER;
    if a.get_ref().len() > max {
        return Err(c.err(
            a.span(),
            &k("a"),
            format!(
                "{} rows: a controller of order {} (as many states on every axis), above the \
                 limit of order {max}",
                a.get_ref().len(),
                a.get_ref().len()
            ),
        ));
    }
    let rows = a
        .get_ref()
        .iter()
        .enumerate()
        .map(|(i, r)| c.each(r, &format!("{}[{i}]", k("a")), Checker::finite))
        .collect::<R<Vec<_>>>()?;
    let n = rows.len();
    if let Some((i, _)) = rows.iter().enumerate().find(|(_, r)| r.len() != n) {
        return Err(c.err(
            a.get_ref()[i].span(),
            &format!("{}[{i}]", k("a")),
            format!(
                "a must be square: row of {} values in a {n}-row matrix",
                rows[i].len()
            ),
        ));
    }
    let b_col = c.each(b, &k("b"), Checker::finite)?;
    let c_row = c.each(cm, &k("c"), Checker::finite)?;
    for (v, name, span) in [(&b_col, "b", b.span()), (&c_row, "c", cm.span())] {
        if v.len() != n {
            return Err(c.err(span, &k(name), format!("{} values for {n} states", v.len())));
        }
    }
    let d = t.d.as_ref().map_or(Ok(0.0), |d| c.finite(d, &k("d")))?;
    Ok(ControllerLaw::StateSpace {
        a: rows,
        b: b_col,
        c: c_row,
        d,
    })
}

/// A chain table over `base` (the common chain for an override): each key given replaces it.
fn chain(c: &Checker, raw: Option<&RawChain>, base: ChainSpec, table: &str) -> R<ChainSpec> {
    let Some(r) = raw else {
        return Ok(base);
    };
    let k = |f: &str| format!("{table}.{f}");
    let pos = |v: &Option<S<f64>>, f: &str, d: Option<f64>| -> R<Option<f64>> {
        v.as_ref().map_or(Ok(d), |v| c.positive(v, &k(f)).map(Some))
    };
    let pade_order = match &r.pade_order {
        None => base.pade_order,
        Some(v) if matches!(v.get_ref(), 1 | 2) => *v.get_ref() as usize,
        Some(v) => return Err(c.err(v.span(), &k("pade_order"), "must be 1 or 2")),
    };
    let discretisation = match &r.discretisation {
        None => base.discretisation,
        Some(v) => match v.get_ref().as_str() {
            "tustin" => Discretisation::Tustin,
            "zoh" => Discretisation::Zoh,
            other => {
                return Err(c.err(
                    v.span(),
                    &k("discretisation"),
                    format!("unknown rule \"{other}\": use \"tustin\" or \"zoh\""),
                ))
            }
        },
    };
    let sample_rate_hz = pos(&r.sample_rate_hz, "sample_rate_hz", base.sample_rate_hz)?;
    if let (Some(fs), Some(v)) = (sample_rate_hz, &r.sample_rate_hz) {
        if let Some(why) = super::limits::sample_rate_beyond_limit(fs) {
            return Err(c.err(v.span(), &k("sample_rate_hz"), why));
        }
    }
    let delay_s = pos(&r.delay_s, "delay_s", base.delay_s)?;
    if let (Some(tau), Some(v)) = (delay_s, &r.delay_s) {
        let fs = sample_rate_hz.unwrap_or(super::limits::DEFAULT_SAMPLE_RATE_HZ);
        if let Some(why) = super::limits::delay_beyond_limit(tau, fs) {
            return Err(c.err(v.span(), &k("delay_s"), why));
        }
    }
    Ok(ChainSpec {
        amplifier_bandwidth_hz: pos(
            &r.amplifier_bandwidth_hz,
            "amplifier_bandwidth_hz",
            base.amplifier_bandwidth_hz,
        )?,
        sensor_bandwidth_hz: pos(
            &r.sensor_bandwidth_hz,
            "sensor_bandwidth_hz",
            base.sensor_bandwidth_hz,
        )?,
        delay_s,
        pade_order,
        sample_rate_hz,
        discretisation,
    })
}
