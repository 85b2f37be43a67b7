//! The car TOML (parameters and their validation).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let _ = apex_model::Car::from_toml_str(text);
});
