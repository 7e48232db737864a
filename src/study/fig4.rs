//! What the frequency response at rest (the paper's Fig. 4) shows on the rotor at hand, as the
//! numbers its caption states: the closed loop's rigid modes and their damping, the first
//! free-free elastic mode and where the rotor on the equivalent springs puts it, and the
//! controller's phase lead and gain at the lowest rigid mode against its gain at rest
//! (`|C(0)|`: the loop's static stiffness `k_i |C(0)| − k_s`).

use super::equivalent::{EquivalentFit, EquivalentSets};
use crate::closedloop::equivalent::peaks_hz;
use crate::closedloop::{Design, DesignError, ResponseKind};
use crate::erom::Erom;
use serde::Serialize;
use std::f64::consts::PI;

/// The numbers of the rest response's caption, from the design of the rotor at hand.
#[derive(Clone, Debug, Serialize)]
pub struct RestResponseReading {
    /// The closed loop's rigid modes at rest with the PID, lowest first, Hz.
    pub rigid_modes_hz: Vec<f64>,
    /// Their damping ratios in the loop (the equivalent spring-dampers' fit).
    pub rigid_damping_ratios: Vec<f64>,
    /// The first free-free elastic mode at rest (the EROM's, equal to the FE's), Hz.
    pub free_free_elastic_hz: f64,
    /// The springs model's first response peak above the rigid modes (its first elastic mode
    /// on the supports), Hz; None without a fit.
    pub springs_elastic_peak_hz: Option<f64>,
    /// The response peaks at rest of the springs fitted with the loop's own damping, Hz.
    pub loop_damped_peaks_hz: Vec<f64>,
    /// The closed loop's response peaks at rest with the PID, Hz.
    pub closed_loop_peaks_hz: Vec<f64>,
    /// The controller's phase at the lowest rigid mode, degrees (lead positive).
    pub phase_at_lowest_rigid_deg: f64,
    /// `|C(0)| / |C(j 2π f)|` at the lowest rigid mode `f`.
    pub static_to_rigid_gain: f64,
}

impl RestResponseReading {
    /// A peak within 20 % of `f_hz` among `peaks_hz`.
    pub fn peak_near(peaks_hz: &[f64], f_hz: f64) -> Option<f64> {
        peaks_hz
            .iter()
            .copied()
            .find(|&p| (p / f_hz - 1.0).abs() < 0.2)
    }

    /// The reading of design `d` on the EROM `erom` with its equivalent bearings `eq`; None
    /// without two rigid modes or a retained elastic mode.
    pub fn new(
        d: &Design,
        erom: &Erom,
        eq: &EquivalentSets,
    ) -> Result<Option<RestResponseReading>, DesignError> {
        let (Some(&lowest), Some(mode)) = (d.analyses.rigid_modes_hz.first(), erom.modes.first())
        else {
            return Ok(None);
        };
        let EquivalentFit::Fitted { bearings, .. } = &eq.loop_damping else {
            return Ok(None);
        };
        let top = d
            .analyses
            .rigid_modes_hz
            .iter()
            .copied()
            .fold(0.0, f64::max);
        let springs_elastic_peak_hz = eq
            .light_damping
            .response(0.0)
            .and_then(|r| r.peaks_hz.iter().copied().find(|&f| f > 1.2 * top));
        let controller = match d.synthesis.loops.first() {
            Some(l) => l.controller()?,
            None => return Ok(None),
        };
        let closed_loop_peaks_hz = d
            .analyses
            .responses
            .iter()
            .find(|r| r.speed_hz == 0.0 && r.kind == ResponseKind::Reference)
            .map(|r| peaks_hz(&r.frequency_hz, &r.pid))
            .unwrap_or_default();
        let loop_damped_peaks_hz = eq
            .loop_damping
            .response(0.0)
            .map(|r| r.peaks_hz.clone())
            .unwrap_or_default();
        let h = controller.freqresp(&[0.0, 2.0 * PI * lowest])?.siso(0, 0);
        Ok(Some(RestResponseReading {
            rigid_modes_hz: d.analyses.rigid_modes_hz.clone(),
            rigid_damping_ratios: bearings
                .rigid_modes
                .iter()
                .map(|m| m.damping_ratio)
                .collect(),
            free_free_elastic_hz: mode.omega_rad_s / (2.0 * PI),
            springs_elastic_peak_hz,
            loop_damped_peaks_hz,
            closed_loop_peaks_hz,
            phase_at_lowest_rigid_deg: h[1].arg().to_degrees(),
            static_to_rigid_gain: h[0].norm() / h[1].norm(),
        }))
    }
}
