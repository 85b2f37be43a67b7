//! The fastest-lap XML reader on arbitrary text.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let _ = apex_track::io::fastest_lap_xml::read_fastest_lap_str(text, "fuzz.xml", "fuzz");
});
