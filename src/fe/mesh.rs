//! Node placement: nodes at every section boundary, `elements` equal elements per section, and a
//! node at every station (disk, bearing, AMB, sensor, EROM element). A station that falls close
//! to an interior element boundary (within 30 % of the element length) moves that boundary onto
//! itself instead of cutting a sliver element.

use crate::input::RotorSpec;

/// A mesh: node positions and, per element, the shaft section it belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub nodes: Vec<f64>,
    /// Section index of element `e`, between nodes `e` and `e + 1`.
    pub element_section: Vec<usize>,
}

impl Mesh {
    pub fn new(spec: &RotorSpec) -> Self {
        let length = spec.length();
        let tol = 1e-9 * length;
        let stations = spec.stations();
        let mut nodes = Vec::new();
        let mut element_section = Vec::new();
        for (s, sec) in spec.sections.iter().enumerate() {
            let h = sec.length / sec.elements as f64;
            let mut pts: Vec<f64> = (0..=sec.elements)
                .map(|k| sec.z_start + k as f64 * h)
                .collect();
            let last = pts.len() - 1;
            pts[last] = sec.z_end();
            let mut inside: Vec<f64> = stations
                .iter()
                .copied()
                .filter(|&z| z > sec.z_start + tol && z < sec.z_end() - tol)
                .collect();
            inside.sort_by(f64::total_cmp);
            inside.dedup_by(|a, b| (*a - *b).abs() <= tol);
            let mut moved = vec![false; pts.len()];
            let mut extra = Vec::new();
            for z in inside {
                let k = ((z - sec.z_start) / h).round() as usize;
                let k = k.min(last);
                if (pts[k] - z).abs() <= tol {
                    continue;
                }
                if k > 0 && k < last && !moved[k] && (pts[k] - z).abs() < 0.3 * h {
                    pts[k] = z;
                    moved[k] = true;
                } else {
                    extra.push(z);
                }
            }
            pts.extend(extra);
            pts.sort_by(f64::total_cmp);
            pts.dedup_by(|a, b| (*a - *b).abs() <= tol);
            if !nodes.is_empty() {
                pts.remove(0);
            }
            nodes.extend(pts);
            while element_section.len() + 1 < nodes.len() {
                element_section.push(s);
            }
        }
        Self {
            nodes,
            element_section,
        }
    }

    /// The node at `z` (to 1e-9 of the rotor length), if any.
    pub fn node_at(&self, z: f64) -> Option<usize> {
        let length = self.nodes.last().copied().unwrap_or(0.0);
        let tol = 1e-9 * length.max(1e-300);
        self.nodes.iter().position(|&n| (n - z).abs() <= tol)
    }
}

impl Mesh {
    /// Weights of the plane coordinates (`2 i` translation, `2 i + 1` rotation of node `i`) that
    /// give the translation at `z`: the nodal value on a node, else the cubic Hermite interpolation
    /// `w(ξ) = N₁ w₁ + N₂ h θ₁ + N₃ w₂ + N₄ h θ₂` of the element holding `z`
    /// (`N₁ = 1 − 3ξ² + 2ξ³`, `N₂ = ξ − 2ξ² + ξ³`, `N₃ = 3ξ² − 2ξ³`, `N₄ = ξ³ − ξ²`).
    /// None outside the rotor.
    pub fn translation_weights(&self, z: f64) -> Option<Vec<(usize, f64)>> {
        if let Some(i) = self.node_at(z) {
            return Some(vec![(2 * i, 1.0)]);
        }
        let e = self.nodes.windows(2).position(|w| z > w[0] && z < w[1])?;
        let h = self.nodes[e + 1] - self.nodes[e];
        let x = (z - self.nodes[e]) / h;
        let (x2, x3) = (x * x, x * x * x);
        Some(vec![
            (2 * e, 1.0 - 3.0 * x2 + 2.0 * x3),
            (2 * e + 1, h * (x - 2.0 * x2 + x3)),
            (2 * e + 2, 3.0 * x2 - 2.0 * x3),
            (2 * e + 3, h * (x3 - x2)),
        ])
    }
}
