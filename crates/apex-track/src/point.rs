//! A point of the reference line.

/// The reference line at one arc length (spec section 0 conventions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackPoint {
    /// Arc length along the reference line \[m\], in `[0, L)`.
    pub s: f64,
    /// x \[m\] (east).
    pub x: f64,
    /// y \[m\] (north).
    pub y: f64,
    /// Heading of the tangent \[rad\], counter-clockwise from +x. Continuous in
    /// `s` on `[0, L)`: `heading(s) = heading(0) + int_0^s kappa`, so it is not
    /// wrapped into `(-pi, pi]` and jumps by the total heading change (+-2 pi)
    /// where `s` wraps from `L` to 0.
    pub heading: f64,
    /// Signed curvature `d heading / ds` [1/m], positive for a left turn
    /// (spec \[R1\]).
    pub kappa: f64,
    /// Distance from the reference line to the left border \[m\], `> 0`.
    pub w_left: f64,
    /// Distance from the reference line to the right border \[m\], `> 0`.
    pub w_right: f64,
}

impl TrackPoint {
    /// Unit normal pointing left `(-sin, cos)` of the heading; the border
    /// points are `(x, y) + w_left n` and `(x, y) - w_right n`.
    pub fn left_normal(&self) -> (f64, f64) {
        let (s, c) = self.heading.sin_cos();
        (-s, c)
    }
}
