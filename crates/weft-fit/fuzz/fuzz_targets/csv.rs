//! The measurement CSV reader on arbitrary bytes: Ok or an error, never a panic. What
//! it accepts is a valid data set whose CSV reads back; what it refuses has a short
//! message (file content is quoted as a bounded excerpt).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use weft_fit::{Dataset, Quantity};

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.csv");
    for quantity in [Quantity::Conventional, Quantity::Projected] {
        match Dataset::read(data, name, quantity) {
            Ok(set) => {
                set.validate().expect("read returned an invalid data set");
                let text = set.to_csv("fuzz");
                let back = Dataset::parse(&text, name, quantity)
                    .expect("the CSV of an accepted data set must read back");
                assert_eq!(back.points.len(), set.points.len());
            }
            Err(e) => {
                let m = e.to_string();
                assert!(m.len() < 2000, "{} bytes of message", m.len());
            }
        }
    }
});
