//! The subcommands, one module each.
pub mod args;
pub mod asm;
pub mod bench;
pub mod bench_world;
pub mod cpm;
pub mod debug;
pub mod disasm;
pub mod dwarfs;
pub mod experiment;
pub mod plot;
pub mod report;
pub mod run;
pub mod sonar;
pub mod trace;
