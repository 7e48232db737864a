//! `[[material]]`, `[[disk]]`, `[[amb]]` and the uniqueness of AMB and sensor names.

use super::{Checker, R};
use crate::input::raw::{RawAmb, RawDisk, RawFile, RawMaterial, S};
use crate::input::spec::*;

pub(super) fn material(c: &Checker, m: &S<RawMaterial>, i: usize) -> R<Material> {
    let m = m.get_ref();
    let k = |f: &str| format!("material[{i}].{f}");
    let rho = c.positive(&m.density, &k("density"))?;
    let e = c.positive(&m.youngs_modulus, &k("youngs_modulus"))?;
    let nu = match (&m.poisson_ratio, &m.shear_modulus) {
        (Some(nu), None) => c.finite(nu, &k("poisson_ratio"))?,
        (None, Some(g)) => e / (2.0 * c.positive(g, &k("shear_modulus"))?) - 1.0,
        (Some(nu), Some(_)) => {
            return Err(c.err(
                nu.span(),
                &k("poisson_ratio"),
                "give either poisson_ratio or shear_modulus, not both",
            ))
        }
        (None, None) => {
            return Err(c.err(
                m.name.span(),
                &k("poisson_ratio"),
                "missing: give poisson_ratio or shear_modulus",
            ))
        }
    };
    if !(nu > -1.0 && nu < 0.5) {
        let (span, key) = match (&m.poisson_ratio, &m.shear_modulus) {
            (Some(v), _) => (v.span(), k("poisson_ratio")),
            (_, Some(v)) => (v.span(), k("shear_modulus")),
            _ => unreachable!("one of them was given"),
        };
        return Err(c.err(
            span,
            &key,
            format!("Poisson ratio {nu} is outside (-1, 0.5)"),
        ));
    }
    Ok(Material::from_poisson(m.name.get_ref(), rho, e, nu))
}

pub(super) fn disk(
    c: &Checker,
    d: &S<RawDisk>,
    i: usize,
    length: f64,
    materials: &[Material],
    find_material: &dyn Fn(&S<String>, &str) -> R<usize>,
) -> R<Disk> {
    let span = d.span();
    let d = d.get_ref();
    let k = |f: &str| format!("disk[{i}].{f}");
    let z = c.station(&d.z, &k("z"), length)?;
    let name = d.name.clone().unwrap_or_else(|| format!("disk{i}"));
    let inertial = [&d.mass, &d.polar_inertia, &d.diametral_inertia];
    let geometric = [&d.width, &d.outer_diameter, &d.inner_diameter];
    let has_inertial = inertial.iter().any(|v| v.is_some());
    let has_geometric = geometric.iter().any(|v| v.is_some()) || d.material.is_some();
    match (has_inertial, has_geometric) {
        (true, true) => Err(c.err(
            span,
            &k("mass"),
            "give either mass/polar_inertia/diametral_inertia or width/outer_diameter/inner_diameter/material, not both",
        )),
        (true, false) => {
            let (mass, ip, id) = disk_inertias(c, d, span, &k)?;
            Ok(Disk {
                name,
                z,
                mass,
                polar_inertia: ip,
                diametral_inertia: id,
            })
        }
        (false, true) => {
            let (width, outer, inner, mat) = disk_geometry(c, d, span, &k, find_material)?;
            Ok(Disk::from_geometry(&name, z, width, outer, inner, materials[mat].density))
        }
        (false, false) => Err(c.missing(
            span,
            &k("mass"),
            "missing: give mass (and polar_inertia, diametral_inertia) or the geometry width, outer_diameter, material",
        )),
    }
}

/// A disk given by its inertias: mass, polar inertia (0 if absent) and diametral inertia
/// (`Ip / 2` if absent), with `Ip ≤ 2 Id` (to 1 %).
fn disk_inertias(
    c: &Checker,
    d: &RawDisk,
    span: std::ops::Range<usize>,
    k: &dyn Fn(&str) -> String,
) -> R<(f64, f64, f64)> {
    let mass = match &d.mass {
        Some(v) => c.positive(v, &k("mass"))?,
        None => return Err(c.missing(span, &k("mass"), "missing (N.B. kg)")),
    };
    let ip = d
        .polar_inertia
        .as_ref()
        .map_or(Ok(0.0), |v| c.non_negative(v, &k("polar_inertia")))?;
    let id = d
        .diametral_inertia
        .as_ref()
        .map_or(Ok(ip / 2.0), |v| c.non_negative(v, &k("diametral_inertia")))?;
    // Any rigid body's principal moments obey the triangle inequality, so the polar
    // moment is at most the sum of the two diametral ones (a thin disk has Ip = 2 Id);
    // 1 % over is allowed for figures rounded where they were typed.
    if let Some(v) = d.polar_inertia.as_ref().filter(|_| ip > 2.02 * id) {
        return Err(c.err(
            v.span(),
            &k("polar_inertia"),
            format!(
                "{ip:e} kg m² is more than twice the diametral inertia {id:e} kg m²: no \
                 rigid body has a polar moment above the sum of its two diametral ones"
            ),
        ));
    }
    Ok((mass, ip, id))
}

/// A disk given by its geometry: width, outer and inner diameter (0 if absent) and the index
/// of its material.
fn disk_geometry(
    c: &Checker,
    d: &RawDisk,
    span: std::ops::Range<usize>,
    k: &dyn Fn(&str) -> String,
    find_material: &dyn Fn(&S<String>, &str) -> R<usize>,
) -> R<(f64, f64, f64, usize)> {
    let width = match &d.width {
        Some(v) => c.positive(v, &k("width"))?,
        None => return Err(c.missing(span, &k("width"), "missing: disk geometry needs width")),
    };
    let outer = match &d.outer_diameter {
        Some(v) => c.positive(v, &k("outer_diameter"))?,
        None => {
            return Err(c.missing(
                span,
                &k("outer_diameter"),
                "missing: disk geometry needs outer_diameter",
            ))
        }
    };
    let inner = d
        .inner_diameter
        .as_ref()
        .map_or(Ok(0.0), |v| c.non_negative(v, &k("inner_diameter")))?;
    if inner >= outer {
        let v = d.inner_diameter.as_ref().expect("inner > 0 was given");
        return Err(c.err(
            v.span(),
            &k("inner_diameter"),
            format!("inner diameter {inner} m must be smaller than the outer diameter {outer} m"),
        ));
    }
    let mat = match &d.material {
        Some(m) => find_material(m, &k("material"))?,
        None => {
            return Err(c.missing(
                span,
                &k("material"),
                "missing: disk geometry needs a material",
            ))
        }
    };
    Ok((width, outer, inner, mat))
}

pub(super) fn amb(c: &Checker, a: &S<RawAmb>, i: usize, length: f64) -> R<Amb> {
    let span = a.span();
    let a = a.get_ref();
    let k = |f: &str| format!("amb[{i}].{f}");
    let z = c.station(&a.z, &k("z"), length)?;
    let current_limit = a
        .current_limit
        .as_ref()
        .map(|v| c.positive(v, &k("current_limit")))
        .transpose()?;
    let circuit_keys = [
        &a.coil_turns,
        &a.pole_area,
        &a.air_gap,
        &a.bias_current,
        &a.pole_angle_deg,
    ];
    let has_circuit = circuit_keys.iter().any(|v| v.is_some());
    let has_gains = a.current_gain.is_some() || a.negative_stiffness.is_some();
    let (ki, ks, circuit) = match (has_gains, has_circuit) {
        (true, true) => return Err(c.err(span, &k("current_gain"), "give either current_gain + negative_stiffness or the magnetic circuit (coil_turns, pole_area, air_gap, bias_current, pole_angle_deg), not both")),
        (true, false) => {
            let ki = match &a.current_gain {
                Some(v) => c.positive(v, &k("current_gain"))?,
                None => return Err(c.missing(span, &k("current_gain"), "missing (N/A)")),
            };
            let ks = match &a.negative_stiffness {
                Some(v) => c.non_negative(v, &k("negative_stiffness"))?,
                None => return Err(c.missing(span, &k("negative_stiffness"), "missing (N/m, positive = destabilising)")),
            };
            (ki, ks, None)
        }
        (false, true) => {
            let get = |v: &Option<S<f64>>, f: &str| -> R<f64> {
                match v {
                    Some(v) => c.positive(v, &k(f)),
                    None => Err(c.missing(span.clone(), &k(f), "missing: the magnetic circuit needs coil_turns, pole_area, air_gap, bias_current (pole_angle_deg defaults to 0)")),
                }
            };
            let angle = a.pole_angle_deg.as_ref().map_or(Ok(0.0), |v| c.finite(v, &k("pole_angle_deg")))?;
            if !(0.0..90.0).contains(&angle) {
                let v = a.pole_angle_deg.as_ref().expect("angle was given");
                return Err(c.err(v.span(), &k("pole_angle_deg"), format!("must be from 0 to below 90 degrees, got {angle}")));
            }
            let circuit = MagneticCircuit {
                coil_turns: get(&a.coil_turns, "coil_turns")?,
                pole_area: get(&a.pole_area, "pole_area")?,
                air_gap: get(&a.air_gap, "air_gap")?,
                bias_current: get(&a.bias_current, "bias_current")?,
                pole_angle_deg: angle,
            };
            let (ki, ks) = (circuit.current_gain(), circuit.negative_stiffness());
            if !(ki.is_finite() && ki > 0.0 && ks.is_finite()) {
                return Err(c.err(span, &format!("amb[{i}]"), format!("the magnetic circuit (coil_turns {}, pole_area {} m², air_gap {} m, bias_current {} A) gives k_i = {ki:e} N/A and k_s = {ks:e} N/m, not finite positive numbers", circuit.coil_turns, circuit.pole_area, circuit.air_gap, circuit.bias_current)));
            }
            (ki, ks, Some(circuit))
        }
        (false, false) => return Err(c.missing(span, &k("current_gain"), "missing: give current_gain + negative_stiffness, or the magnetic circuit")),
    };
    Ok(Amb {
        name: a.name.get_ref().clone(),
        z,
        current_gain: ki,
        negative_stiffness: ks,
        circuit,
        current_limit,
    })
}

/// AMB and sensor names are used to name inputs and outputs: they must be unique.
pub(super) fn check_unique_names(c: &Checker, raw: &RawFile) -> R<()> {
    let mut seen: Vec<&str> = Vec::new();
    let named = raw
        .amb
        .iter()
        .enumerate()
        .map(|(i, a)| (&a.get_ref().name, format!("amb[{i}].name")))
        .chain(
            raw.sensor
                .iter()
                .enumerate()
                .map(|(i, s)| (&s.get_ref().name, format!("sensor[{i}].name"))),
        );
    for (name, key) in named {
        if name.get_ref().trim().is_empty() {
            return Err(c.err(name.span(), &key, "must not be empty"));
        }
        if seen.contains(&name.get_ref().as_str()) {
            return Err(c.err(
                name.span(),
                &key,
                format!(
                    "duplicate name \"{}\" among AMBs and sensors",
                    name.get_ref()
                ),
            ));
        }
        seen.push(name.get_ref());
    }
    Ok(())
}

/// `[[material]]`, names unique.
pub(super) fn materials(c: &Checker, raw: &RawFile) -> R<Vec<Material>> {
    let materials = raw
        .material
        .iter()
        .enumerate()
        .map(|(i, m)| material(c, m, i))
        .collect::<R<Vec<_>>>()?;
    for (i, m) in raw.material.iter().enumerate() {
        if materials[..i].iter().any(|o| o.name == materials[i].name) {
            let key = format!("material[{i}].name");
            return Err(c.err(m.get_ref().name.span(), &key, "duplicate material name"));
        }
    }
    Ok(materials)
}

/// `[[bearing]]`: linear supports (stiffness and damping, cross terms allowed).
pub(super) fn bearings(c: &Checker, raw: &RawFile, length: f64) -> R<Vec<Bearing>> {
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

    Ok(bearings)
}

/// `[[sensor]]`: named displacement sensors on the rotor.
pub(super) fn sensors(c: &Checker, raw: &RawFile, length: f64) -> R<Vec<Sensor>> {
    let mut sensors = Vec::new();
    for (i, s) in raw.sensor.iter().enumerate() {
        let s = s.get_ref();
        sensors.push(Sensor {
            name: s.name.get_ref().clone(),
            z: c.station(&s.z, &format!("sensor[{i}].z"), length)?,
        });
    }
    Ok(sensors)
}
