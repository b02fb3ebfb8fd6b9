//! The perception error model: seeded errors of the simulated VLM, segmenter, depth
//! camera and odometry, configured by a [`PerceptionProfile`] (`perfect`, `realistic` or
//! a file; docs/perception.md), and the scoring of reported hazards against ground truth.

mod degrade;
pub mod depth_errors;
pub mod mask_errors;
pub mod odometry;
pub mod profile;
pub mod scoring;
pub mod vlm_errors;

pub use profile::{NAMED_PROFILES, PerceptionProfile, ProfileError};
pub use scoring::HazardScore;

use lac_reason::ReasonError;
use lac_reason::oracle::{ModelledLatency, SceneOracle};
use lac_shared::{HazardReport, KeyframeRequest, Pose3};
use odometry::DriftingOdometry;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use crate::render::RenderedFrame;

/// Independent random streams, so one error's draws never shift another's.
#[derive(Debug, Clone, Copy)]
enum Stream {
    Vlm = 1,
    Frame = 2,
    Odometry = 3,
}

/// A seed for `stream` and item `index` from the run seed (splitmix64 finaliser).
fn stream_seed(seed: u64, stream: Stream, index: u64) -> u64 {
    let mut z = seed
        ^ (stream as u64).wrapping_mul(0xA076_1D64_78BD_642F)
        ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The perception errors of one run, seeded from the run seed.
pub struct RunPerception {
    profile: PerceptionProfile,
    seed: u64,
    vlm_rng: SmallRng,
    odometry: Option<DriftingOdometry>,
    score: HazardScore,
}

impl RunPerception {
    pub fn new(profile: &PerceptionProfile, seed: u64) -> Self {
        let o = &profile.odometry;
        let odometry =
            (o.scale_error_std > 0.0 || o.heading_drift_std_rad_per_m > 0.0).then(|| {
                let mut rng = SmallRng::seed_from_u64(stream_seed(seed, Stream::Odometry, 0));
                DriftingOdometry::new(o, &mut rng)
            });
        Self {
            profile: profile.clone(),
            seed,
            vlm_rng: SmallRng::seed_from_u64(stream_seed(seed, Stream::Vlm, 0)),
            odometry,
            score: HazardScore::new(&profile.name),
        }
    }

    pub fn profile(&self) -> &PerceptionProfile {
        &self.profile
    }

    /// Applies the segmentation and depth errors to a rendered frame (its annotations,
    /// the ground truth the reasoner reads, stay exact).
    pub fn degrade_frame(&self, frame: &mut RenderedFrame) {
        let mut rng = SmallRng::seed_from_u64(stream_seed(self.seed, Stream::Frame, frame.seq));
        frame.apply_segmentation_errors(&self.profile.segmentation, &mut rng);
        frame.apply_depth_errors(&self.profile.depth, &mut rng);
    }

    /// The pose the edge is given for the robot's true pose `base_in_world`.
    pub fn reported_pose(&mut self, base_in_world: Pose3) -> Pose3 {
        match self.odometry.as_mut() {
            None => base_in_world,
            Some(odometry) => {
                let p = odometry.update(base_in_world.to_pose2());
                Pose3::from_xyz_yaw(p.x, p.y, base_in_world.translation[2], p.yaw)
            }
        }
    }

    /// Whether the edge's pose drifts from the true one.
    pub fn pose_drifts(&self) -> bool {
        self.odometry.is_some()
    }

    /// The modelled latency of one reasoning cycle, drawn from the run's `rng`.
    pub fn vlm_latency_s(&self, median_s: f64, jitter_s: f64, rng: &mut impl Rng) -> f64 {
        vlm_errors::sample_latency(&self.profile.vlm, median_s, jitter_s, rng)
    }

    /// The report the erring VLM gives for `keyframe` through the real answer path,
    /// scored against the exact reading.
    pub fn reason(
        &mut self,
        oracle: &SceneOracle,
        keyframe: &KeyframeRequest,
        latency: ModelledLatency,
    ) -> Result<HazardReport, ReasonError> {
        let reading = oracle.read_scene(keyframe);
        let (seen, style) = vlm_errors::perturb(&self.profile.vlm, &reading, &mut self.vlm_rng);
        let report = oracle.answer(keyframe, &seen, style, latency);
        let truth = if keyframe.previous_labels.is_empty() {
            reading
        } else {
            let fresh = KeyframeRequest { previous_labels: Vec::new(), ..keyframe.clone() };
            oracle.read_scene(&fresh)
        };
        self.score.add(&truth, report.as_ref().ok());
        report
    }

    /// The run's hazard score so far.
    pub fn score(&self) -> &HazardScore {
        &self.score
    }
}
