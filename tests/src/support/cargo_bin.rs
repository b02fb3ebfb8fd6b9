//! Binaries of other workspace packages for a crate's tests: built on first use with the
//! running cargo (a test cannot depend on another package's binary), path from cargo's
//! own JSON messages.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds `bin` of `package` in the dev profile and returns its
/// path. Panics with cargo's errors when the build fails: a test that needs the binary
/// cannot go on without it.
pub fn cargo_bin(package: &str, bin: &str) -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = Command::new(cargo)
        .args(["build", "-p", package, "--bin", bin, "--message-format=json"])
        .current_dir(workspace)
        .output()
        .expect("cargo runs");
    assert!(out.status.success(), "building {bin}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|v| v["target"]["name"] == bin)
        .filter_map(|v| v["executable"].as_str().map(PathBuf::from))
        .next_back()
        .unwrap_or_else(|| panic!("cargo names the {bin} executable"))
}
