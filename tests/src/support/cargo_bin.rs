//! Binaries of other workspace packages for a crate's tests (a test cannot depend on
//! another package's binary): asked of the running cargo with the same selection as the
//! workspace test run, so under `cargo test --workspace` the binary is already fresh and
//! nothing is rebuilt; the path comes from cargo's own JSON messages.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// Builds (or finds fresh) `bin` of `package` as `cargo test --workspace` builds it, and
/// returns its path. The request is the workspace's test build (`--no-run`): the same
/// features and profile as the outer run, so its units are shared instead of resolved a
/// second time. Panics with cargo's errors when the build fails: a test that needs the
/// binary cannot go on without it.
pub fn cargo_bin(package: &str, bin: &str) -> PathBuf {
    // One cargo at a time: parallel tests asking for binaries would only wait on its lock.
    static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut command = Command::new(cargo);
    command
        .args(["test", "--workspace", "--no-run", "--message-format=json"])
        .current_dir(workspace);
    // The variables cargo set for this test would reach the build scripts of the nested
    // build; some scripts watch them (ring watches `CARGO_PKG_NAME` and
    // `CARGO_MANIFEST_DIR`) and would rebuild everything above them.
    for (name, _) in std::env::vars_os() {
        if name.to_str().is_some_and(is_set_by_cargo_for_a_crate) {
            command.env_remove(&name);
        }
    }
    let out = command.output().expect("cargo runs");
    assert!(out.status.success(), "building {bin}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|v| v["target"]["name"] == bin && v["target"]["kind"][0] == "bin")
        .filter(|v| v["profile"]["test"] == false)
        .filter(|v| v["package_id"].as_str().is_some_and(|id| names_package(id, package)))
        .filter_map(|v| v["executable"].as_str().map(PathBuf::from))
        .next_back()
        .unwrap_or_else(|| panic!("cargo names the {bin} executable of {package}"))
}

/// Whether cargo's package id is `package`'s: `path+file:///…/sim#lac-sim@0.1.0`,
/// `path+file:///…/lac-sim#0.1.0` (the folder is the name) or the older
/// `lac-sim 0.1.0 (path+…)`.
fn names_package(id: &str, package: &str) -> bool {
    let name = match id.split_once('#') {
        Some((_, tail)) if tail.contains('@') => tail.split('@').next().unwrap_or(tail),
        Some((url, _)) => url.rsplit('/').next().unwrap_or(url),
        None => id.split(' ').next().unwrap_or(id),
    };
    name == package
}

/// Whether cargo sets `name` for the crate or test it runs (not a user's setting such as
/// `CARGO_HOME` or `CARGO_TARGET_DIR`).
fn is_set_by_cargo_for_a_crate(name: &str) -> bool {
    const EXACT: [&str; 9] = [
        "CARGO_MANIFEST_DIR",
        "CARGO_MANIFEST_PATH",
        "CARGO_CRATE_NAME",
        "CARGO_BIN_NAME",
        "CARGO_PRIMARY_PACKAGE",
        "CARGO_TARGET_TMPDIR",
        "CARGO_RUSTC_CURRENT_DIR",
        "CARGO_MAKEFLAGS",
        "OUT_DIR",
    ];
    EXACT.contains(&name) || name.starts_with("CARGO_PKG_") || name.starts_with("CARGO_BIN_EXE_")
}
