//! The rotor file read by the library's own TOML reader, meshed by the peers' rule
//! (`bench/peers/common.py`): nodes at every section boundary, every element boundary (sections
//! split into `elements` equal elements) and every disk/bearing `z`, nodes closer than 1e-9 m
//! merged.
//!
//! The library's mesh (`ambrotor::fe::Mesh`) differs from that rule in one respect: a station close
//! to an interior element boundary moves the boundary instead of splitting the element. When the
//! two meshes differ, the shaft is re-sectioned here into one section per element of the peers'
//! mesh (so every node is a section boundary and the library's mesh is exactly the peers' one);
//! for the bench models (stations on element boundaries) nothing changes.

use ambrotor::fe::{FeModel, Mesh};
use ambrotor::input::{RotorSpec, ShaftSection};
use anyhow::{bail, Context, Result};

/// Nodes closer than this (m) are merged (the peers' `NODE_TOL`).
const NODE_TOL: f64 = 1e-9;

/// The node positions of the peers' mesh rule.
pub fn peer_nodes(spec: &RotorSpec) -> Vec<f64> {
    let mut cand = vec![0.0];
    for s in &spec.sections {
        for k in 1..=s.elements {
            cand.push(s.z_start + s.length * k as f64 / s.elements as f64);
        }
    }
    cand.extend(spec.disks.iter().map(|d| d.z));
    cand.extend(spec.bearings.iter().map(|b| b.z));
    cand.sort_by(f64::total_cmp);
    let mut nodes: Vec<f64> = Vec::new();
    for c in cand {
        if nodes.last().is_none_or(|&last| c - last > NODE_TOL) {
            nodes.push(c);
        }
    }
    nodes
}

fn same_nodes(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= NODE_TOL)
}

/// Reads `path` and returns the spec, meshed by the peers' rule, and whether it was re-sectioned.
pub fn load(path: &str) -> Result<(RotorSpec, bool)> {
    let mut spec = ambrotor::input::load(path).with_context(|| format!("reading {path}"))?;
    if !spec.ambs.is_empty() || !spec.sensors.is_empty() || spec.erom.stations.is_some() {
        // Those add library nodes that the peers do not have.
        bail!("{path}: AMBs, sensors and EROM stations are not part of the bench models");
    }
    let want = peer_nodes(&spec);
    if same_nodes(&Mesh::new(&spec).nodes, &want) {
        return Ok((spec, false));
    }
    let mut sections = Vec::with_capacity(want.len() - 1);
    for w in want.windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        let sec = spec
            .sections
            .iter()
            .find(|s| s.z_start - NODE_TOL <= mid && mid <= s.z_end() + NODE_TOL)
            .context("an element outside every shaft section")?;
        sections.push(ShaftSection {
            z_start: w[0],
            length: w[1] - w[0],
            elements: 1,
            ..sec.clone()
        });
    }
    spec.sections = sections;
    let got = Mesh::new(&spec).nodes;
    if !same_nodes(&got, &want) {
        bail!(
            "{path}: cannot reproduce the peers' mesh ({} nodes, library {})",
            want.len(),
            got.len()
        );
    }
    Ok((spec, true))
}

/// The node at `z` (within 1e-6 m), as the peers' `node_at`.
pub fn node_at(model: &FeModel, z: f64) -> Result<usize> {
    let (i, d) = model
        .mesh
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (i, (n - z).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .context("a mesh without nodes")?;
    if d > 1e-6 {
        bail!("no node at z={z} (nearest {})", model.mesh.nodes[i]);
    }
    Ok(i)
}
