//! The virtual webcam's lens softening: a 3×3 box blur of the face's region, done a row at a
//! time as the rasteriser writes the frame, in the region's 16-bit fixed point.

use super::raster::{Fixed, Region};

/// The 3×3 box blur of the region's blur box, a row at a time as the frame is written (at
/// the image's edges, of the pixels there are): each row's horizontal means are kept for the
/// two rows after it, three rows in all, then the vertical mean of three of them is the
/// blurred row. Every value is the mean of the taps it had (a third truncated: under 1/32 of
/// a level low).
pub(super) struct Blur<'a> {
    /// The blur box, image px (inclusive).
    bx: (usize, usize),
    by: (usize, usize),
    /// The rows whose horizontal means it reads (the box's and one each side, in the image).
    ry: (usize, usize),
    /// The region, whose colour rows it reads.
    region: Region,
    /// Image size, px.
    w: usize,
    h: usize,
    /// Horizontal means of three rows, row y in slot y % 3, three values a pixel.
    ring: &'a mut Vec<Fixed>,
    /// The last blurred row.
    out: &'a mut Vec<Fixed>,
    /// The next row whose horizontal means are due.
    next: usize,
}

impl<'a> Blur<'a> {
    /// The blur of `region`'s blur box in a `w`×`h` image, with its two row buffers.
    pub(super) fn new(
        region: &Region,
        w: usize,
        h: usize,
        ring: &'a mut Vec<Fixed>,
        out: &'a mut Vec<Fixed>,
    ) -> Self {
        let (bx, by) = (region.blur_x, region.blur_y);
        let values = (bx.1 + 1).saturating_sub(bx.0) * 3;
        // (Every mean is written before it is read: sized, not cleared.)
        ring.resize(3 * values, 0);
        out.resize(values, 0);
        let ry = (by.0.saturating_sub(1), (by.1 + 1).min(h.saturating_sub(1)));
        Self {
            bx,
            by,
            ry,
            region: *region,
            w,
            h,
            ring,
            out,
            next: ry.0,
        }
    }

    /// Row `y` of the blur box softened, from `color` (the region's colours): the image
    /// column of its first pixel, and its values; `None` outside the box. Rows are asked in
    /// increasing order.
    pub(super) fn row(&mut self, y: usize, color: &[Fixed]) -> Option<(usize, &[Fixed])> {
        let ((bx0, bx1), (by0, by1)) = (self.bx, self.by);
        if bx0 > bx1 || y < by0 || y > by1 {
            return None;
        }
        let (values, region, (w, h)) = ((bx1 + 1 - bx0) * 3, self.region, (self.w, self.h));
        // The mean of value i's neighbours along one axis, `at(k)` for k in 0..=last.
        fn taps(at: impl Fn(usize) -> Fixed, i: usize, last: usize) -> Fixed {
            if i > 0 && i < last {
                third(at(i - 1) + at(i) + at(i + 1))
            } else {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(last));
                (a..=b).map(&at).sum::<Fixed>() / (b + 1 - a) as Fixed
            }
        }
        // Horizontal means up to the row below (the region holds the rows around its box).
        while self.next <= (y + 1).min(self.ry.1) {
            let yy = self.next;
            let src = &color[region.index(region.x0, yy) * 3..][..region.w * 3];
            let out = &mut self.ring[(yy % 3) * values..][..values];
            if bx0 > 0 && bx1 + 1 < w {
                // Inside the image: three taps each, no edge to mind.
                let from = (bx0 - 1 - region.x0) * 3;
                let (a, b, c) = (&src[from..], &src[from + 3..], &src[from + 6..]);
                for (((o, &a), &b), &c) in out.iter_mut().zip(a).zip(b).zip(c) {
                    *o = third(a + b + c);
                }
            } else {
                for (j, o) in out.iter_mut().enumerate() {
                    let at = |x: usize| src[(x - region.x0) * 3 + j % 3];
                    *o = taps(at, bx0 + j / 3, w - 1);
                }
            }
            self.next += 1;
        }
        let ring = &self.ring;
        let row = |yy: usize| &ring[(yy % 3) * values..][..values];
        if y > 0 && y + 1 < h {
            let (a, b, d) = (row(y - 1), row(y), row(y + 1));
            for (((o, &a), &b), &d) in self.out.iter_mut().zip(a).zip(b).zip(d) {
                *o = third(a + b + d);
            }
        } else {
            for (j, o) in self.out.iter_mut().enumerate() {
                *o = taps(|yy| row(yy)[j], y, h - 1);
            }
        }
        Some((bx0, &self.out[..]))
    }
}

/// A third of `sum` (of three values, each at most twice white), truncated.
#[inline]
fn third(sum: Fixed) -> Fixed {
    ((u32::from(sum) * 21846) >> 16) as Fixed
}
