//! The sizes the tool accepts, each where the size is derived from the input: beyond them the
//! work or memory would exceed a workstation's (or the value is not physical), and the input is
//! refused with the key, the size it implies and the limit, instead of an allocation failure.

/// The highest order of a `transfer` or `statespace` controller: each axis's law adds this many
/// states to every closed loop, whose dense eigen-solves cost `O(n³)` at each design speed.
pub const MAX_CONTROLLER_ORDER: usize = 100;

/// The largest root (pole or zero) a `transfer` controller may have, rad/s (16 GHz): beyond it
/// the companion matrices' entries and their products in the closed loop overflow.
pub const MAX_ROOT_RAD_S: f64 = 1e11;

/// The most `[erom] stations`: the EROM's matrices are `4 s × 4 s` for `s` stations, identified
/// by dense least squares.
pub const MAX_EROM_STATIONS: usize = 500;

/// The highest DSP sample rate, Hz: AMB controllers sample at 1 to 100 kHz, and the sampled-data
/// analyses converge to the analog loop well below this rate; a simulation's length is bounded
/// separately, by [`MAX_SIMULATION_STEPS`].
pub const MAX_SAMPLE_RATE_HZ: f64 = 1e8;

/// The sample rate of the digital controller where the rotor file gives none, Hz (a common rate
/// of AMB controller boards; the same for the design, the simulation and the export).
pub const DEFAULT_SAMPLE_RATE_HZ: f64 = 10_000.0;

/// Why a DSP sample rate of `fs` Hz is refused, None when it is within
/// [`MAX_SAMPLE_RATE_HZ`] (the rotor file's `controller.chain.sample_rate_hz` and the
/// `--sample-rate` flags share it).
pub fn sample_rate_beyond_limit(fs: f64) -> Option<String> {
    (fs > MAX_SAMPLE_RATE_HZ).then(|| {
        format!(
            "{fs:e} Hz is {fs:e} DSP steps a simulated second, above the limit of \
             {MAX_SAMPLE_RATE_HZ:e} Hz (AMB controllers sample at 1 to 100 kHz)"
        )
    })
}

/// The most DSP samples of one loop delay (`controller.chain.delay_s` at the sample rate): each
/// whole sample is one register state per AMB axis in every sampled loop; an AMB loop's delay is
/// a few samples (conversion and computation), so a longer one is a unit typed wrong (ms as s).
pub const MAX_DELAY_SAMPLES: f64 = 1000.0;

/// Why a loop delay of `delay_s` at `fs` Hz is refused, None when it is within
/// [`MAX_DELAY_SAMPLES`].
pub fn delay_beyond_limit(delay_s: f64, fs: f64) -> Option<String> {
    let samples = delay_s * fs;
    (samples > MAX_DELAY_SAMPLES).then(|| {
        format!(
            "{delay_s} s at the {fs} Hz sample rate is {samples:e} samples of delay, above the \
             limit of {MAX_DELAY_SAMPLES} (an AMB loop's delay is a few samples, microseconds: is \
             it in ms?)"
        )
    })
}

/// The most steps of one time simulation (every step is one DSP sample): ten million steps of
/// the recorded signals are about a gigabyte.
pub const MAX_SIMULATION_STEPS: f64 = 1e7;

/// The highest spin speed of a speed range, Hz (60 million rpm).
pub const MAX_SPEED_HZ: f64 = 1e6;

/// The most speeds of one speed range.
pub const MAX_SPEED_COUNT: usize = 100_000;

/// Why a simulation's length is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationSizeError {
    /// The duration is not a positive number of seconds.
    #[error("the simulated duration must be a positive number of seconds, got {0}")]
    Duration(f64),
    /// `duration_s × sample_rate_hz` steps exceed [`MAX_SIMULATION_STEPS`].
    #[error(
        "a {duration_s} s simulation at a {sample_rate_hz} Hz sample rate is {steps:e} steps, \
         more than the limit of {limit:e}: shorten the duration (--duration, [runup]) or lower \
         the sample rate (--sample-rate, controller.chain.sample_rate_hz)"
    )]
    TooManySteps {
        duration_s: f64,
        sample_rate_hz: f64,
        steps: f64,
        limit: f64,
    },
}

/// The number of steps of a simulation of `duration_s` at `sample_rate_hz`, refused (naming
/// both, the steps they imply and the limit) above [`MAX_SIMULATION_STEPS`].
pub fn simulation_steps(
    duration_s: f64,
    sample_rate_hz: f64,
) -> Result<usize, SimulationSizeError> {
    let steps = (duration_s * sample_rate_hz).round();
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(SimulationSizeError::Duration(duration_s));
    }
    if !(steps.is_finite() && steps <= MAX_SIMULATION_STEPS) {
        return Err(SimulationSizeError::TooManySteps {
            duration_s,
            sample_rate_hz,
            steps,
            limit: MAX_SIMULATION_STEPS,
        });
    }
    Ok(steps as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simulation_size_is_refused_with_both_inputs_and_the_limit() {
        assert_eq!(simulation_steps(1.0, 1e4), Ok(10_000));
        let e = simulation_steps(1e9, 1e4).unwrap_err().to_string();
        assert!(
            e.contains("1000000000 s") && e.contains("1e13") && e.contains("1e7"),
            "{e}"
        );
        assert!(simulation_steps(f64::INFINITY, 1e4).is_err());
        assert!(simulation_steps(1.0, f64::INFINITY).is_err());
    }
}
