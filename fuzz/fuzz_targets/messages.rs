//! Fuzz target: `interactive_inference::fuzzing::messages` on arbitrary bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| interactive_inference::fuzzing::messages(data));
