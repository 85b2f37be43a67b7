//! `apex-plugin`: the `apex` command line with this crate's models and
//! component variants (`st-map`, `type = "EfficiencyMap"`).
use std::process::ExitCode;

fn main() -> ExitCode {
    // Calling into the library links it, and with it its typetag variants.
    apex_plugin_example::register();
    apex_cli::run()
}
