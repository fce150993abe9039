//! The fabric TOML reader on arbitrary text: Ok or an error, never a panic; a fabric it
//! accepts is a valid fabric and writes back to the same parameters.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(params) = weft_fabric::parse(text, "fuzz.toml") {
        weft_bsdf::Fabric::new(params.clone()).expect("parse returned an invalid fabric");
        let again = weft_fabric::parse(&weft_fabric::to_toml(&params), "again.toml")
            .expect("a written fabric reads back");
        assert_eq!(again, params, "writing and reading back changed the fabric");
    }
});
