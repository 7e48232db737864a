//! From the rotor file as written (`raw.rs`) to a validated [`RotorSpec`]: every check names the
//! file, line, key and reason. Nothing here panics on user input.

use super::error::{Locator, RotorFileError};
use super::raw::{RawAmb, RawDisk, RawFile, RawMaterial, S};
use super::spec::*;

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
        let outer = c.positive(&s.outer_diameter, &k("outer_diameter"))?;
        let inner = match &s.inner_diameter {
            Some(v) => c.non_negative(v, &k("inner_diameter"))?,
            None => 0.0,
        };
        if inner >= outer {
            let v = s.inner_diameter.as_ref().expect("inner > 0 was given");
            return Err(c.err(
                v.span(),
                &k("inner_diameter"),
                format!(
                    "inner diameter {inner} m must be smaller than the outer diameter {outer} m"
                ),
            ));
        }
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

    let erom = match &raw.erom {
        None => EromSpec::default(),
        Some(e) => {
            let e = e.get_ref();
            let modes = match &e.modes {
                None => 2,
                Some(m) if (1..=20).contains(m.get_ref()) => *m.get_ref() as usize,
                Some(m) => {
                    return Err(c.err(
                        m.span(),
                        "erom.modes",
                        "must be a whole number from 1 to 20",
                    ))
                }
            };
            let stations = match &e.stations {
                None => None,
                Some(st) => Some(
                    st.get_ref()
                        .iter()
                        .enumerate()
                        .map(|(j, z)| c.station(z, &format!("erom.stations[{j}]"), length))
                        .collect::<R<Vec<_>>>()?,
                ),
            };
            let names = e.names.as_ref().map(|n| {
                n.get_ref()
                    .iter()
                    .map(|s| s.get_ref().clone())
                    .collect::<Vec<_>>()
            });
            if let (Some(n), Some(st), Some(span)) = (&names, &stations, &e.names) {
                if n.len() != st.len() {
                    return Err(c.err(
                        span.span(),
                        "erom.names",
                        format!("{} names for {} stations", n.len(), st.len()),
                    ));
                }
            }
            let damping_ratio = match &e.damping_ratio {
                None => 0.0,
                Some(v) => {
                    let z = c.non_negative(v, "erom.damping_ratio")?;
                    if z >= 1.0 {
                        return Err(c.err(v.span(), "erom.damping_ratio", "must be below 1"));
                    }
                    z
                }
            };
            EromSpec {
                modes,
                stations,
                names,
                damping_ratio,
            }
        }
    };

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
    let controller = controller(&c, &raw)?;
    let thrust = match &raw.thrust {
        None => None,
        Some(t) => {
            let t = t.get_ref();
            Some(ThrustSpec {
                current_gain: c.positive(&t.current_gain, "thrust.current_gain")?,
                negative_stiffness: c
                    .non_negative(&t.negative_stiffness, "thrust.negative_stiffness")?,
                kp: c.positive(&t.kp, "thrust.kp")?,
                kd: c.positive(&t.kd, "thrust.kd")?,
                mass: t
                    .mass
                    .as_ref()
                    .map(|m| c.positive(m, "thrust.mass"))
                    .transpose()?,
            })
        }
    };
    let sim = super::sim::simulation(&c, &raw, length)?;
    Ok(RotorSpec {
        sim,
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

fn material(c: &Checker, m: &S<RawMaterial>, i: usize) -> R<Material> {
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

fn disk(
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
            let mass = match &d.mass {
                Some(v) => c.positive(v, &k("mass"))?,
                None => return Err(c.missing(span, &k("mass"), "missing (N.B. kg)")),
            };
            let ip = d.polar_inertia.as_ref().map_or(Ok(0.0), |v| c.non_negative(v, &k("polar_inertia")))?;
            let id = d
                .diametral_inertia
                .as_ref()
                .map_or(Ok(ip / 2.0), |v| c.non_negative(v, &k("diametral_inertia")))?;
            Ok(Disk {
                name,
                z,
                mass,
                polar_inertia: ip,
                diametral_inertia: id,
            })
        }
        (false, true) => {
            let width = match &d.width {
                Some(v) => c.positive(v, &k("width"))?,
                None => return Err(c.missing(span, &k("width"), "missing: disk geometry needs width")),
            };
            let outer = match &d.outer_diameter {
                Some(v) => c.positive(v, &k("outer_diameter"))?,
                None => return Err(c.missing(span, &k("outer_diameter"), "missing: disk geometry needs outer_diameter")),
            };
            let inner = d.inner_diameter.as_ref().map_or(Ok(0.0), |v| c.non_negative(v, &k("inner_diameter")))?;
            if inner >= outer {
                let v = d.inner_diameter.as_ref().expect("inner > 0 was given");
                return Err(c.err(v.span(), &k("inner_diameter"), format!("inner diameter {inner} m must be smaller than the outer diameter {outer} m")));
            }
            let mat = match &d.material {
                Some(m) => find_material(m, &k("material"))?,
                None => return Err(c.missing(span, &k("material"), "missing: disk geometry needs a material")),
            };
            Ok(Disk::from_geometry(&name, z, width, outer, inner, materials[mat].density))
        }
        (false, false) => Err(c.missing(
            span,
            &k("mass"),
            "missing: give mass (and polar_inertia, diametral_inertia) or the geometry width, outer_diameter, material",
        )),
    }
}

fn amb(c: &Checker, a: &S<RawAmb>, i: usize, length: f64) -> R<Amb> {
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
            (circuit.current_gain(), circuit.negative_stiffness(), Some(circuit))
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
fn check_unique_names(c: &Checker, raw: &RawFile) -> R<()> {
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

fn controller(c: &Checker, raw: &RawFile) -> R<ControllerSpec> {
    let mut out = ControllerSpec::default();
    let Some(ctl) = &raw.controller else {
        return Ok(out);
    };
    if let Some(p) = &ctl.pid {
        let pos = |v: &Option<S<f64>>, key: &str, d: f64| {
            v.as_ref().map_or(Ok(d), |v| c.positive(v, key))
        };
        out.pid.alpha1 = pos(&p.alpha1, "controller.pid.alpha1", out.pid.alpha1)?;
        out.pid.alpha2 = pos(&p.alpha2, "controller.pid.alpha2", out.pid.alpha2)?;
        out.pid.t1 = pos(&p.t1, "controller.pid.t1", out.pid.t1)?;
        out.pid.t2 = pos(&p.t2, "controller.pid.t2", out.pid.t2)?;
        if let Some(v) = &p.integral_time {
            let t = c.non_negative(v, "controller.pid.integral_time")?;
            out.pid.integral_time = (t > 0.0).then_some(t);
        }
        if let Some(g) = &p.gains {
            let gains = g
                .get_ref()
                .iter()
                .enumerate()
                .map(|(i, v)| c.positive(v, &format!("controller.pid.gains[{i}]")))
                .collect::<R<Vec<_>>>()?;
            if gains.len() != raw.amb.len() {
                return Err(c.err(
                    g.span(),
                    "controller.pid.gains",
                    format!(
                        "{} gains for {} AMBs: give one per AMB, in file order",
                        gains.len(),
                        raw.amb.len()
                    ),
                ));
            }
            out.pid.gains = Some(gains);
        }
        if let Some(t) = &p.rigid_targets_hz {
            let v = t
                .get_ref()
                .iter()
                .enumerate()
                .map(|(i, v)| c.positive(v, &format!("controller.pid.rigid_targets_hz[{i}]")))
                .collect::<R<Vec<_>>>()?;
            if v.len() != 2 || v[0] >= v[1] {
                return Err(c.err(
                    t.span(),
                    "controller.pid.rigid_targets_hz",
                    "give two increasing frequencies [parallel, conical] in Hz",
                ));
            }
            out.pid.rigid_targets_hz = [v[0], v[1]];
        }
    }
    if let Some(f) = &ctl.filter {
        if let Some(v) = &f.frequency_hz {
            out.filter.frequency_hz = c.positive(v, "controller.filter.frequency_hz")?;
        }
        if let Some(v) = &f.damping {
            out.filter.damping = c.positive(v, "controller.filter.damping")?;
        }
    }
    if let Some(l) = &ctl.lq {
        if let Some(v) = &l.weight {
            out.lq.weight = Some(c.positive(v, "controller.lq.weight")?);
        }
        if let Some(v) = &l.input_weight {
            out.lq.input_weight = c.positive(v, "controller.lq.input_weight")?;
        }
        if let Some(v) = &l.design_speed_hz {
            out.lq.design_speed_hz = c.non_negative(v, "controller.lq.design_speed_hz")?;
        }
    }
    Ok(out)
}
