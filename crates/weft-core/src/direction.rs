//! A direction given by a user (a CSV row, a numpy array) made a unit f32 vector, with the
//! same arithmetic wherever it is read, so the same input gives the same bits.

use glam::Vec3;

/// `v / |v|` in f64 (scaled first so that neither huge nor tiny components overflow or
/// underflow), rounded to f32; `None` for the zero vector.
pub fn normalize_f64(v: [f64; 3]) -> Option<Vec3> {
    let scale = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if scale == 0.0 {
        return None;
    }
    let s = v.map(|c| c / scale);
    let length = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Some(Vec3::new(
        (s[0] / length) as f32,
        (s[1] / length) as f32,
        (s[2] / length) as f32,
    ))
}
