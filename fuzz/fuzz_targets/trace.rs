//! Fuzz target: `interactive_inference::fuzzing::trace_text` on arbitrary bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| interactive_inference::fuzzing::trace_text(data));
