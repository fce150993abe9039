//! The EXR part reader on arbitrary bytes: Ok or an error, never a panic; a part it
//! accepts writes back to an EXR that reads back.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use weft_render::Part;

fuzz_target!(|data: &[u8]| {
    if let Ok(part) = Part::from_exr_bytes(data, Path::new("fuzz.exr")) {
        let bytes = part.to_exr_bytes().expect("an accepted part writes");
        Part::from_exr_bytes(&bytes, Path::new("again.exr")).expect("a written part reads back");
    }
});
