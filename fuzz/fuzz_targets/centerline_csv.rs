//! The centreline CSV reader (and its smoothing) on arbitrary text.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let options = apex_track::CenterlineOptions::default();
    let _ = apex_track::io::centerline_csv::read_centerline_str(text, "fuzz.csv", "fuzz", &options);
});
