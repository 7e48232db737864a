//! Number formatting shared by tick labels, CSV files and terminal tables.

/// Shortest text that parses back to exactly `v` (Rust's shortest round-trip digits), in
/// scientific notation outside `1e-4 ≤ |v| < 1e15` so that no number becomes a long string of
/// zeros. NaN and infinities are written `NaN`, `inf`, `-inf`.
pub fn full_precision(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `v` rounded to `sig` significant digits, in the shortest form (`0.02`, `500`, `2e-6`);
/// scientific notation outside `1e-3 ≤ |v| < 1e6`.
pub fn format_significant(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let rounded: f64 = format!("{:.*e}", sig.saturating_sub(1), v)
        .parse()
        .unwrap_or(v);
    if (1e-3..1e6).contains(&rounded.abs()) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_precision_round_trips_and_stays_short() {
        for v in [
            0.1 + 0.2,
            1e300,
            -2.5e-310,
            123456.789,
            1.0 / 3.0,
            -0.0,
            7e14,
            1e15,
        ] {
            let s = full_precision(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(full_precision(1e300), "1e300");
        assert_eq!(full_precision(2.5), "2.5");
        assert_eq!(full_precision(f64::NAN), "NaN");
    }

    #[test]
    fn significant_formatting() {
        assert_eq!(format_significant(0.0200001, 3), "0.02");
        assert_eq!(format_significant(2e-6, 3), "2e-6");
        assert_eq!(format_significant(123456.0, 3), "123000");
        assert_eq!(format_significant(-1234.5678, 6), "-1234.57");
    }
}
