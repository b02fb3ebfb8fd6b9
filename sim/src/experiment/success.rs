//! How a run's arrival at its goal is judged. With exact odometry the robot's true pose
//! must come within the route's goal tolerance. When odometry drift is part of the
//! perception error model the robot cannot know its true pose, so arrival is judged where
//! it believed itself to be; both distances are recorded (docs/perception.md).

use serde::{Deserialize, Serialize};

use crate::geom::Vec2;

/// Which pose a run's arrival is judged on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SuccessRule {
    /// The true pose within the goal tolerance (the rule of the paper's experiment).
    #[default]
    TruePose,
    /// The robot stopped where its own localisation (the drifting odometry the edge is
    /// given) puts it within the goal tolerance.
    BelievedPose,
}

impl SuccessRule {
    /// The rule of a run whose edge pose drifts (`pose_drifts`) or not.
    pub fn for_run(pose_drifts: bool) -> Self {
        if pose_drifts { SuccessRule::BelievedPose } else { SuccessRule::TruePose }
    }

    /// Whether the world's own goal check (the true pose within tolerance) ends the run.
    /// Under [`SuccessRule::BelievedPose`] the run goes on until the robot stops.
    pub fn ends_on_true_arrival(self) -> bool {
        self == SuccessRule::TruePose
    }
}

/// Where a run ended relative to its goal: in the world and as the robot believed.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GoalDistances {
    /// From the robot's true position to the goal (m).
    pub true_m: f64,
    /// From the position the edge was last given to the goal (m).
    pub believed_m: f64,
    /// Between the true and the believed position: the localisation error (m).
    pub localisation_error_m: f64,
}

impl GoalDistances {
    pub fn new(true_pos: Vec2, believed_pos: Vec2, goal: Vec2) -> Self {
        Self {
            true_m: true_pos.distance(goal),
            believed_m: believed_pos.distance(goal),
            localisation_error_m: true_pos.distance(believed_pos),
        }
    }
}

/// Whether a run that ended `at` arrived under `rule`: `stopped` says the edge declared
/// the goal reached, `true_arrival` that the world's goal check (true pose within
/// `tolerance`) fired. Collisions and hazard zones are judged apart, on the true pose.
pub fn arrived(
    rule: SuccessRule,
    at: GoalDistances,
    tolerance: f64,
    stopped: bool,
    true_arrival: bool,
) -> bool {
    match rule {
        SuccessRule::TruePose => true_arrival || (stopped && at.true_m <= tolerance),
        SuccessRule::BelievedPose => stopped && at.believed_m <= tolerance,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_are_euclidean_and_the_rules_judge_different_poses() {
        let goal = Vec2::new(10.0, 2.0);
        // Believed 0.2 m short of the goal, truly 0.5 m short and 0.3 m to the side.
        let d = GoalDistances::new(Vec2::new(9.6, 2.3), Vec2::new(9.8, 2.0), goal);
        assert!((d.true_m - 0.5).abs() < 1e-12);
        assert!((d.believed_m - 0.2).abs() < 1e-12);
        assert!((d.localisation_error_m - (0.2f64.powi(2) + 0.3f64.powi(2)).sqrt()).abs() < 1e-12);
        assert!(arrived(SuccessRule::BelievedPose, d, 0.3, true, false));
        assert!(!arrived(SuccessRule::TruePose, d, 0.3, true, false));
        assert!(!arrived(SuccessRule::BelievedPose, d, 0.3, false, false), "never stopped");
        assert!(!arrived(SuccessRule::BelievedPose, d, 0.1, true, false), "stopped too far");
        // The world's check counts only under the true-pose rule.
        let near = GoalDistances::new(Vec2::new(9.8, 2.0), Vec2::new(9.4, 2.0), goal);
        assert!(arrived(SuccessRule::TruePose, near, 0.3, false, true));
        assert!(!arrived(SuccessRule::BelievedPose, near, 0.3, false, true));
        assert!(SuccessRule::TruePose.ends_on_true_arrival());
        assert!(!SuccessRule::BelievedPose.ends_on_true_arrival());
        assert_eq!(SuccessRule::for_run(true), SuccessRule::BelievedPose);
        assert_eq!(SuccessRule::for_run(false), SuccessRule::TruePose);
    }
}
