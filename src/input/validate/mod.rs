//! From the rotor file as written (`raw.rs`) to a validated [`RotorSpec`]: every check names the
//! file, line, key and reason. Nothing here panics on user input.
//!
//! One file per group of tables: `parts` (materials, disks, AMBs, names), `erom`, `controller`
//! (`[controller.*]` and `[thrust]`); a new table gets its own file.

use super::error::{Locator, RotorFileError};
use super::raw::{RawFile, S};
use super::spec::*;

mod controller;
mod erom;
mod parts;

use parts::{amb, check_unique_names, disk, material};

type R<T> = Result<T, RotorFileError>;

pub(super) struct Checker<'a> {
    pub(super) loc: Locator<'a>,
}

impl Checker<'_> {
    pub(super) fn err(
        &self,
        span: std::ops::Range<usize>,
        key: &str,
        reason: impl Into<String>,
    ) -> RotorFileError {
        self.loc.error(span, key, reason)
    }

    pub(super) fn finite(&self, v: &S<f64>, key: &str) -> R<f64> {
        let x = *v.get_ref();
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(v.span(), key, format!("must be a finite number, got {x}")))
        }
    }

    pub(super) fn positive(&self, v: &S<f64>, key: &str) -> R<f64> {
        let x = self.finite(v, key)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(v.span(), key, format!("must be positive, got {x}")))
        }
    }

    pub(super) fn non_negative(&self, v: &S<f64>, key: &str) -> R<f64> {
        let x = self.finite(v, key)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(v.span(), key, format!("must not be negative, got {x}")))
        }
    }

    fn opt_finite(&self, v: &Option<S<f64>>, key: &str) -> R<f64> {
        v.as_ref().map_or(Ok(0.0), |v| self.finite(v, key))
    }

    fn missing(&self, span: std::ops::Range<usize>, key: &str, reason: &str) -> RotorFileError {
        self.err(span, key, reason.to_string())
    }

    /// A station z must lie on the rotor, `0 ≤ z ≤ L` (to 1e-9 L).
    pub(super) fn station(&self, v: &S<f64>, key: &str, length: f64) -> R<f64> {
        let z = self.finite(v, key)?;
        let tol = 1e-9 * length;
        if z < -tol || z > length + tol {
            return Err(self.err(
                v.span(),
                key,
                format!("z = {z} m lies outside the rotor (0 to {length} m)"),
            ));
        }
        Ok(z.clamp(0.0, length))
    }
}

/// Parses and validates a rotor file's text. `file` is the name used in error messages.
pub fn parse_rotor(text: &str, file: &str) -> R<RotorSpec> {
    let c = Checker {
        loc: Locator { file, text },
    };
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let key = text
            .get(span.clone())
            .map(|s| s.trim().trim_matches('"').to_string())
            .filter(|s| !s.is_empty() && s.len() < 60 && !s.contains('\n'))
            .unwrap_or_else(|| "(file)".to_string());
        c.err(span, &key, e.message().trim().to_string())
    })?;

    let materials = raw
        .material
        .iter()
        .enumerate()
        .map(|(i, m)| material(&c, m, i))
        .collect::<R<Vec<_>>>()?;
    for (i, m) in raw.material.iter().enumerate() {
        if materials[..i].iter().any(|o| o.name == materials[i].name) {
            let key = format!("material[{i}].name");
            return Err(c.err(m.get_ref().name.span(), &key, "duplicate material name"));
        }
    }
    let find_material = |name: &S<String>, key: &str| -> R<usize> {
        materials
            .iter()
            .position(|m| &m.name == name.get_ref())
            .ok_or_else(|| {
                let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
                c.err(
                    name.span(),
                    key,
                    format!(
                        "no material named \"{}\" (known: {known:?})",
                        name.get_ref()
                    ),
                )
            })
    };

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
        let (outer, inner) = annulus(&c, start, true, &k, "")?;
        let (outer_end, inner_end) = match (&s.outer_diameter_end, &s.inner_diameter_end) {
            (None, None) => (outer, inner),
            (o, i) => {
                let end = (
                    o.as_ref().unwrap_or(&s.outer_diameter),
                    i.as_ref().or(s.inner_diameter.as_ref()),
                );
                annulus(&c, end, i.is_some(), &k, "_end")?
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
    let length = z;

    let disks = raw
        .disk
        .iter()
        .enumerate()
        .map(|(i, d)| disk(&c, d, i, length, &materials, &find_material))
        .collect::<R<Vec<_>>>()?;

    let mut bearings = Vec::new();
    for (i, b) in raw.bearing.iter().enumerate() {
        let b = b.get_ref();
        let k = |f: &str| format!("bearing[{i}].{f}");
        let kxx = c.opt_finite(&b.kxx, &k("kxx"))?;
        let kyy = c.opt_finite(&b.kyy, &k("kyy"))?;
        let kxy = c.opt_finite(&b.kxy, &k("kxy"))?;
        let kyx = c.opt_finite(&b.kyx, &k("kyx"))?;
        let cxx = c.opt_finite(&b.cxx, &k("cxx"))?;
        let cyy = c.opt_finite(&b.cyy, &k("cyy"))?;
        let cxy = c.opt_finite(&b.cxy, &k("cxy"))?;
        let cyx = c.opt_finite(&b.cyx, &k("cyx"))?;
        bearings.push(Bearing {
            name: b.name.clone().unwrap_or_else(|| format!("bearing{i}")),
            z: c.station(&b.z, &k("z"), length)?,
            k: [[kxx, kxy], [kyx, kyy]],
            c: [[cxx, cxy], [cyx, cyy]],
        });
    }

    let ambs = raw
        .amb
        .iter()
        .enumerate()
        .map(|(i, a)| amb(&c, a, i, length))
        .collect::<R<Vec<_>>>()?;

    let mut sensors = Vec::new();
    for (i, s) in raw.sensor.iter().enumerate() {
        let s = s.get_ref();
        sensors.push(Sensor {
            name: s.name.get_ref().clone(),
            z: c.station(&s.z, &format!("sensor[{i}].z"), length)?,
        });
    }
    check_unique_names(&c, &raw)?;

    let erom = erom::erom(&c, &raw, length)?;

    let options = raw
        .model
        .as_ref()
        .map_or_else(ModelOptions::default, |m| ModelOptions {
            shear: m.shear.unwrap_or(true),
            rotary_inertia: m.rotary_inertia.unwrap_or(true),
            gyroscopic: m.gyroscopic.unwrap_or(true),
        });
    let name = raw
        .rotor
        .as_ref()
        .and_then(|r| r.name.clone())
        .unwrap_or_else(|| {
            std::path::Path::new(file)
                .file_stem()
                .map_or("rotor".into(), |s| s.to_string_lossy().into_owned())
        });
    let description = raw
        .rotor
        .as_ref()
        .and_then(|r| r.description.clone())
        .unwrap_or_default();
    let controller = controller::controller(&c, &raw)?;
    let thrust = controller::thrust(&c, &raw)?;
    let operating = super::operating::operating(&c, raw.operating.as_ref())?;
    let orientation = super::operating::orientation(&c, raw.rotor.as_ref())?;
    let sim = super::sim::simulation(&c, &raw, length)?;
    Ok(RotorSpec {
        sim,
        operating,
        orientation,
        thrust,
        controller,
        name,
        description,
        options,
        materials,
        sections,
        disks,
        bearings,
        ambs,
        sensors,
        erom,
    })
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
