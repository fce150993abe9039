//! The OBJ reader on arbitrary bytes: Ok or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((mesh, _)) = weft_scene::read_obj(data, "fuzz.obj") {
        // What the reader returns must be a valid mesh.
        mesh.validate().expect("read_obj returned an invalid mesh");
    }
});
