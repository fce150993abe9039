//! The PLY reader on arbitrary bytes: Ok or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = weft_scene::read_ply(data, "fuzz.ply") {
        mesh.validate().expect("read_ply returned an invalid mesh");
    }
});
