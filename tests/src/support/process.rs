//! A binary started by a test: stdout discarded, stderr to a log file in the test's
//! folder, killed and reaped when dropped, with signal-and-wait for clean-stop tests.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How to start a [`Spawned`] process.
#[derive(Debug)]
pub struct SpawnedBuilder {
    program: PathBuf,
    args: Vec<OsString>,
    envs: Vec<(OsString, OsString)>,
    log: PathBuf,
}

impl SpawnedBuilder {
    pub fn arg(mut self, arg: impl Into<OsString>) -> Self {
        self.args.push(arg.into());
        self
    }

    pub fn args<I, S>(mut self, args: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: Into<OsString>,
    {
        self.args.extend(args.into_iter().map(Into::into));
        self
    }

    pub fn env(mut self, key: impl Into<OsString>, value: impl Into<OsString>) -> Self {
        self.envs.push((key.into(), value.into()));
        self
    }

    /// Starts the process; `RUST_LOG` defaults to `info,zenoh=warn` and colours are off.
    pub fn spawn(self) -> Spawned {
        let stderr = std::fs::File::create(&self.log)
            .unwrap_or_else(|e| panic!("cannot create {}: {e}", self.log.display()));
        let mut command = Command::new(&self.program);
        command
            .args(&self.args)
            .env("RUST_LOG", "info,zenoh=warn")
            .env("NO_COLOR", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(stderr);
        for (k, v) in &self.envs {
            command.env(k, v);
        }
        let child = command
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", self.program.display()));
        Spawned { child: Some(child), log: self.log }
    }
}

/// A running process; killed when dropped.
#[derive(Debug)]
pub struct Spawned {
    child: Option<Child>,
    log: PathBuf,
}

impl Spawned {
    /// `program` (e.g. `env!("CARGO_BIN_EXE_lac-edge")`) with its stderr in `log`.
    pub fn builder(program: impl AsRef<Path>, log: impl AsRef<Path>) -> SpawnedBuilder {
        SpawnedBuilder {
            program: program.as_ref().to_path_buf(),
            args: Vec::new(),
            envs: Vec::new(),
            log: log.as_ref().to_path_buf(),
        }
    }

    /// What the process wrote to stderr so far.
    pub fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    pub fn log_path(&self) -> &Path {
        &self.log
    }

    /// Whether the process is still running.
    pub fn running(&mut self) -> bool {
        self.child.as_mut().is_some_and(|c| matches!(c.try_wait(), Ok(None)))
    }

    /// The process id, while it runs.
    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(Child::id)
    }

    /// Sends `signal` (e.g. `TERM`) with `kill` and waits up to `timeout` for the exit.
    pub fn signal_and_wait(&mut self, signal: &str, timeout: Duration) -> Option<ExitStatus> {
        let pid = self.pid()?;
        let sent = Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(pid.to_string())
            .status()
            .is_ok_and(|s| s.success());
        assert!(sent, "kill -{signal} {pid} failed");
        self.wait(timeout)
    }

    /// The exit status, if the process ends within `timeout`.
    pub fn wait(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let deadline = Instant::now() + timeout;
        let child = self.child.as_mut()?;
        loop {
            if let Ok(Some(status)) = child.try_wait() {
                self.child = None;
                return Some(status);
            }
            if Instant::now() > deadline {
                return None;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Spawned {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logs_stderr_and_stops_on_a_signal() {
        let dir = tempfile::tempdir().expect("temp dir");
        let mut p = Spawned::builder("sh", dir.path().join("sh.log"))
            .args(["-c", "echo started >&2; exec sleep 30"])
            .spawn();
        crate::wait_until(
            "the log line",
            Duration::from_secs(10),
            Duration::from_millis(10),
            || p.log().contains("started").then_some(()),
        );
        assert!(p.running());
        let status = p.signal_and_wait("TERM", Duration::from_secs(10)).expect("exits");
        assert!(!status.success());
        assert!(!p.running());
    }
}
