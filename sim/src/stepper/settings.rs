//! How the world stepper steps and when it stops obeying a silent commander, with the
//! simulator's defaults, and the errors of building a stepper.

/// Physics step of the simulator, simulated seconds.
pub const DEFAULT_PHYSICS_DT_S: f64 = 0.02;
/// A command older than this no longer drives the robot (simulated seconds).
pub const DEFAULT_CMD_TIMEOUT_S: f64 = 0.5;

/// Physics step and command watchdog of a [`super::WorldStepper`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepperSettings {
    /// Physics step, simulated seconds.
    pub physics_dt_s: f64,
    /// A command this old (simulated seconds) or older no longer drives the robot;
    /// `None` keeps the latest command in force until the next one (a controller in the
    /// same loop that answers every frame).
    pub cmd_timeout_s: Option<f64>,
}

impl Default for StepperSettings {
    fn default() -> Self {
        Self { physics_dt_s: DEFAULT_PHYSICS_DT_S, cmd_timeout_s: Some(DEFAULT_CMD_TIMEOUT_S) }
    }
}

impl StepperSettings {
    /// Checks that every duration is a positive finite number.
    pub fn validate(&self) -> Result<(), StepperError> {
        let durations =
            [("physics_dt_s", Some(self.physics_dt_s)), ("cmd_timeout_s", self.cmd_timeout_s)];
        for (field, value) in durations {
            if let Some(value) = value
                && !(value.is_finite() && value > 0.0)
            {
                return Err(StepperError::BadSetting { field, value });
            }
        }
        Ok(())
    }
}

/// Why a stepper cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum StepperError {
    #[error("scenario {scenario} has no route {route}")]
    NoRoute { scenario: String, route: usize },
    #[error("{field} must be a positive finite number, got {value}")]
    BadSetting { field: &'static str, value: f64 },
}
