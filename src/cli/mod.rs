//! The subcommands, one module each.
pub mod cpm;
pub mod run;
