//! apex's segment/clothoid track TOML: parsing and building the track.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let _ = apex_track::synthetic::read_synthetic_str(text, "fuzz.toml");
});
