//! Snapshots: the whole simulation (CPUs, devices, bits in flight, world, random streams,
//! logs) saved to a versioned file and restored, so that running T1 + T2 equals running T1,
//! saving, loading and running T2, bit for bit.
//!
//! Format: JSON (floats written so that they read back to the same bits), an object
//! `{"format": "robo80-snapshot", "version": 1, "sim": {...}}`. A file of another format or
//! version is refused with an error that says which, never half-loaded.

use crate::sim::Sim;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of every snapshot.
pub const FORMAT: &str = "robo80-snapshot";
/// The layout version this build writes and reads.
pub const VERSION: u32 = 1;

#[derive(Serialize)]
struct Out<'a> {
    format: &'static str,
    version: u32,
    sim: &'a Sim,
}

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
}

#[derive(Deserialize)]
struct In {
    sim: Sim,
}

/// A snapshot that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    #[error("{path}: {err}")]
    Io { path: String, err: std::io::Error },
    #[error("not a robo80 snapshot ({0})")]
    NotASnapshot(String),
    #[error("snapshot version {found}, this robo80 reads version {VERSION}")]
    Version { found: u32 },
    #[error("damaged snapshot: {0}")]
    Damaged(String),
}

/// The simulation as snapshot bytes.
pub fn to_bytes(sim: &Sim) -> Vec<u8> {
    // Serialising plain data into memory cannot fail.
    serde_json::to_vec(&Out { format: FORMAT, version: VERSION, sim }).unwrap_or_default()
}

/// A simulation from snapshot bytes.
pub fn from_bytes(bytes: &[u8]) -> Result<Sim, SnapshotError> {
    let header: Header =
        serde_json::from_slice(bytes).map_err(|e| SnapshotError::NotASnapshot(e.to_string()))?;
    if header.format != FORMAT {
        return Err(SnapshotError::NotASnapshot(format!("format `{}`", header.format)));
    }
    if header.version != VERSION {
        return Err(SnapshotError::Version { found: header.version });
    }
    let input: In =
        serde_json::from_slice(bytes).map_err(|e| SnapshotError::Damaged(e.to_string()))?;
    Ok(input.sim)
}

/// Writes a snapshot to `path` (through a temporary file, so a failed write leaves no half
/// file under that name).
pub fn save(sim: &Sim, path: &Path) -> Result<(), SnapshotError> {
    let io = |err| SnapshotError::Io { path: path.display().to_string(), err };
    let tmp = path.with_extension("snapshot-partial");
    std::fs::write(&tmp, to_bytes(sim)).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Reads a snapshot from `path`.
pub fn load(path: &Path) -> Result<Sim, SnapshotError> {
    let bytes = std::fs::read(path)
        .map_err(|err| SnapshotError::Io { path: path.display().to_string(), err })?;
    from_bytes(&bytes)
}
