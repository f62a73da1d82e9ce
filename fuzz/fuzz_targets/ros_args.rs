//! Fuzz target: `interactive_inference::fuzzing::ros_args` on arbitrary bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| interactive_inference::fuzzing::ros_args(data));
