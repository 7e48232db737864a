//! The rigid modes of the PID loop by their shape: the closed-loop modes at rest whose kinetic
//! energy the EROM's reference body carries (its modal participation), not the lowest two by
//! rank, and the band of them the LQ and the Kalman filter must leave alone.

use super::{DesignError, Designer};
use crate::closedloop::analysis::{distinct, ClosedLoopMode};
use crate::closedloop::augmented::Augmented;
use crate::linalg::balance::balanced_eigen;
use faer::c64;
use std::f64::consts::PI;

/// A closed-loop mode is rigid when the reference body carries more than this share of its
/// kinetic energy ([`Designer::rigid_shaped`]).
pub const RIGID_SHARE: f64 = 0.5;
impl Designer<'_> {
    /// The two lowest closed-loop rigid modes of the PID loop at rest (`aug0`, the augmented
    /// system at rest; rigid by shape, [`Designer::rigid_shaped`]), Hz, and the band of the
    /// rigid modes `[rigid_band[0] × lowest, rigid_band[1] × highest]` the LQ and LQG must
    /// leave alone. An overdamped rigid mode has no frequency and is not among them, nor is a
    /// mode above [`Designer::rigid_ceiling_hz`].
    pub fn rigid_band(&self, aug0: &Augmented) -> Result<(Vec<f64>, [f64; 2]), DesignError> {
        let floor = 0.25 * self.spec.controller.pid.rigid_targets_hz[0];
        let ceiling = self.rigid_ceiling_hz();
        let rigid_modes_hz: Vec<f64> = distinct(&self.rigid_shaped(aug0)?)
            .iter()
            .filter(|m| m.frequency_hz > floor && m.frequency_hz <= ceiling)
            .take(2)
            .map(|m| m.frequency_hz)
            .collect();
        let band = [
            self.options.rigid_band[0] * rigid_modes_hz.first().copied().unwrap_or(0.0),
            self.options.rigid_band[1] * rigid_modes_hz.last().copied().unwrap_or(0.0),
        ];
        Ok((rigid_modes_hz, band))
    }

    /// The highest frequency a rigid mode of the rotor on its bearings can have, Hz: adding the
    /// two bearings' springs of one plane to the free-free rotor (rank two) raises its `k`-th
    /// frequency to at most its `(k + 2)`-th (Rayleigh's interlacing), so the two rigid modes
    /// lie at or below the design model's second elastic free-free mode (its first, when it
    /// keeps one; no bound without elastic modes). A mode above it that the reduced model's
    /// coordinates call rigid (a pole of the bearings' stiff high-frequency gain on the
    /// truncated rotor) is no rigid mode of the rotor.
    pub fn rigid_ceiling_hz(&self) -> f64 {
        let mut w: Vec<f64> = self.elastic.iter().map(|e| e.1).collect();
        w.sort_by(f64::total_cmp);
        w.get(1)
            .or(w.first())
            .map_or(f64::INFINITY, |w| w / (2.0 * PI))
    }

    /// The oscillating closed-loop modes of PID alone on the design model `aug` whose shape is
    /// rigid, lowest first: with the eigenvector's displacements `q` of each plane
    /// (`x_A, φ_A, q_1..q_n`) and the plane mass matrix `M_p` of the EROM, the reference body's
    /// share `Re(q_Aᴴ M_AA q_A) / Re(qᴴ M_p q)` of the kinetic energy exceeds
    /// [`RIGID_SHARE`] (the modal participation of the rigid-body coordinates; the elastic
    /// coordinates are the free-free modes, mass-orthogonal to the rigid motion).
    pub fn rigid_shaped(&self, aug: &Augmented) -> Result<Vec<ClosedLoopMode>, DesignError> {
        let (ev, v) =
            balanced_eigen(aug.closed(None).as_ref()).map_err(|source| DesignError::Eigen {
                of: "the PID loop",
                source,
            })?;
        let m = &self.lin.plane[0];
        let p = m.nrows();
        let mut out = Vec::new();
        for (k, l) in ev.iter().enumerate() {
            if l.im <= 1e-9 * l.norm() {
                continue;
            }
            let (mut rigid, mut total) = (0.0, 0.0);
            for plane in 0..2 {
                let q: Vec<c64> = (0..p)
                    .map(|i| v[(aug.plant_states[plane * p + i], k)])
                    .collect();
                for a in 0..p {
                    for b in 0..p {
                        let e = (q[a].conj() * q[b]).re * m[(a, b)];
                        total += e;
                        if a < 2 && b < 2 {
                            rigid += e;
                        }
                    }
                }
            }
            if total > 0.0 && rigid > RIGID_SHARE * total {
                out.push(ClosedLoopMode {
                    frequency_hz: l.im / (2.0 * PI),
                    damping_ratio: -l.re / l.norm(),
                });
            }
        }
        out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        Ok(out)
    }
}
