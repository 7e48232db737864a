//! Rotor files written by ROSS 3.x (`Rotor.save(...)`, the `petrobras/ross` rotordynamics
//! package) read into a [`RotorSpec`].
//!
//! What is read: every `ShaftElement_*` table (cylindrical or tapered Timoshenko element,
//! `L, idl, odl, idr, odr`, its `material` subtable `rho, E, G_s`), every `DiskElement_*` (point
//! inertia `m, Id, Ip` on node `n`) and every `BearingElement_*` with constant coefficients
//! (`kxx … cyy`, one value each). ROSS's node `n` sits at `z = Σ L` of the elements before it;
//! each ROSS element becomes one shaft section of one FE element, so the two FE meshes are the
//! same node for node and the lateral matrices equal ROSS's (its tapered element integrates the
//! same shape functions exactly, see `fe/beam.rs`).
//!
//! What is refused, each with file:line:key and the reason: element types ambrotor does not model
//! (seals, magnetic or ball bearings, point masses, couplings, …, all named in one error),
//! frequency-dependent or mass coefficients of bearings, bearings linked to other nodes, axial
//! force, torque, proportional damping (`alpha`, `beta`), Hutchinson's shear coefficient, and
//! model switches that differ between elements. The axial and torsional coefficients (`kzz`,
//! `czz`, `mzz`) are ignored: ambrotor's rotor model is lateral, and in ROSS's linear model those
//! motions do not couple to the lateral ones.

use super::error::{Locator, RotorFileError};
use super::spec::*;
use std::ops::Range;
use std::path::Path;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

type R<T> = Result<T, RotorFileError>;
type Table<'i> = DeTable<'i>;

/// Reads a ROSS 3.x rotor file.
pub fn load_ross(path: impl AsRef<Path>) -> R<RotorSpec> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| RotorFileError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    let name = path
        .file_stem()
        .map_or("ross rotor".into(), |s| s.to_string_lossy().into_owned());
    parse_ross(&text, &path.display().to_string(), &name)
}

/// Parses the text of a ROSS 3.x rotor file; `file` names it in errors, `name` is the rotor's.
pub fn parse_ross(text: &str, file: &str, name: &str) -> R<RotorSpec> {
    let loc = Locator { file, text };
    let root = DeTable::parse(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        loc.error(span, "", format!("not valid TOML: {}", e.message()))
    })?;
    let c = Ross { loc };
    let root = root.get_ref();
    let version = match root.get("ross_version") {
        Some(v) => c.string(v, "ross_version")?,
        None => return Err(c.err(0..0, "ross_version", "missing: not a file saved by ROSS")),
    };
    if !version.starts_with("3.") {
        let v = root.get("ross_version").expect("read above");
        let reason = format!("ROSS {version} file: only the ROSS 3.x format is read");
        return Err(c.err(v.span(), "ross_version", reason));
    }
    let mut shafts = Vec::new();
    let (mut disks, mut bearings, mut refused) = (Vec::new(), Vec::new(), Vec::new());
    for (key, value) in root.iter() {
        let k = key.get_ref().as_ref();
        if k == "ross_version" {
            continue;
        }
        let table = c.table(value, k)?;
        match k.split_once('_').map_or(k, |(kind, _)| kind) {
            "parameters" => c.parameters(table, k)?,
            "ShaftElement" => shafts.push((k, key.span(), table)),
            "DiskElement" => disks.push((k, table)),
            "BearingElement" => bearings.push((k, table)),
            _ => refused.push((k, key.span())),
        }
    }
    if let Some((_, span)) = refused.first() {
        let names: Vec<String> = refused
            .iter()
            .map(|(k, _)| format!("\"{k}\" ({})", k.split('_').next().unwrap_or(k)))
            .collect();
        let reason = format!(
            "ROSS element(s) ambrotor does not model: {}; ambrotor reads ShaftElement, \
             DiskElement and BearingElement (constant coefficients)",
            names.join(", ")
        );
        return Err(c.err(span.clone(), refused[0].0, reason));
    }
    c.rotor(name, &version, shafts, disks, bearings)
}

struct Ross<'a> {
    loc: Locator<'a>,
}

const SHAFT_KEYS: &[&str] = &[
    "L",
    "idl",
    "odl",
    "idr",
    "odr",
    "n",
    "axial_force",
    "torque",
    "shear_effects",
    "rotary_inertia",
    "gyroscopic",
    "shear_method_calc",
    "tag",
    "alpha",
    "beta",
    "material",
];
const DISK_KEYS: &[&str] = &["n", "m", "Id", "Ip", "tag", "scale_factor", "color"];
const BEARING_KEYS: &[&str] = &[
    "n",
    "kxx",
    "kxy",
    "kyx",
    "kyy",
    "cxx",
    "cxy",
    "cyx",
    "cyy",
    "kzz",
    "czz",
    "mxx",
    "mxy",
    "myx",
    "myy",
    "mzz",
    "frequency",
    "interpolation",
    "tag",
    "scale_factor",
    "color",
];

impl Ross<'_> {
    fn err(&self, span: Range<usize>, key: &str, reason: impl Into<String>) -> RotorFileError {
        self.loc.error(span, key, reason)
    }

    fn table<'t, 'i>(&self, v: &'t Spanned<DeValue<'i>>, key: &str) -> R<&'t Table<'i>> {
        v.get_ref()
            .as_table()
            .ok_or_else(|| self.err(v.span(), key, "expected a table"))
    }

    fn string(&self, v: &Spanned<DeValue>, key: &str) -> R<String> {
        v.get_ref()
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| self.err(v.span(), key, "expected a string"))
    }

    fn number(&self, v: &Spanned<DeValue>, key: &str) -> R<f64> {
        let x = match v.get_ref() {
            DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
            DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .ok()
                .map(|i| i as f64),
            _ => None,
        };
        match x {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(self.err(v.span(), key, "expected a finite number")),
        }
    }

    /// A value of `t[name]`, with the dotted key `table.name` for errors.
    fn get<'t, 'i>(
        &self,
        t: &'t Table<'i>,
        table: &str,
        name: &str,
    ) -> R<(&'t Spanned<DeValue<'i>>, String)> {
        let key = format!("\"{table}\".{name}");
        match t.get(name) {
            Some(v) => Ok((v, key)),
            None => Err(self.err(self.span_of(t), &key, "missing")),
        }
    }

    fn span_of(&self, t: &Table) -> Range<usize> {
        t.iter().next().map_or(0..0, |(k, _)| k.span())
    }

    fn num(&self, t: &Table, table: &str, name: &str) -> R<f64> {
        let (v, key) = self.get(t, table, name)?;
        self.number(v, &key)
    }

    /// A number that must be zero (a ROSS feature ambrotor does not model), when present.
    fn zero(&self, t: &Table, table: &str, name: &str, what: &str) -> R<()> {
        if t.get(name).is_none() {
            return Ok(());
        }
        let (v, key) = self.get(t, table, name)?;
        if self.number(v, &key)? != 0.0 {
            return Err(self.err(
                v.span(),
                &key,
                format!("{what} is not modelled by ambrotor"),
            ));
        }
        Ok(())
    }

    fn node(&self, t: &Table, table: &str) -> R<usize> {
        let (v, key) = self.get(t, table, "n")?;
        let n = self.number(v, &key)?;
        if n < 0.0 || n.fract() != 0.0 {
            return Err(self.err(v.span(), &key, "a node number must be a whole number ≥ 0"));
        }
        Ok(n as usize)
    }

    fn flag(&self, t: &Table, table: &str, name: &str) -> R<Option<(bool, Range<usize>)>> {
        match t.get(name) {
            None => Ok(None),
            Some(v) => match v.get_ref().as_bool() {
                Some(b) => Ok(Some((b, v.span()))),
                None => Err(self.err(
                    v.span(),
                    &format!("\"{table}\".{name}"),
                    "expected true or false",
                )),
            },
        }
    }

    fn known_keys(&self, t: &Table, table: &str, known: &[&str]) -> R<()> {
        for (k, _) in t.iter() {
            if !known.contains(&k.get_ref().as_ref()) {
                let key = format!("\"{table}\".{}", k.get_ref());
                return Err(self.err(
                    k.span(),
                    &key,
                    "unknown key: not read by ambrotor's ROSS import",
                ));
            }
        }
        Ok(())
    }

    fn parameters(&self, t: &Table, table: &str) -> R<()> {
        self.zero(t, table, "alpha", "proportional damping (alpha)")?;
        self.zero(t, table, "beta", "proportional damping (beta)")?;
        self.zero(t, table, "default_damping_ratio", "a default damping ratio")
    }

    /// A constant bearing coefficient: every value of the array the same.
    fn coefficient(&self, t: &Table, table: &str, name: &str) -> R<f64> {
        let Some(v) = t.get(name) else { return Ok(0.0) };
        let key = format!("\"{table}\".{name}");
        let values: Vec<f64> = match v.get_ref().as_array() {
            Some(a) => a.iter().map(|x| self.number(x, &key)).collect::<R<_>>()?,
            None => vec![self.number(v, &key)?],
        };
        match values.first() {
            Some(&x) if values.iter().all(|&y| y == x) => Ok(x),
            Some(_) => Err(self.err(
                v.span(),
                &key,
                format!(
                    "frequency-dependent coefficient ({} values): ambrotor's bearings are constant",
                    values.len()
                ),
            )),
            None => Err(self.err(v.span(), &key, "empty coefficient array")),
        }
    }

    fn rotor(
        &self,
        name: &str,
        version: &str,
        shafts: Vec<(&str, Range<usize>, &Table)>,
        disks: Vec<(&str, &Table)>,
        bearings: Vec<(&str, &Table)>,
    ) -> R<RotorSpec> {
        let (options, materials, sections) = self.shaft(shafts)?;
        let nodes: Vec<f64> = std::iter::once(0.0)
            .chain(sections.iter().map(ShaftSection::z_end))
            .collect();
        let disks = (disks.into_iter().enumerate())
            .map(|(i, (k, t))| self.disk(t, k, i, &nodes))
            .collect::<R<Vec<_>>>()?;
        let bearings = (bearings.into_iter().enumerate())
            .map(|(i, (k, t))| self.bearing(t, k, i, &nodes))
            .collect::<R<Vec<_>>>()?;
        Ok(RotorSpec {
            name: name.to_string(),
            description: format!("imported from a ROSS {version} rotor file"),
            locations: Default::default(),
            options,
            materials,
            sections,
            disks,
            bearings,
            ambs: vec![],
            sensors: vec![],
            erom: EromSpec::default(),
            controller: ControllerSpec::default(),
            thrust: None,
            operating: None,
            orientation: Default::default(),
            sim: Default::default(),
            impellers: vec![],
        })
    }

    /// The shaft elements in the order of their node numbers (0, 1, …, each once), one section
    /// each from `z = 0`: the one set of model switches, the materials and the sections.
    fn shaft(
        &self,
        mut shafts: Vec<(&str, Range<usize>, &Table)>,
    ) -> R<(ModelOptions, Vec<Material>, Vec<ShaftSection>)> {
        if shafts.is_empty() {
            return Err(self.err(0..0, "ShaftElement", "the file has no ShaftElement"));
        }
        let mut numbered = Vec::with_capacity(shafts.len());
        for (k, span, t) in shafts.drain(..) {
            numbered.push((self.node(t, k)?, k, span, t));
        }
        numbered.sort_by_key(|s| s.0);
        let mut options: Option<(ModelOptions, &str)> = None;
        let (mut materials, mut sections) = (Vec::<(String, Material)>::new(), Vec::new());
        let mut z = 0.0;
        for (i, (n, k, span, t)) in numbered.iter().enumerate() {
            if *n != i {
                let reason =
                    format!("shaft elements must be numbered 0, 1, …: expected n = {i}, got {n}");
                return Err(self.err(span.clone(), &format!("\"{k}\".n"), reason));
            }
            let o = self.shaft_options(t, k)?;
            match options {
                None => options = Some((o, k)),
                Some((first, fk)) if first != o => {
                    let reason = format!("model switches differ from those of \"{fk}\": ambrotor has one set per rotor");
                    return Err(self.err(span.clone(), &format!("\"{k}\".shear_effects"), reason));
                }
                Some(_) => {}
            }
            let section = self.section(t, k, span, z, &mut materials)?;
            z += section.length;
            sections.push(section);
        }
        let options = options.expect("at least one shaft element").0;
        Ok((
            options,
            materials.into_iter().map(|(_, m)| m).collect(),
            sections,
        ))
    }

    /// A shaft element's model switches, after refusing what ambrotor does not model (axial
    /// force, torque, proportional damping, a shear coefficient other than Cowper's).
    fn shaft_options(&self, t: &Table, k: &str) -> R<ModelOptions> {
        self.known_keys(t, k, SHAFT_KEYS)?;
        self.zero(t, k, "axial_force", "an axial force")?;
        self.zero(t, k, "torque", "a torque")?;
        self.zero(t, k, "alpha", "proportional damping (alpha)")?;
        self.zero(t, k, "beta", "proportional damping (beta)")?;
        if let Some(v) = t.get("shear_method_calc") {
            let key = format!("\"{k}\".shear_method_calc");
            let m = self.string(v, &key)?;
            if m != "cowper" {
                let reason = format!("shear coefficient \"{m}\": ambrotor uses Cowper's");
                return Err(self.err(v.span(), &key, reason));
            }
        }
        let mut o = ModelOptions::default();
        for (flag, slot) in [
            ("shear_effects", &mut o.shear),
            ("rotary_inertia", &mut o.rotary_inertia),
            ("gyroscopic", &mut o.gyroscopic),
        ] {
            if let Some((b, _)) = self.flag(t, k, flag)? {
                *slot = b;
            }
        }
        Ok(o)
    }

    /// A shaft element as one section of one FE element from `z_start`: length, the diameters
    /// at its left end (`idl`, `odl`) and right end (`idr`, `odr`, the left ones when absent),
    /// its material added to `materials`.
    fn section(
        &self,
        t: &Table,
        k: &str,
        span: &Range<usize>,
        z_start: f64,
        materials: &mut Vec<(String, Material)>,
    ) -> R<ShaftSection> {
        let (length, odl) = (self.num(t, k, "L")?, self.num(t, k, "odl")?);
        let idl = self.num(t, k, "idl")?;
        let odr = if t.contains_key("odr") {
            self.num(t, k, "odr")?
        } else {
            odl
        };
        let idr = if t.contains_key("idr") {
            self.num(t, k, "idr")?
        } else {
            idl
        };
        let ok = length > 0.0
            && odl > 0.0
            && odr > 0.0
            && (0.0..odl).contains(&idl)
            && (0.0..odr).contains(&idr);
        if !ok {
            let reason = format!("needs L > 0 and 0 ≤ inner < outer diameter at both ends (L = {length}, idl = {idl}, odl = {odl}, idr = {idr}, odr = {odr})");
            return Err(self.err(span.clone(), &format!("\"{k}\".L"), reason));
        }
        Ok(ShaftSection {
            z_start,
            length,
            outer_diameter: odl,
            inner_diameter: idl,
            outer_diameter_end: odr,
            inner_diameter_end: idr,
            material: self.material(t, k, materials)?,
            elements: 1,
        })
    }

    /// The axial position of the element's node `n` on the shaft whose nodes are at `nodes`.
    fn node_z(&self, t: &Table, k: &str, nodes: &[f64]) -> R<f64> {
        let n = self.node(t, k)?;
        nodes.get(n).copied().ok_or_else(|| {
            let (v, key) = self.get(t, k, "n").expect("read by node()");
            let reason = format!(
                "node {n} is not on the shaft (nodes 0 to {})",
                nodes.len() - 1
            );
            self.err(v.span(), &key, reason)
        })
    }

    /// The `i`-th disk element: a point mass `m` with inertias `Id`, `Ip` at its node.
    fn disk(&self, t: &Table, k: &str, i: usize, nodes: &[f64]) -> R<Disk> {
        self.known_keys(t, k, DISK_KEYS)?;
        let (mass, id, ip) = (
            self.num(t, k, "m")?,
            self.num(t, k, "Id")?,
            self.num(t, k, "Ip")?,
        );
        if mass <= 0.0 {
            let (v, key) = self.get(t, k, "m")?;
            return Err(self.err(
                v.span(),
                &key,
                format!(
                    "a disk's mass must be positive, got {mass} (an ambrotor disk needs a mass)"
                ),
            ));
        }
        if id < 0.0 || ip < 0.0 {
            return Err(self.err(
                self.span_of(t),
                &format!("\"{k}\".Id"),
                "disk inertias must not be negative",
            ));
        }
        Ok(Disk {
            name: self.tag(t, k, "disk", i)?,
            z: self.node_z(t, k, nodes)?,
            mass,
            polar_inertia: ip,
            diametral_inertia: id,
        })
    }

    /// The `i`-th bearing element: constant stiffness and damping at its node (no mass terms).
    fn bearing(&self, t: &Table, k: &str, i: usize, nodes: &[f64]) -> R<Bearing> {
        self.known_keys(t, k, BEARING_KEYS)?;
        for m in ["mxx", "mxy", "myx", "myy"] {
            if self.coefficient(t, k, m)? != 0.0 {
                let v = &t[m];
                return Err(self.err(
                    v.span(),
                    &format!("\"{k}\".{m}"),
                    "bearing mass coefficients are not modelled by ambrotor",
                ));
            }
        }
        let c = |m: &str| self.coefficient(t, k, m);
        Ok(Bearing {
            name: self.tag(t, k, "bearing", i)?,
            z: self.node_z(t, k, nodes)?,
            k: [[c("kxx")?, c("kxy")?], [c("kyx")?, c("kyy")?]],
            c: [[c("cxx")?, c("cxy")?], [c("cyx")?, c("cyy")?]],
        })
    }

    /// The element's `tag`, or `kind{i}`.
    fn tag(&self, t: &Table, table: &str, kind: &str, i: usize) -> R<String> {
        match t.get("tag") {
            Some(v) => self.string(v, &format!("\"{table}\".tag")),
            None => Ok(format!("{kind}{i}")),
        }
    }

    /// The index of the element's material in `materials` (with the ROSS name each came from),
    /// added when new; a ROSS name used with different properties gets a suffix (`Steel_2`).
    fn material(
        &self,
        t: &Table,
        table: &str,
        materials: &mut Vec<(String, Material)>,
    ) -> R<usize> {
        let (v, key) = self.get(t, table, "material")?;
        let m = self.table(v, &key)?;
        let num = |name: &str| -> R<f64> {
            let key = format!("{key}.{name}");
            match m.get(name) {
                Some(x) => self.number(x, &key),
                None => Err(self.err(v.span(), &key, "missing")),
            }
        };
        let (rho, e, g) = (num("rho")?, num("E")?, num("G_s")?);
        if rho <= 0.0 || e <= 0.0 || g <= 0.0 {
            return Err(self.err(v.span(), &key, "rho, E and G_s must be positive"));
        }
        let name = match m.get("name") {
            Some(n) => self.string(n, &format!("{key}.name"))?,
            None => "material".to_string(),
        };
        // As the rotor file does with a shear modulus: ν = E/(2G) − 1, then G = E/(2(1+ν)).
        let nu = e / (2.0 * g) - 1.0;
        let same = |(n, x): &(String, Material)| {
            *n == name && x.density == rho && x.youngs_modulus == e && x.poisson_ratio == nu
        };
        if let Some(i) = materials.iter().position(same) {
            return Ok(i);
        }
        let mut unique = name.clone();
        let mut k = 2;
        while materials.iter().any(|(_, x)| x.name == unique) {
            unique = format!("{name}_{k}");
            k += 1;
        }
        let material = Material::from_poisson(&unique, rho, e, nu);
        materials.push((name, material));
        Ok(materials.len() - 1)
    }
}
