//! Placement of annotation labels (marker labels) in pixel space, so that labels of nearby
//! markers — typical for critical speeds on a Campbell diagram — do not overlap each other,
//! other markers or the vertical-line labels.

/// An axis-aligned pixel box `(x0, y0, x1, y1)`, `x1`/`y1` exclusive.
pub(crate) type PixelBox = (i32, i32, i32, i32);

fn overlaps(a: &PixelBox, b: &PixelBox) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Top-left corner for a label of `size` next to a point `at`, `gap` pixels away: the first of
/// above-right, below-right, above-left, below-left that lies inside `area` and clear of
/// `taken`; failing that the first one inside `area`, failing that above-right. The chosen
/// box is added to `taken`.
pub(crate) fn place_label(
    at: (i32, i32),
    size: (i32, i32),
    gap: i32,
    area: &PixelBox,
    taken: &mut Vec<PixelBox>,
) -> (i32, i32) {
    let (w, h) = size;
    let candidates = [
        (at.0 + gap, at.1 - gap - h),
        (at.0 + gap, at.1 + gap),
        (at.0 - gap - w, at.1 - gap - h),
        (at.0 - gap - w, at.1 + gap),
    ];
    let boxed = |(x, y): (i32, i32)| (x, y, x + w, y + h);
    let inside = |r: &PixelBox| r.0 >= area.0 && r.1 >= area.1 && r.2 <= area.2 && r.3 <= area.3;
    let free = |r: &PixelBox| !taken.iter().any(|t| overlaps(t, r));
    let best = candidates
        .iter()
        .copied()
        .find(|&c| inside(&boxed(c)) && free(&boxed(c)))
        .or_else(|| candidates.iter().copied().find(|&c| inside(&boxed(c))))
        .unwrap_or(candidates[0]);
    taken.push(boxed(best));
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const AREA: PixelBox = (0, 0, 500, 400);

    #[test]
    fn labels_go_above_right_unless_blocked_or_outside() {
        let mut taken = Vec::new();
        assert_eq!(
            place_label((100, 100), (60, 15), 5, &AREA, &mut taken),
            (105, 80)
        );
        // A close neighbour would collide above-right, so it goes below-right.
        assert_eq!(
            place_label((120, 95), (60, 15), 5, &AREA, &mut taken),
            (125, 100)
        );
        // Near the top-right corner only below-left fits.
        assert_eq!(
            place_label((480, 10), (60, 15), 5, &AREA, &mut taken),
            (415, 15)
        );
        assert_eq!(taken.len(), 3);
        for (i, a) in taken.iter().enumerate() {
            assert!(taken[i + 1..].iter().all(|b| !overlaps(a, b)));
        }
    }

    #[test]
    fn crowded_labels_still_stay_inside() {
        let mut taken = vec![AREA];
        let corner = place_label((10, 200), (60, 15), 5, &AREA, &mut taken);
        assert_eq!(corner, (15, 180));
    }
}
