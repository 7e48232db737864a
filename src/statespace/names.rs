//! Signal names: defaults, validation, and the names of combined systems.

use super::error::{SignalKind, StateSpaceError};

/// `prefix0, prefix1, …`.
pub(crate) fn default_names(prefix: &str, count: usize) -> Vec<String> {
    (0..count).map(|i| format!("{prefix}{i}")).collect()
}

fn default_prefix(kind: SignalKind) -> &'static str {
    match kind {
        SignalKind::State => "x",
        SignalKind::Input => "u",
        SignalKind::Output => "y",
    }
}

/// Names of a combined system: the concatenation if it is unique, else every name prefixed with
/// its system index (`s0.x0`, `s1.x0`, …), else (if even that collides) default names.
pub(crate) fn merge_names(kind: SignalKind, lists: &[&[String]]) -> Vec<String> {
    let plain: Vec<String> = lists.iter().flat_map(|l| l.iter().cloned()).collect();
    if names_unique(&plain) {
        return plain;
    }
    let prefixed: Vec<String> = lists
        .iter()
        .enumerate()
        .flat_map(|(k, l)| l.iter().map(move |name| format!("s{k}.{name}")))
        .collect();
    if names_unique(&prefixed) {
        prefixed
    } else {
        default_names(default_prefix(kind), plain.len())
    }
}

fn names_unique(names: &[String]) -> bool {
    let mut sorted: Vec<&String> = names.iter().collect();
    sorted.sort();
    sorted.windows(2).all(|w| w[0] != w[1])
}

pub(crate) fn check_names(
    kind: SignalKind,
    names: &[String],
    want: usize,
) -> Result<(), StateSpaceError> {
    if names.len() != want {
        return Err(StateSpaceError::NameCount {
            kind,
            got: names.len(),
            want,
        });
    }
    let mut sorted: Vec<&String> = names.iter().collect();
    sorted.sort();
    if let Some(empty) = sorted.first().filter(|s| s.is_empty()) {
        return Err(StateSpaceError::BadName {
            kind,
            name: (*empty).clone(),
        });
    }
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(StateSpaceError::BadName {
            kind,
            name: w[0].clone(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merged_names_are_prefixed_only_on_collision() {
        let a = default_names("x", 2);
        let b = vec!["z".to_string()];
        assert_eq!(merge_names(SignalKind::State, &[&a, &b]), ["x0", "x1", "z"]);
        assert_eq!(
            merge_names(SignalKind::State, &[&a, &a]),
            ["s0.x0", "s0.x1", "s1.x0", "s1.x1"]
        );
    }
}
