//! The assembled FE rotor model: `M q̈ + (C + Ω G) q̇ + K q = f`.
//!
//! Global coordinates, 4 per node `i`: `q[4i..4i+4] = (x, y, φ, ψ)`, with `φ` the rotation of the
//! cross-section in the x–z plane (positive as the slope `dx/dz`) and `ψ` that in the y–z plane
//! (positive as `dy/dz`); the spin `Ω` is about +z. With these, a disk obeys
//! `I_d φ̈ + Ω I_p ψ̇ = M_φ`, `I_d ψ̈ − Ω I_p φ̇ = M_ψ`, so `G` is skew:
//! `G[x-plane, y-plane] = +G_p`, `G[y-plane, x-plane] = −G_p`, and forward whirl (the orbit turning
//! with the spin) rises with speed.
//!
//! The model keeps the *plane* matrices (2 per node: `w, θ`) of the axisymmetric rotor, `M_p`,
//! `K_p`, `G_p`, shared by both planes, and the supports separately; the full matrices are
//! assembled from them on demand. The plane matrices are stored by band (half-bandwidth 3: a node
//! couples only with its neighbours), so memory grows linearly with the number of elements; the
//! dense global matrices are for small models and tests.

use super::beam::{BeamElement, Mat4};
use super::mesh::Mesh;
use crate::input::{Amb, Bearing, Disk, ModelOptions, RotorSpec, Sensor};
use crate::linalg::band::SymBand;
use faer::Mat;

/// A support placed on a node.
#[derive(Clone, Debug, PartialEq)]
pub struct NodalBearing {
    pub node: usize,
    pub bearing: Bearing,
}

/// Total mass properties of the rotor.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MassProperties {
    pub mass_kg: f64,
    /// Centre of gravity above the bottom end, m.
    pub cg_z_m: f64,
    /// Diametral moment of inertia about the centre of gravity, kg m².
    pub diametral_inertia_kg_m2: f64,
    /// Polar moment of inertia, kg m².
    pub polar_inertia_kg_m2: f64,
}

/// The FE model of a rotor.
#[derive(Clone, Debug)]
pub struct FeModel {
    pub name: String,
    pub options: ModelOptions,
    pub mesh: Mesh,
    pub elements: Vec<BeamElement>,
    /// Disks with the node they sit on.
    pub disks: Vec<(usize, Disk)>,
    pub bearings: Vec<NodalBearing>,
    pub ambs: Vec<(usize, Amb)>,
    pub sensors: Vec<(usize, Sensor)>,
    /// Plane mass matrix (shaft + disks), `2 n_nodes` square, banded.
    pub mp: SymBand,
    /// Plane stiffness matrix of the shaft (no supports), banded.
    pub kp: SymBand,
    /// Plane gyroscopic matrix per unit speed (shaft + disks), symmetric, banded.
    pub gp: SymBand,
}

/// Half-bandwidth of the plane matrices: 2 DOF per node, elements between neighbours.
pub const PLANE_BANDWIDTH: usize = 3;

/// Index of plane coordinate `p` (`2 i` translation, `2 i + 1` rotation of node `i`) in the
/// global vector: x-plane, and y-plane = that + 1.
#[inline]
pub fn x_plane_index(p: usize) -> usize {
    4 * (p / 2) + 2 * (p % 2)
}

impl FeModel {
    /// Meshes and assembles the rotor.
    pub fn new(spec: &RotorSpec) -> Self {
        let mesh = Mesh::new(spec);
        let elements: Vec<BeamElement> = mesh
            .element_section
            .iter()
            .enumerate()
            .map(|(e, &s)| {
                let sec = &spec.sections[s];
                let (z0, z1) = (mesh.nodes[e], mesh.nodes[e + 1]);
                let ((od0, id0), (od1, id1)) = (sec.diameters_at(z0), sec.diameters_at(z1));
                BeamElement {
                    node: e,
                    length: z1 - z0,
                    outer_diameter: od0,
                    inner_diameter: id0,
                    outer_diameter_end: od1,
                    inner_diameter_end: id1,
                    material: spec.materials[sec.material].clone(),
                    options: spec.options,
                }
            })
            .collect();
        let node = |z: f64| mesh.node_at(z).expect("every station is a node (mesh.rs)");
        let disks: Vec<(usize, Disk)> = spec.disks.iter().map(|d| (node(d.z), d.clone())).collect();
        let bearings = spec
            .bearings
            .iter()
            .map(|b| NodalBearing {
                node: node(b.z),
                bearing: b.clone(),
            })
            .collect();
        let ambs = spec.ambs.iter().map(|a| (node(a.z), a.clone())).collect();
        let sensors = spec
            .sensors
            .iter()
            .map(|s| (node(s.z), s.clone()))
            .collect();

        let n = 2 * mesh.nodes.len();
        let band = || SymBand::zeros(n, PLANE_BANDWIDTH);
        let (mut mp, mut kp, mut gp) = (band(), band(), band());
        let add = |dst: &mut SymBand, at: usize, m: &Mat4| {
            for (i, row) in m.iter().enumerate() {
                for (j, &v) in row.iter().enumerate().take(i + 1) {
                    dst.add(at + i, at + j, v);
                }
            }
        };
        for el in &elements {
            add(&mut mp, 2 * el.node, &el.mass_matrix());
            add(&mut kp, 2 * el.node, &el.stiffness());
            add(&mut gp, 2 * el.node, &el.gyroscopic());
        }
        for (i, d) in &disks {
            mp.add(2 * i, 2 * i, d.mass);
            mp.add(2 * i + 1, 2 * i + 1, d.diametral_inertia);
            if spec.options.gyroscopic {
                gp.add(2 * i + 1, 2 * i + 1, d.polar_inertia);
            }
        }
        Self {
            name: spec.name.clone(),
            options: spec.options,
            mesh,
            elements,
            disks,
            bearings,
            ambs,
            sensors,
            mp,
            kp,
            gp,
        }
    }

    pub fn n_nodes(&self) -> usize {
        self.mesh.nodes.len()
    }

    /// Number of global degrees of freedom, `4 n_nodes`.
    pub fn n_dof(&self) -> usize {
        4 * self.n_nodes()
    }

    /// Mass properties from the geometry (elements and disks), not from the matrices.
    pub fn mass_properties(&self) -> MassProperties {
        let mut mass = 0.0;
        let mut moment = 0.0;
        for el in &self.elements {
            let zc = self.mesh.nodes[el.node] + el.mass_centre();
            mass += el.mass();
            moment += el.mass() * zc;
        }
        for (_, d) in &self.disks {
            mass += d.mass;
            moment += d.mass * d.z;
        }
        let cg = moment / mass;
        let (mut jd, mut jp) = (0.0, 0.0);
        for el in &self.elements {
            let zc = self.mesh.nodes[el.node] + el.mass_centre();
            let rot = if self.options.rotary_inertia {
                el.section_inertia()
            } else {
                0.0
            };
            jd += el.mass() * (zc - cg).powi(2) + el.translational_inertia() + rot;
            jp += 2.0 * el.section_inertia();
        }
        for (_, d) in &self.disks {
            jd += d.diametral_inertia + d.mass * (d.z - cg).powi(2);
            jp += d.polar_inertia;
        }
        MassProperties {
            mass_kg: mass,
            cg_z_m: cg,
            diametral_inertia_kg_m2: jd,
            polar_inertia_kg_m2: jp,
        }
    }

    /// True when every support is isotropic (see [`Bearing::is_isotropic`]).
    pub fn is_isotropic(&self) -> bool {
        self.bearings.iter().all(|b| b.bearing.is_isotropic())
    }

    /// Plane stiffness of the supports' isotropic part, `(kxx + kyy) / 2` on each translation.
    pub fn support_plane_stiffness(&self) -> SymBand {
        let mut k = SymBand::zeros(2 * self.n_nodes(), PLANE_BANDWIDTH);
        for b in &self.bearings {
            k.add(
                2 * b.node,
                2 * b.node,
                0.5 * (b.bearing.k[0][0] + b.bearing.k[1][1]),
            );
        }
        k
    }

    /// Plane stiffness of shaft and isotropic supports, `K_p + K_s`.
    pub fn plane_stiffness(&self) -> SymBand {
        let mut k = self.kp.clone();
        k.add_scaled(1.0, &self.support_plane_stiffness());
        k
    }

    fn full_from_plane(&self, p: &SymBand, skew: bool) -> Mat<f64> {
        let n = self.n_dof();
        let mut m = Mat::zeros(n, n);
        for j in 0..p.n() {
            for i in j.saturating_sub(p.kd())..(j + p.kd() + 1).min(p.n()) {
                let v = p.get(i, j);
                if v == 0.0 {
                    continue;
                }
                let (gi, gj) = (x_plane_index(i), x_plane_index(j));
                if skew {
                    m[(gi, gj + 1)] += v;
                    m[(gi + 1, gj)] -= v;
                } else {
                    m[(gi, gj)] += v;
                    m[(gi + 1, gj + 1)] += v;
                }
            }
        }
        m
    }

    fn add_supports(&self, m: &mut Mat<f64>, damping: bool) {
        for b in &self.bearings {
            let c = if damping { &b.bearing.c } else { &b.bearing.k };
            let i = 4 * b.node;
            for r in 0..2 {
                for s in 0..2 {
                    m[(i + r, i + s)] += c[r][s];
                }
            }
        }
    }

    /// Global mass matrix.
    pub fn mass_matrix(&self) -> Mat<f64> {
        self.full_from_plane(&self.mp, false)
    }

    /// Global stiffness matrix, shaft and supports.
    pub fn stiffness_matrix(&self) -> Mat<f64> {
        let mut k = self.full_from_plane(&self.kp, false);
        self.add_supports(&mut k, false);
        k
    }

    /// Global damping matrix (supports).
    pub fn damping_matrix(&self) -> Mat<f64> {
        let mut c = Mat::zeros(self.n_dof(), self.n_dof());
        self.add_supports(&mut c, true);
        c
    }

    /// Global gyroscopic matrix per unit speed (skew-symmetric).
    pub fn gyroscopic_matrix(&self) -> Mat<f64> {
        self.full_from_plane(&self.gp, true)
    }
}
