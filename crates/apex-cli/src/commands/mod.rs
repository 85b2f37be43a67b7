//! One module per subcommand.

pub mod interrupt;
pub mod merge;
pub mod run;
pub mod slurm;
pub mod solve;
pub mod track;
