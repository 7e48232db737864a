//! The caption of the response at rest on the paper's rotor: the paper's Fig. 4 reading
//! (`ambrotor::study::PAPER_FIG4_PEAKS`) beside what the three models of the rotor at hand
//! show, every number from its design ([`RestResponseReading`]).

use ambrotor::study::{RestResponseReading, Study, PAPER_FIG4_PEAKS};

/// The caption, or None when the design has no reading (no two rigid modes, no fit).
pub(super) fn paper_rest_caption(study: &Study, speeds_hz: &[f64]) -> Option<String> {
    let r = study.rest_response_reading(speeds_hz).ok()??;
    let (&[f0, f1, ..], &[z0, z1, ..]) = (&r.rigid_modes_hz[..], &r.rigid_damping_ratios[..])
    else {
        return None;
    };
    let paper = |k: usize| format!("{:.0}", PAPER_FIG4_PEAKS[k].0);
    let springs = r.springs_elastic_peak_hz.map_or(String::new(), |p| {
        format!(
            ", and its 1st elastic peak is the free-free {:.1} Hz mode stiffened by the supports to about {p:.0} Hz, which the paper names by its free-free value, \"around {} Hz\" (Fig. 2)",
            r.free_free_elastic_hz,
            paper(2)
        )
    });
    let near = |peaks: &[f64]| RestResponseReading::peak_near(peaks, f0);
    let loop_damped = match near(&r.loop_damped_peaks_hz) {
        None => format!("no peak at the {f0:.0} Hz mode"),
        Some(p) => format!("a peak at {p:.1} Hz"),
    };
    let why = match near(&r.closed_loop_peaks_hz) {
        None => format!(
            " So the closed loop's missing {f0:.0} Hz peak is its damping, not a reading of the plot: the controller's phase at {f0:.0} Hz ({:.0}°) damps the parallel mode to ζ ≈ {z0:.2}, and a parallel-mode peak needs much lighter damping (tests/suite/paper_fig4.rs); below it the closed loop's response is its static compliance 1/(k_i K − k_s), the controller's gain at rest being about 1/{:.0} of its gain at {f0:.0} Hz.",
            r.phase_at_lowest_rigid_deg,
            1.0 / r.static_to_rigid_gain
        ),
        Some(p) => format!(" The closed loop peaks at {p:.1} Hz near its parallel mode."),
    };
    Some(format!(
        "Frequency response at rest, disturbance force at the first AMB to the displacement at the first sensor. The paper (§4.1, before its controller of §5) names peaks at the rigid modes ({} and {} Hz) and the elastic modes ({} and {} Hz). Three models: (1) the closed loop with the PID (solid); (2) the Fig. 4-5 model (orange dashed): the rotor on springs at the AMBs, acting on the displacement at their sensors as the loop does, whose stiffnesses put its rigid modes at the loop's {f0:.1} and {f1:.1} Hz, lightly damped (the EROM's modal damping ratio; the paper table below compares its peaks with Fig. 4){springs}; (3) the same supports fitted with the loop's own rigid damping (ζ {z0:.2} and {z1:.3}, green dashed): {loop_damped}.{why} The fitted coefficients: ambrotor design (equivalent_bearings in design.json). The closed-loop modes at rest are listed below the figure.",
        paper(0),
        paper(1),
        paper(2),
        paper(3)
    ))
}
