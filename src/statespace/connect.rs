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
        .filter_map(|(k, sys)| {
            let i = sys.names(kind).iter().position(|s| s == name)?;
            Some((k, i))
        })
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
    let states: Vec<&[String]> = systems.iter().map(|s| s.states()).collect();
    let appended = append_all(first, rest, merge_names(SignalKind::State, &states))?;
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
    interconnect(
        &appended,
        k.as_ref(),
        e.as_ref(),
        s.as_ref(),
        external_inputs.iter().map(|s| s.to_string()).collect(),
        external_outputs.iter().map(|s| s.to_string()).collect(),
    )
}

/// `first` and `rest` side by side in one pass: the matrices and sample time of repeated
/// [`StateSpace::append`], with the given state names and default input and output names (the
/// interconnection names its own inputs and outputs).
fn append_all(
    first: &StateSpace,
    rest: &[StateSpace],
    states: Vec<String>,
) -> Result<StateSpace, StateSpaceError> {
    let mut dt = first.dt();
    let mut stateless = first.is_static();
    for sys in rest {
        dt = match (stateless, sys.is_static()) {
            (true, _) => sys.dt(),
            (_, true) => dt,
            _ if dt == sys.dt() => dt,
            _ => return Err(StateSpaceError::SampleTimeMismatch(dt, sys.dt())),
        };
        stateless &= sys.is_static();
    }
    let all = || std::iter::once(first).chain(rest.iter());
    let (n, m, p) = all().fold((0, 0, 0), |(n, m, p), s| {
        (n + s.nstates(), m + s.ninputs(), p + s.noutputs())
    });
    let (mut a, mut b) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, m));
    let (mut c, mut d) = (Mat::<f64>::zeros(p, n), Mat::<f64>::zeros(p, m));
    let (mut i, mut j, mut k) = (0, 0, 0);
    for s in all() {
        let (ns, ms, ps) = (s.nstates(), s.ninputs(), s.noutputs());
        a.as_mut().submatrix_mut(i, i, ns, ns).copy_from(s.a());
        b.as_mut().submatrix_mut(i, j, ns, ms).copy_from(s.b());
        c.as_mut().submatrix_mut(k, i, ps, ns).copy_from(s.c());
        d.as_mut().submatrix_mut(k, j, ps, ms).copy_from(s.d());
        (i, j, k) = (i + ns, j + ms, k + ps);
    }
    let named = |prefix: &str, count: usize| (0..count).map(|q| format!("{prefix}{q}")).collect();
    StateSpace::from_parts([a, b, c, d], [states, named("u", m), named("y", p)], dt)
}
