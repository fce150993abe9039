//! Named conductors for `conductor`'s `material`: approximate RGB complex indices of
//! refraction (at 650, 550 and 450 nm) of common metals.

use glam::Vec3;

/// (chemical symbol, eta, k), each per RGB channel.
const CONDUCTORS: &[(&str, [f32; 3], [f32; 3])] = &[
    ("Au", [0.143, 0.374, 1.442], [3.983, 2.385, 1.603]),
    ("Ag", [0.155, 0.117, 0.138], [4.828, 3.122, 2.147]),
    ("Cu", [0.200, 0.924, 1.102], [3.912, 2.452, 2.142]),
    ("Al", [1.657, 0.880, 0.521], [9.224, 6.270, 4.837]),
    ("Cr", [3.105, 3.183, 2.314], [3.330, 3.330, 3.137]),
    ("Fe", [2.868, 2.917, 2.546], [3.069, 2.930, 2.755]),
    ("Ni", [1.990, 1.700, 1.600], [3.740, 3.260, 2.790]),
    ("Ti", [2.160, 1.940, 1.730], [2.930, 2.740, 2.570]),
];

/// The complex index (eta, k) of the conductor named `name`.
pub(crate) fn lookup(name: &str) -> Option<(Vec3, Vec3)> {
    CONDUCTORS
        .iter()
        .find(|c| c.0 == name)
        .map(|(_, eta, k)| (Vec3::from(*eta), Vec3::from(*k)))
}

/// The names, in the table's order.
pub(crate) fn names() -> impl Iterator<Item = &'static str> {
    CONDUCTORS.iter().map(|c| c.0)
}
