//! From the rotor file as written (`raw.rs`) to a validated [`RotorSpec`]: every check names the
//! file, line, key and reason. Nothing here panics on user input.
//!
//! One file per group of tables: `parts` (materials, disks, bearings, AMBs, sensors, names),
//! `shaft` (sections), `erom`, `controller`
//! (`[controller.*]` and `[thrust]`); a new table gets its own file.

use super::error::{Locator, RotorFileError};
use super::raw::{RawFile, S};
use super::spec::*;

mod controller;
mod erom;
mod low_pass;
mod parts;
mod shaft;

use parts::{amb, check_unique_names, disk};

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

    /// Each number of the list at `key` checked by `check` (its error names `key[i]`).
    pub(super) fn each(
        &self,
        v: &S<Vec<S<f64>>>,
        key: &str,
        check: fn(&Self, &S<f64>, &str) -> R<f64>,
    ) -> R<Vec<f64>> {
        v.get_ref()
            .iter()
            .enumerate()
            .map(|(i, x)| check(self, x, &format!("{key}[{i}]")))
            .collect()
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
    let raw = read_raw(&c, text)?;
    let materials = parts::materials(&c, &raw)?;
    let find_material =
        |name: &S<String>, key: &str| -> R<usize> { material_index(&c, &materials, name, key) };

    let sections = shaft::sections(&c, &raw, &find_material)?;
    shaft::derived_quantities(&c, &raw, &sections, &materials)?;
    let length = sections.iter().map(|s| s.length).sum::<f64>();

    let disks = raw
        .disk
        .iter()
        .enumerate()
        .map(|(i, d)| disk(&c, d, i, length, &materials, &find_material))
        .collect::<R<Vec<_>>>()?;

    shaft::disk_quantities(&c, &raw, &disks)?;
    let bearings = parts::bearings(&c, &raw, length)?;

    let ambs = raw
        .amb
        .iter()
        .enumerate()
        .map(|(i, a)| amb(&c, a, i, length))
        .collect::<R<Vec<_>>>()?;

    let sensors = parts::sensors(&c, &raw, length)?;
    check_unique_names(&c, &raw)?;

    let erom = erom::erom(&c, &raw, length)?;
    let (name, description) = name_and_description(&raw, file);
    let controller = controller::controller(&c, &raw)?;
    let thrust = controller::thrust(&c, &raw)?;
    let operating = super::operating::operating(&c, raw.operating.as_ref())?;
    let orientation = super::operating::orientation(&c, raw.rotor.as_ref())?;
    let sim = super::sim::simulation(&c, &raw, length)?;
    let impellers = super::impeller::impellers(&c, &raw, length)?;
    let mut locations = super::KeyLocations::of_file(file);
    if let Some(o) = &raw.operating {
        let key = "operating.max_speed_hz";
        locations.record(&c.loc, key, o.get_ref().max_speed_hz.span().start);
    }
    Ok(RotorSpec {
        locations,
        impellers,
        sim,
        operating,
        orientation,
        thrust,
        controller,
        name,
        description,
        options: model_options(&raw),
        materials,
        sections,
        disks,
        bearings,
        ambs,
        sensors,
        erom,
    })
}

/// The rotor file as written; a TOML or schema error names the dotted key of the value it
/// points at (`material[0].density`), or for an error at a key itself (unknown, duplicated)
/// the key's text.
fn read_raw(c: &Checker, text: &str) -> R<RawFile> {
    toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let key = super::keypath::key_at(text, span.start)
            .or_else(|| {
                text.get(span.clone())
                    .map(|s| s.trim().trim_matches('"').to_string())
                    .filter(|s| !s.is_empty() && s.len() < 60 && !s.contains('\n'))
            })
            .unwrap_or_else(|| "(file)".to_string());
        c.err(span, &key, e.message().trim().to_string())
    })
}

/// The index of the material `name` (at `key`) in `materials`.
fn material_index(c: &Checker, materials: &[Material], name: &S<String>, key: &str) -> R<usize> {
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
}

/// `[model]`: shear, rotary inertia and gyroscopic terms, each on unless switched off.
fn model_options(raw: &RawFile) -> ModelOptions {
    raw.model
        .as_ref()
        .map_or_else(ModelOptions::default, |m| ModelOptions {
            shear: m.shear.unwrap_or(true),
            rotary_inertia: m.rotary_inertia.unwrap_or(true),
            gyroscopic: m.gyroscopic.unwrap_or(true),
        })
}

/// `[rotor] name` (else the file's stem, else "rotor") and `description` (else empty).
fn name_and_description(raw: &RawFile, file: &str) -> (String, String) {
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
    (name, description)
}
