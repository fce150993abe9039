//! The scene loader on arbitrary text: it must return Ok or an error, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        // Relative paths resolve inside the example scenes' folder, so includes, meshes
        // and images the corpus names exist; everything else is missing.
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../scenes");
        let _ = weft_scene::load_str(text, "fuzz.xml", &dir, &weft_scene::LoadOptions::default());
    }
});
