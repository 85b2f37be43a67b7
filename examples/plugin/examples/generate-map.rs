//! Writes `maps/dq_default.csv` (or the path given) from apex's d-q motor.
fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| apex_plugin_example::DEFAULT_MAP.to_string());
    std::fs::write(&path, apex_plugin_example::generate::default_map_csv())
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    eprintln!("wrote {path}");
}
