//! The VLM API key: loaded from a key file or an environment variable, and never
//! shown — its `Debug` and `Display` print a placeholder, so logs cannot leak it.

use std::fmt;
use std::path::Path;

/// A bearer token for the VLM endpoint. Deliberately not `Serialize`.
#[derive(Clone, PartialEq, Eq)]
pub struct ApiKey(String);

impl ApiKey {
    /// Wraps a key; surrounding whitespace (a trailing newline in a key file) is dropped.
    /// Returns `None` for an empty key.
    pub fn new(raw: &str) -> Option<Self> {
        let key = raw.trim();
        (!key.is_empty()).then(|| Self(key.to_owned()))
    }

    /// The key from `file` when given, otherwise from the environment variable `env_var`.
    /// Local servers (vLLM, Ollama, llama.cpp) usually need none: `Ok(None)`.
    pub fn load(file: Option<&Path>, env_var: &str) -> Result<Option<Self>, std::io::Error> {
        if let Some(path) = file {
            let text = std::fs::read_to_string(path)?;
            return Ok(Self::new(&text));
        }
        Ok(std::env::var(env_var).ok().and_then(|v| Self::new(&v)))
    }

    /// The secret itself, for the `Authorization` header only.
    pub(crate) fn expose(&self) -> &str {
        &self.0
    }
}

impl fmt::Debug for ApiKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ApiKey(<redacted>)")
    }
}

impl fmt::Display for ApiKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("<redacted>")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debug_and_display_never_show_the_secret() {
        let key = ApiKey::new("sk-very-secret-123\n").unwrap();
        assert_eq!(key.expose(), "sk-very-secret-123");
        assert!(!format!("{key:?} {key}").contains("secret"));
    }

    #[test]
    fn empty_keys_are_absent() {
        assert!(ApiKey::new("  \n").is_none());
    }

    #[test]
    fn key_file_wins_over_environment() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("key");
        std::fs::write(&path, "from-file\n").unwrap();
        let key = ApiKey::load(Some(&path), "LAC_TEST_KEY_THAT_IS_NOT_SET").unwrap();
        assert_eq!(key.unwrap().expose(), "from-file");
        assert!(ApiKey::load(None, "LAC_TEST_KEY_THAT_IS_NOT_SET").unwrap().is_none());
    }
}
