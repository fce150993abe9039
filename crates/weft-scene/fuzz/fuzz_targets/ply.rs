//! The PLY reader on arbitrary bytes: Ok or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = weft_scene::read_ply(data, "fuzz.ply") {
        // A vertex beyond MAX_COORDINATE is refused by the loader's validate call, with the
        // file's name; any other invalid mesh is a reader bug.
        match mesh.validate() {
            Ok(()) | Err(weft_render::MeshError::TooFar { .. }) => {}
            Err(e) => panic!("read_ply returned an invalid mesh: {e}"),
        }
    }
});
