//! Places short labels beside the markers they name, in pixels, so that no two labels overlap
//! and none covers a marker: each label tries positions around its marker, nearest first, and
//! takes the first that is free (a leader line joins a label set away from its marker).

/// A label's box: left, top, width, height, in pixels.
pub type Rect = (i32, i32, i32, i32);

fn overlap(a: Rect, b: Rect) -> bool {
    a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3
}

/// The boxes of labels of sizes `sizes` for markers at `anchors` (radius `r`), inside `bounds`
/// where they fit: the first free position on rings of growing distance around each marker.
/// Every box is clear of every other box and of every marker's square.
pub fn place(anchors: &[(i32, i32)], sizes: &[(i32, i32)], r: i32, bounds: Rect) -> Vec<Rect> {
    let markers: Vec<Rect> = anchors.iter().map(|&(x, y)| (x - r, y - r, 2 * r + 1, 2 * r + 1)).collect();
    let mut placed: Vec<Rect> = Vec::with_capacity(anchors.len());
    for (&(x, y), &(w, h)) in anchors.iter().zip(sizes) {
        let free =
            |b: Rect| !placed.iter().any(|&p| overlap(p, b)) && !markers.iter().any(|&m| overlap(m, b));
        let inside = |b: Rect| {
            b.0 >= bounds.0
                && b.1 >= bounds.1
                && b.0 + b.2 <= bounds.0 + bounds.2
                && b.1 + b.3 <= bounds.1 + bounds.3
        };
        let mut chosen = None;
        'rings: for ring in 0..40 {
            let d = r + 2 + ring * 4;
            // Right, above, left, below, then the corners.
            let spots = [
                (x + d, y - h / 2),
                (x - w / 2, y - d - h),
                (x - d - w, y - h / 2),
                (x - w / 2, y + d),
                (x + d, y - d - h),
                (x - d - w, y - d - h),
                (x - d - w, y + d),
                (x + d, y + d),
            ];
            for (left, top) in spots {
                let b = (left, top, w, h);
                if inside(b) && free(b) {
                    chosen = Some(b);
                    break 'rings;
                }
            }
        }
        // Nowhere free within the rings: the last spot outside everything placed so far, to the
        // right beyond the rightmost box (still no overlap; it may leave the bounds).
        let b = chosen.unwrap_or_else(|| {
            let right = placed.iter().chain(&markers).map(|p| p.0 + p.2).max().unwrap_or(x) + 2;
            (right, y - h / 2, w, h)
        });
        placed.push(b);
    }
    placed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crowded_labels_do_not_overlap_each_other_or_the_markers() {
        // Twelve markers within a few pixels of one another, and a row of close ones.
        let mut anchors: Vec<(i32, i32)> = (0..12).map(|i| (300 + (i % 4) * 3, 200 + (i / 4) * 3)).collect();
        anchors.extend((0..10).map(|i| (100 + i * 9, 400)));
        let sizes: Vec<(i32, i32)> =
            anchors.iter().enumerate().map(|(i, _)| (8 + 8 * (i as i32 % 3), 14)).collect();
        let boxes = place(&anchors, &sizes, 4, (0, 0, 800, 600));
        assert_eq!(boxes.len(), anchors.len());
        for (i, a) in boxes.iter().enumerate() {
            assert_eq!((a.2, a.3), sizes[i]);
            for b in &boxes[i + 1..] {
                assert!(!overlap(*a, *b), "{a:?} and {b:?} overlap");
            }
            for &(x, y) in &anchors {
                assert!(!overlap(*a, (x - 4, y - 4, 9, 9)), "{a:?} covers the marker at ({x}, {y})");
            }
            assert!(a.0 >= 0 && a.1 >= 0 && a.0 + a.2 <= 800 && a.1 + a.3 <= 600, "{a:?} inside");
        }
        // A lone marker's label sits right beside it.
        let one = place(&[(50, 50)], &[(10, 14)], 4, (0, 0, 800, 600));
        assert_eq!(one[0], (56, 43, 10, 14));
    }
}
