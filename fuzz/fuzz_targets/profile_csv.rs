//! The curvature-profile CSV reader on arbitrary text.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let _ = apex_track::io::profile_csv::read_profile_str(text, "fuzz.kappa.csv", "fuzz");
});
