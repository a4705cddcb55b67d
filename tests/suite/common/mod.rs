//! Helpers shared by the test files that draw or record a tiny impact.
#![allow(dead_code)]

use restitution::model::params::{ModelParams, UnitsReading};
use std::process::{Command, Output};

/// A 40/200-point system on a 4R × 1R wall: an impact in well under a second.
pub fn tiny() -> ModelParams {
    ModelParams {
        disk_points: 40,
        wall_points: 200,
        wall_width: 4.0,
        wall_height: 1.0,
        reading: UnitsReading::WallSound,
        ..ModelParams::default()
    }
}

/// Runs the binary with `args`, expecting a failed write: a non-zero exit and one line on
/// stderr that contains `message`, with no panic. Returns the output for further checks.
pub fn assert_one_line_failure(args: &[&str], message: &str) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_restitution"))
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains(message), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    out
}
