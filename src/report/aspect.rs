//! Equal scale on both axes ([`super::Panel::equal_scale`]): a metre on x as long as a metre
//! on y, so that an orbit's clearance circle is drawn as a circle.
//!
//! Two steps. Before the layout, the shorter of the two plot ranges is widened about its centre
//! to the shape the panel's plotting area will roughly have ([`widen_to_aspect`]), so the data
//! fills the panel. At drawing time, when the exact pixel size of the plotting area is known,
//! the area is narrowed (centred) until the pixels per unit agree ([`narrowing`]): the aspect is
//! then exact to a pixel whatever the estimate was.

/// `(x, y)` plot ranges with the shorter one widened so that `x span / y span = aspect`
/// (`aspect` = plotting width / height in pixels).
pub(crate) fn widen_to_aspect(
    x: (f64, f64),
    y: (f64, f64),
    aspect: f64,
) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = (x.1 - x.0, y.1 - y.0);
    if !(aspect.is_finite() && aspect > 0.0 && sx > 0.0 && sy > 0.0) {
        return (x, y);
    }
    let widen = |r: (f64, f64), span: f64| {
        let c = 0.5 * (r.0 + r.1);
        (c - 0.5 * span, c + 0.5 * span)
    };
    if sx / sy < aspect {
        (widen(x, sy * aspect), y)
    } else {
        (x, widen(y, sx / aspect))
    }
}

/// Extra pixels to take off the plotting area, `(horizontal, vertical)`, so that a plotting
/// area of `pixels` (width, height) over plot spans `spans` (x, y) has equal pixels per unit.
pub(crate) fn narrowing(pixels: (i32, i32), spans: (f64, f64)) -> (i32, i32) {
    let (w, h) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    let (sx, sy) = spans;
    if !(sx > 0.0 && sy > 0.0 && sx.is_finite() && sy.is_finite()) {
        return (0, 0);
    }
    let per_unit = (w / sx).min(h / sy);
    let cut = |have: f64, need: f64| ((have - need).max(0.0)).round() as i32;
    (cut(w, per_unit * sx), cut(h, per_unit * sy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shorter_range_is_widened_about_its_centre() {
        let (x, y) = widen_to_aspect((-1.0, 1.0), (0.0, 1.0), 1.0);
        assert_eq!((x, y), ((-1.0, 1.0), (-0.5, 1.5)));
        let (x, y) = widen_to_aspect((0.0, 1.0), (-1.0, 1.0), 2.0);
        assert_eq!((x, y), ((-1.5, 2.5), (-1.0, 1.0)));
    }

    #[test]
    fn narrowing_equalises_pixels_per_unit() {
        // 400 × 200 px over 1 × 1: 200 px per unit, so 200 px of width go.
        assert_eq!(narrowing((400, 200), (1.0, 1.0)), (200, 0));
        assert_eq!(narrowing((300, 300), (1.0, 2.0)), (150, 0));
        assert_eq!(narrowing((300, 300), (2.0, 1.0)), (0, 150));
        assert_eq!(narrowing((300, 300), (0.0, 1.0)), (0, 0));
    }
}
