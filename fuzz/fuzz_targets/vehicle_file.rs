//! The parser and validation on any bytes, as TOML and as JSON: no panic, every refusal a message that
//! names the file (`clusterflex::invariant`).
#![no_main]

use clusterflex::invariant::{check_input, Depth};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for file in ["fuzz.toml", "fuzz.json"] {
        if let Err(violation) = check_input(data, file, Depth::Parse) {
            panic!("{file}: {violation}");
        }
    }
});
