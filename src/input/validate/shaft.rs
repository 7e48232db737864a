//! `[[shaft]]` sections: lengths, (tapered) annuli, element counts, materials; stacked from
//! z = 0 upwards.

use super::{Checker, R};
use crate::input::raw::{RawFile, S};
use crate::input::spec::ShaftSection;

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
