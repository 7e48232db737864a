//! `[[shaft]]` sections: lengths, (tapered) annuli, element counts, materials; stacked from
//! z = 0 upwards.

use super::{Checker, R};
use crate::input::raw::{RawFile, RawShaft, S};
use crate::input::spec::{Material, ShaftSection};
use std::ops::Range;

pub(super) fn sections(
    c: &Checker,
    raw: &RawFile,
    find_material: &dyn Fn(&S<String>, &str) -> R<usize>,
) -> R<Vec<ShaftSection>> {
    if raw.shaft.is_empty() {
        return Err(c.missing(
            0..0,
            "shaft",
            "the rotor needs at least one [[shaft]] section",
        ));
    }
    let mut sections = Vec::with_capacity(raw.shaft.len());
    let mut z = 0.0;
    for (i, s) in raw.shaft.iter().enumerate() {
        let s = s.get_ref();
        let k = |f: &str| format!("shaft[{i}].{f}");
        let length = c.positive(&s.length, &k("length"))?;
        let start = (&s.outer_diameter, s.inner_diameter.as_ref());
        let (outer, inner) = annulus(c, start, true, &k, "")?;
        let (outer_end, inner_end) = match (&s.outer_diameter_end, &s.inner_diameter_end) {
            (None, None) => (outer, inner),
            (o, i) => {
                let end = (
                    o.as_ref().unwrap_or(&s.outer_diameter),
                    i.as_ref().or(s.inner_diameter.as_ref()),
                );
                annulus(c, end, i.is_some(), &k, "_end")?
            }
        };
        let elements = *s.elements.get_ref();
        if !(1..=100_000).contains(&elements) {
            return Err(c.err(
                s.elements.span(),
                &k("elements"),
                format!("must be a whole number from 1 to 100000, got {elements}"),
            ));
        }
        sections.push(ShaftSection {
            z_start: z,
            length,
            outer_diameter: outer,
            inner_diameter: inner,
            outer_diameter_end: outer_end,
            inner_diameter_end: inner_end,
            material: find_material(&s.material, &k("material"))?,
            elements: elements as usize,
        });
        z += length;
    }
    Ok(sections)
}

/// The diameters `(outer, inner)` at one end of a shaft section (`suffix` "" or "_end"), checked
/// `outer > 0`, `0 ≤ inner < outer`. An inner diameter not smaller than the outer one is blamed
/// on the inner key when `blame_inner`, else on the outer key.
fn annulus(
    c: &Checker,
    (outer, inner): (&S<f64>, Option<&S<f64>>),
    blame_inner: bool,
    k: &dyn Fn(&str) -> String,
    suffix: &str,
) -> R<(f64, f64)> {
    let o = c.positive(outer, &k(&format!("outer_diameter{suffix}")))?;
    let i = inner.map_or(Ok(0.0), |v| {
        c.non_negative(v, &k(&format!("inner_diameter{suffix}")))
    })?;
    if i >= o {
        let (span, key) = match inner {
            Some(v) if blame_inner => (v.span(), "inner"),
            _ => (outer.span(), "outer"),
        };
        return Err(c.err(
            span,
            &k(&format!("{key}_diameter{suffix}")),
            format!("inner diameter {i} m must be smaller than the outer diameter {o} m"),
        ));
    }
    Ok((o, i))
}

/// The quantities the FE model derives from each section (its [`section_quantities`]) and the
/// rotor's total mass and length: each must be a finite, normal positive number (a shaft
/// 1e308 m long is valid key by key, but its mass overflows). The error names the section's most
/// extreme value (length, diameter, or its material's density or modulus) as the cause.
pub(super) fn derived_quantities(
    c: &Checker,
    raw: &RawFile,
    sections: &[ShaftSection],
    materials: &[Material],
) -> R<()> {
    let mut total_mass = 0.0;
    let mut total_length = 0.0;
    for (i, (sec, rs)) in sections.iter().zip(&raw.shaft).enumerate() {
        let m = &materials[sec.material];
        let own = section_quantities(sec, m);
        total_mass += own[0].1;
        total_length += sec.length;
        let totals = [
            ("the rotor's total mass", total_mass),
            ("the rotor's length", total_length),
        ];
        let Some((what, value)) = own
            .iter()
            .chain(&totals)
            .find(|(_, v)| !(v.is_finite() && v.is_normal() && *v > 0.0))
        else {
            continue;
        };
        let (v, key, span) = extreme_cause(raw, i, (sec, rs.get_ref()), m);
        return Err(c.err(
            span,
            &key,
            format!(
                "{v:e} makes {what} of shaft section {i} {value:e}, not a finite positive \
                 number the model can hold"
            ),
        ));
    }
    Ok(())
}

/// The quantities the FE model derives from a section of length `ℓ` (beam element,
/// `docs/method.md`), the mass first: `m = ρ A ℓ` (A of the larger diameters), the mass of the
/// thinnest end, `ρ I ℓ`, `m ℓ²`, and per element of length `ℓ_e = ℓ / elements`, `E I / ℓ_e³`,
/// `E I / ℓ_e` and `G A_min / ℓ_e`.
fn section_quantities(sec: &ShaftSection, m: &Material) -> [(&'static str, f64); 7] {
    use std::f64::consts::PI;
    let (o, inn) = (
        sec.outer_diameter.max(sec.outer_diameter_end),
        sec.inner_diameter.max(sec.inner_diameter_end),
    );
    let area = 0.25 * PI * (o * o - inn * inn);
    let area_min = 0.25
        * PI
        * (sec.outer_diameter.powi(2) - sec.inner_diameter.powi(2))
            .min(sec.outer_diameter_end.powi(2) - sec.inner_diameter_end.powi(2));
    let second = PI / 64.0 * (o.powi(4) - inn.powi(4));
    let l = sec.length;
    // The stiffness of one element (the section's length over its element count).
    let le = l / sec.elements as f64;
    let mass = m.density * area * l;
    [
        ("mass ρ A ℓ", mass),
        ("mass of the thinnest end ρ A ℓ", m.density * area_min * l),
        ("rotary inertia ρ I ℓ", m.density * second * l),
        ("inertia m ℓ²", mass * l * l),
        (
            "bending stiffness E I / ℓ³",
            m.youngs_modulus * second / (le * le * le),
        ),
        (
            "rotational stiffness E I / ℓ",
            m.youngs_modulus * second / le,
        ),
        ("shear stiffness G A / ℓ", m.shear_modulus * area_min / le),
    ]
}

/// The value of section `i` (as validated, `sec`, and as written, `rs`) or of its material `m`
/// farthest, on a log scale, from a typical one (length 1 m, outer diameter 0.1 m, density
/// 8e3 kg/m³, modulus 2e11 Pa): the value, its key and its span.
fn extreme_cause(
    raw: &RawFile,
    i: usize,
    (sec, rs): (&ShaftSection, &RawShaft),
    m: &Material,
) -> (f64, String, Range<usize>) {
    let o = sec.outer_diameter.max(sec.outer_diameter_end);
    let mat = raw
        .material
        .iter()
        .position(|r| r.get_ref().name.get_ref() == &m.name)
        .map(|j| (j, raw.material[j].get_ref()));
    // (value, typical value, key, span): the cause is the value farthest from typical.
    let mut causes = vec![
        (
            sec.length,
            1.0,
            format!("shaft[{i}].length"),
            rs.length.span(),
        ),
        (
            o,
            0.1,
            format!("shaft[{i}].outer_diameter"),
            rs.outer_diameter.span(),
        ),
    ];
    if let Some((j, rm)) = mat {
        causes.push((
            m.density,
            8e3,
            format!("material[{j}].density"),
            rm.density.span(),
        ));
        causes.push((
            m.youngs_modulus,
            2e11,
            format!("material[{j}].youngs_modulus"),
            rm.youngs_modulus.span(),
        ));
    }
    let extreme = |v: f64, t: f64| (v / t).ln().abs();
    let (v, _, key, span) = causes
        .into_iter()
        .max_by(|a, b| extreme(a.0, a.1).total_cmp(&extreme(b.0, b.1)))
        .expect("at least the length and diameter");
    (v, key, span)
}

/// A disk's mass and inertias (given, or derived from its geometry and material) must be finite,
/// and its mass a normal positive number: a disk 1e308 m wide is refused at its most extreme key.
pub(super) fn disk_quantities(
    c: &Checker,
    raw: &RawFile,
    disks: &[crate::input::spec::Disk],
) -> R<()> {
    for (i, (d, rd)) in disks.iter().zip(&raw.disk).enumerate() {
        let q = [d.mass, d.polar_inertia, d.diametral_inertia];
        if q.iter().all(|v| v.is_finite()) && d.mass.is_normal() && d.mass > 0.0 {
            continue;
        }
        let rd = rd.get_ref();
        let keys = [
            (&rd.width, 0.05, "width"),
            (&rd.outer_diameter, 0.2, "outer_diameter"),
            (&rd.mass, 10.0, "mass"),
            (&rd.polar_inertia, 0.1, "polar_inertia"),
            (&rd.diametral_inertia, 0.1, "diametral_inertia"),
        ];
        let extreme = |v: f64, t: f64| (v / t).abs().ln().abs();
        let cause = keys
            .iter()
            .filter_map(|(v, t, k)| v.as_ref().map(|v| (*v.get_ref(), *t, *k, v.span())))
            .max_by(|a, b| extreme(a.0, a.1).total_cmp(&extreme(b.0, b.1)));
        let (value, key, span) = cause.map_or((f64::NAN, "mass", 0..0), |(v, _, k, s)| (v, k, s));
        return Err(c.err(
            span,
            &format!("disk[{i}].{key}"),
            format!(
                "{value:e} makes the disk's mass {:e} kg and inertias {:e}, {:e} kg m², not \
                 finite positive numbers the model can hold",
                d.mass, d.polar_inertia, d.diametral_inertia
            ),
        ));
    }
    Ok(())
}
