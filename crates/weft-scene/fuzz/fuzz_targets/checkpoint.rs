//! The checkpoint reader on arbitrary bytes: Ok or an error, never a panic; a checkpoint
//! it accepts writes back to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(checkpoint) = weft_render::Checkpoint::from_bytes(data) {
        assert_eq!(
            checkpoint.to_bytes(),
            data,
            "an accepted checkpoint does not write back to its bytes"
        );
    }
});
