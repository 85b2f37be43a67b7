//! The `apex` binary: the command line of [`apex_cli`].

fn main() -> std::process::ExitCode {
    apex_cli::run()
}
