//! Interconnection of several systems by signal names, like python-control's `interconnect`.

use faer::Mat;

use super::algebra::interconnect;
use super::error::{SignalKind, StateSpaceError};
use super::model::StateSpace;
use super::names::merge_names;

/// Global index of a named signal of `kind` across `systems` (offset of its system + local index).
///
/// A name is first looked up verbatim in every system: found once, it resolves; found in several
/// systems, it is [`StateSpaceError::AmbiguousName`]. Otherwise `s<k>.<name>` means `<name>` in
/// `systems[k]`.
fn resolve(systems: &[StateSpace], kind: SignalKind, name: &str) -> Result<usize, StateSpaceError> {
    let names = |sys: &StateSpace| -> usize {
        match kind {
            SignalKind::State => sys.nstates(),
            SignalKind::Input => sys.ninputs(),
            SignalKind::Output => sys.noutputs(),
        }
    };
    let offsets: Vec<usize> = systems
        .iter()
        .scan(0, |acc, sys| {
            let offset = *acc;
            *acc += names(sys);
            Some(offset)
        })
        .collect();
    let hits: Vec<(usize, usize)> = systems
        .iter()
        .enumerate()
        .filter_map(|(k, sys)| sys.index_of(kind, name).ok().map(|i| (k, i)))
        .collect();
    match hits.as_slice() {
        [(k, i)] => return Ok(offsets[*k] + i),
        [] => {}
        _ => {
            return Err(StateSpaceError::AmbiguousName {
                kind,
                name: name.to_string(),
                systems: hits.iter().map(|&(k, _)| k).collect(),
            })
        }
    }
    let qualified = name
        .strip_prefix('s')
        .and_then(|rest| rest.split_once('.'))
        .and_then(|(k, local)| Some((k.parse::<usize>().ok()?, local)))
        .filter(|&(k, _)| k < systems.len());
    match qualified {
        Some((k, local)) => systems[k]
            .index_of(kind, local)
            .map(|i| offsets[k] + i)
            .map_err(|_| StateSpaceError::UnknownName {
                kind,
                name: name.to_string(),
            }),
        None => Err(StateSpaceError::UnknownName {
            kind,
            name: name.to_string(),
        }),
    }
}

/// Interconnects `systems` by names and returns the closed system from `external_inputs` to
/// `external_outputs`.
///
/// The systems are first appended (block diagonal; states, inputs, outputs in system order).
/// Each connection `(from, to)` adds output `from` to input `to`; a leading `-` on `from`
/// (`"-y"`) subtracts it. An input may receive several outputs (they are summed) and an output
/// may feed several inputs. Each external input drives the named subsystem input (added to any
/// connections into it); inputs neither connected nor external are held at zero. With
/// `u = K y + E w` the result is (see the algebra module):
///
/// ```text
/// y = (I − D K)⁻¹ (C x + D E w),  ẋ = A x + B (K y + E w)
/// ```
///
/// Names are resolved across the systems: a name found in exactly one system is used as is, one
/// found in several is [`StateSpaceError::AmbiguousName`] and must be qualified as `s<k>.<name>`
/// (system index `k`). The result's inputs and outputs carry the names as written in
/// `external_inputs` / `external_outputs` (which must therefore be distinct).
///
/// Errors: unknown or ambiguous names, sample-time mismatch, and
/// [`StateSpaceError::AlgebraicLoop`] if `I − D K` is singular.
pub fn connect(
    systems: &[StateSpace],
    connections: &[(&str, &str)],
    external_inputs: &[&str],
    external_outputs: &[&str],
) -> Result<StateSpace, StateSpaceError> {
    let Some((first, rest)) = systems.split_first() else {
        return Err(StateSpaceError::NoSystems);
    };
    let appended = rest
        .iter()
        .try_fold(first.clone(), |acc, sys| acc.append(sys))?;
    let states: Vec<&[String]> = systems.iter().map(|s| s.states()).collect();
    let (m, p) = (appended.ninputs(), appended.noutputs());

    let mut k = Mat::<f64>::zeros(m, p);
    for &(from, to) in connections {
        let (sign, from_index) = match resolve(systems, SignalKind::Output, from) {
            Ok(j) => (1.0, j),
            Err(err) => match from.strip_prefix('-') {
                Some(stripped) => (-1.0, resolve(systems, SignalKind::Output, stripped)?),
                None => return Err(err),
            },
        };
        let to_index = resolve(systems, SignalKind::Input, to)?;
        k[(to_index, from_index)] += sign;
    }
    let mut e = Mat::<f64>::zeros(m, external_inputs.len());
    for (col, name) in external_inputs.iter().enumerate() {
        e[(resolve(systems, SignalKind::Input, name)?, col)] = 1.0;
    }
    let mut s = Mat::<f64>::zeros(external_outputs.len(), p);
    for (row, name) in external_outputs.iter().enumerate() {
        s[(row, resolve(systems, SignalKind::Output, name)?)] = 1.0;
    }
    let closed = interconnect(
        &appended,
        k.as_ref(),
        e.as_ref(),
        s.as_ref(),
        external_inputs.iter().map(|s| s.to_string()).collect(),
        external_outputs.iter().map(|s| s.to_string()).collect(),
    )?;
    closed.with_state_names(&merge_names(SignalKind::State, &states))
}
