//! Fuzz target: `interactive_inference::fuzzing::mcap_bytes` on arbitrary bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| interactive_inference::fuzzing::mcap_bytes(data));
