//! The names of the presets: a leaf, so that the error that lists them for an unknown
//! key does not depend on the table that builds them.

/// The keys of the presets, in the order of spec section 5.
pub const PRESET_KEYS: [&str; 6] = [
    "linen-plain",
    "silk-crepe-de-chine",
    "polyester-satin-charmeuse",
    "polyester-satin-charmeuse-back",
    "silk-shot",
    "velvet",
];
