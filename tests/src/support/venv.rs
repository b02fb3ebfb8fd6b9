//! The project's Python virtual environment, where the tests find the independent
//! implementations they compare against (rosbags, eclipse-zenoh, numpy, Pillow).

use std::path::PathBuf;

/// The venv's Python (`$LAC_VENV`, else the checkout's `.venv`). Panics with the way to
/// create it when it is missing: `scripts/test.sh` creates it before the tests run, so a
/// missing venv is a setup error, not a reason to skip. `needs` names what the caller uses.
pub fn venv_python(needs: &str) -> PathBuf {
    let venv = std::env::var_os("LAC_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.venv"));
    let python = venv.join("bin/python");
    assert!(
        python.exists(),
        "{} not found: this test needs the project venv with {needs}; create it with \
         scripts/setup-python.sh (or set LAC_VENV)",
        python.display()
    );
    python
}
