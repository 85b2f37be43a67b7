//! Experiment manifests: parsing, ensemble expansion, case resolution. A
//! track file `t.csv` exists beside the manifest, so that manifests naming
//! it get past the track check.
#![no_main]
use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("apex-fuzz-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("temporary directory");
        std::fs::write(d.join("t.csv"), "x").expect("track file");
        d
    })
}

fuzz_target!(|text: &str| {
    let _ = apex_study::Study::from_toml(dir().join("m.toml"), text.to_string());
});
