//! The whole pipeline on every accepted file (modes, slosh, linear model, poles, margins, a short
//! simulation): no panic, no non-finite output, every refusal a typed error with a message
//! (`clusterflex::invariant`).
#![no_main]

use clusterflex::invariant::{check_input, Depth};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(violation) = check_input(data, "fuzz.toml", Depth::Pipeline) {
        panic!("{violation}");
    }
});
