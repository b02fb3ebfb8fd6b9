//! Configuration of the map engine. Every number of the paper and of its public
//! reference is a default here, never a constant; `validate` names any bad value.

use serde::{Deserialize, Serialize};

use super::error::MapError;
use super::inflation::InflationConfig;

/// Everything the map engine needs to know; loadable from TOML (`[map]` section).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapConfig {
    /// Metres per cell (reference: 0.05).
    pub resolution: f64,
    /// Window size in cells.
    pub width: usize,
    pub height: usize,
    /// Follow the robot: recentre the window when the robot is farther than
    /// `recenter_distance_m` from its centre.
    pub rolling: bool,
    pub recenter_distance_m: f64,
    pub projection: ProjectionConfig,
    pub obstacle: ObstacleConfig,
    pub hazard: HazardConfig,
    pub gaussian: GaussianConfig,
    pub experience: ExperienceConfig,
    /// Obstacle inflation of the planning grid.
    pub inflation: InflationConfig,
    /// Planning cost of cells that no depth ray has observed and no prior map covers.
    /// `None` (the paper's) plans through them as free; a value in [0, 1) makes the
    /// planner prefer space it has seen over space it has not.
    pub unknown_planning_cost: Option<f32>,
}

impl Default for MapConfig {
    fn default() -> Self {
        Self {
            resolution: 0.05,
            width: 400,
            height: 400,
            rolling: true,
            recenter_distance_m: 2.0,
            projection: ProjectionConfig::default(),
            obstacle: ObstacleConfig::default(),
            hazard: HazardConfig::default(),
            gaussian: GaussianConfig::default(),
            experience: ExperienceConfig::default(),
            inflation: InflationConfig::default(),
            unknown_planning_cost: None,
        }
    }
}

/// How depth pixels become 3-D points and which of them count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProjectionConfig {
    /// Depth (along the optical axis) below which pixels are ignored.
    pub min_depth_m: f64,
    /// Depth up to which points mark and clear obstacles (reference: 3 m).
    pub obstacle_max_depth_m: f64,
    /// Depth up to which hazard-mask pixels become hazard cells (reference: 3 m).
    pub hazard_max_depth_m: f64,
    /// Points whose world height lies in this band mark obstacles. The reference's
    /// band is -0.1 .. 1.3 m in its own frame; heights here are measured from the
    /// floor, so the lower bound defaults above the floor to let floor points clear.
    pub obstacle_min_height_m: f64,
    pub obstacle_max_height_m: f64,
    /// Hazard-mask points outside this height band are ignored.
    pub hazard_min_height_m: f64,
    pub hazard_max_height_m: f64,
    /// Drop a pixel when a 4-neighbour's depth differs by more than
    /// `edge_abs_m + edge_rel * depth` (depth-discontinuity filter); `None` disables it.
    pub depth_edge_filter: Option<DepthEdgeFilter>,
    /// Use every n-th pixel in both directions (1 = all).
    pub pixel_stride: usize,
}

impl Default for ProjectionConfig {
    fn default() -> Self {
        Self {
            min_depth_m: 0.1,
            obstacle_max_depth_m: 3.0,
            hazard_max_depth_m: 3.0,
            obstacle_min_height_m: 0.05,
            obstacle_max_height_m: 1.3,
            hazard_min_height_m: -0.1,
            hazard_max_height_m: 2.5,
            depth_edge_filter: Some(DepthEdgeFilter::default()),
            pixel_stride: 1,
        }
    }
}

/// Thresholds of the depth-discontinuity filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DepthEdgeFilter {
    pub edge_abs_m: f64,
    pub edge_rel: f64,
}

impl Default for DepthEdgeFilter {
    fn default() -> Self {
        Self { edge_abs_m: 0.05, edge_rel: 0.03 }
    }
}

/// Log-odds evidence of the obstacle layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObstacleConfig {
    /// Update obstacles from depth (off: plan on the prior map alone).
    pub online: bool,
    /// Added when a point in the height band lands in the cell.
    pub hit_log_odds: f32,
    /// Added when a ray passes through the cell (negative).
    pub miss_log_odds: f32,
    pub min_log_odds: f32,
    pub max_log_odds: f32,
    /// The cell is an obstacle while its evidence exceeds this.
    pub occupied_log_odds: f32,
    /// Optional static prior map (ROS map_server YAML); its obstacles are kept.
    pub prior_map_yaml: Option<String>,
}

impl Default for ObstacleConfig {
    fn default() -> Self {
        Self {
            online: true,
            hit_log_odds: 0.9,
            miss_log_odds: -0.4,
            min_log_odds: -2.0,
            max_log_odds: 2.0,
            occupied_log_odds: 0.5,
            prior_map_yaml: None,
        }
    }
}

/// The anxiety score map: temporal filter and forgetting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HazardConfig {
    /// Accept a cell seen as hazard in at least `min_hits` of the last `window` frames
    /// (reference: 3 of 6). `window` is at most 16.
    pub window: u32,
    pub min_hits: u32,
    pub forgetting: ForgettingPolicy,
}

impl Default for HazardConfig {
    fn default() -> Self {
        Self { window: 6, min_hits: 3, forgetting: ForgettingPolicy::Off }
    }
}

/// What happens to an accepted hazard cell that is in view but no longer seen as hazard.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", tag = "policy", deny_unknown_fields)]
pub enum ForgettingPolicy {
    /// Keep it forever (the paper).
    #[default]
    Off,
    /// Remove it after `frames` consecutive frames in view without a hazard observation.
    AfterMisses { frames: u32 },
}

/// How each anxiety level's sigma is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "method", deny_unknown_fields)]
pub enum SigmaMethod {
    /// One sigma per level a = 1, 2, 3 (reference: 0.15, 0.20, 0.25 m).
    Fixed { sigmas_m: [f64; 3] },
    /// Weber-Fechner: `sigma = sigma_k * ln(a / T)`, floored at `floor_m`.
    WeberFechner { sigma_k_m: f64, temperature: f64, floor_m: f64 },
}

impl Default for SigmaMethod {
    fn default() -> Self {
        SigmaMethod::Fixed { sigmas_m: [0.15, 0.20, 0.25] }
    }
}

/// Which exact propagation algorithm to use for a region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PropagationAlgorithm {
    /// Pick per region by estimated cost.
    #[default]
    Auto,
    /// Stamp a kernel around every hazard cell.
    Stamp,
    /// One exact Euclidean distance transform per anxiety level.
    DistanceTransform,
}

/// Whether a hazard's cost covers how far the hazard can move (see [`super::reach`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ReachMode {
    /// The paper: each hazard cell spreads its Gaussian from where it was seen.
    #[default]
    Off,
    /// Full cost within each hazard's reach of its cells, the Gaussian beyond:
    /// `cost(p) = max_i (a_i/3) exp(-max(|p - mu_i| - r_i, 0)^2 / (2 sigma_a^2))`.
    On,
}

/// Largest `max_reach_m` accepted.
pub const MAX_REACH_LIMIT_M: f64 = 5.0;

/// Gaussian propagation of anxiety into cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaussianConfig {
    pub sigma: SigmaMethod,
    /// Each kernel is cut at this many sigmas (reference: 3).
    pub truncation_sigmas: f64,
    pub algorithm: PropagationAlgorithm,
    /// Hazards that reach: off in the paper's configuration.
    pub reach: ReachMode,
    /// With reach on, no hazard reaches further than this (a reported `reach_m` or an
    /// extent beyond it is cut to it); at most [`MAX_REACH_LIMIT_M`].
    pub max_reach_m: f64,
}

impl Default for GaussianConfig {
    fn default() -> Self {
        Self {
            sigma: SigmaMethod::default(),
            truncation_sigmas: 3.0,
            algorithm: Default::default(),
            reach: ReachMode::Off,
            max_reach_m: 1.5,
        }
    }
}

impl GaussianConfig {
    /// The farthest any hazard reaches: `max_reach_m` with reach on, 0 with it off.
    pub fn reach_limit_m(&self) -> f64 {
        match self.reach {
            ReachMode::Off => 0.0,
            ReachMode::On => self.max_reach_m,
        }
    }

    /// Sigma in metres for anxiety level `a` in 1..=3.
    pub fn sigma_for_level(&self, level: u8) -> f64 {
        let a = f64::from(level.clamp(1, 3));
        match self.sigma {
            SigmaMethod::Fixed { sigmas_m } => sigmas_m[usize::from(level.clamp(1, 3)) - 1],
            SigmaMethod::WeberFechner { sigma_k_m, temperature, floor_m } => {
                (sigma_k_m * (a / temperature).ln()).max(floor_m)
            }
        }
    }
}

/// The experience layer (event Gaussians of the posterior baseline).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperienceConfig {
    /// Each event Gaussian is cut at this many sigmas along each principal axis.
    pub truncation_sigmas: f64,
}

impl Default for ExperienceConfig {
    fn default() -> Self {
        Self { truncation_sigmas: 3.0 }
    }
}

fn positive_finite(field: &str, value: f64) -> Result<(), MapError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MapError::Config { field: field.into(), reason: format!("{value} must be > 0") })
    }
}

impl MapConfig {
    /// Checks every value; the error names the first bad field.
    pub fn validate(&self) -> Result<(), MapError> {
        let bad = |field: &str, reason: String| MapError::Config { field: field.into(), reason };
        positive_finite("map.resolution", self.resolution)?;
        if self.width == 0 || self.height == 0 || self.width > 20_000 || self.height > 20_000 {
            return Err(bad(
                "map.width/height",
                format!("{}x{} out of 1..20000", self.width, self.height),
            ));
        }
        if !(self.recenter_distance_m.is_finite() && self.recenter_distance_m >= 0.0) {
            return Err(bad("map.recenter_distance_m", "must be >= 0".into()));
        }
        if let Some(c) = self.unknown_planning_cost
            && !(0.0..1.0).contains(&c)
        {
            return Err(bad("map.unknown_planning_cost", format!("must lie in [0, 1), got {c}")));
        }
        let p = &self.projection;
        positive_finite("map.projection.obstacle_max_depth_m", p.obstacle_max_depth_m)?;
        positive_finite("map.projection.hazard_max_depth_m", p.hazard_max_depth_m)?;
        if !(p.min_depth_m.is_finite() && p.min_depth_m >= 0.0) {
            return Err(bad("map.projection.min_depth_m", "must be >= 0".into()));
        }
        if p.obstacle_min_height_m.partial_cmp(&p.obstacle_max_height_m)
            != Some(std::cmp::Ordering::Less)
        {
            return Err(bad("map.projection.obstacle_min_height_m", "must be < max".into()));
        }
        if p.hazard_min_height_m.partial_cmp(&p.hazard_max_height_m)
            != Some(std::cmp::Ordering::Less)
        {
            return Err(bad("map.projection.hazard_min_height_m", "must be < max".into()));
        }
        if p.pixel_stride == 0 || p.pixel_stride > 64 {
            return Err(bad("map.projection.pixel_stride", "must be in 1..=64".into()));
        }
        let o = &self.obstacle;
        if !(o.hit_log_odds > 0.0 && o.miss_log_odds < 0.0 && o.min_log_odds < o.max_log_odds) {
            return Err(bad("map.obstacle", "need hit > 0, miss < 0, min < max".into()));
        }
        let h = &self.hazard;
        if h.window == 0 || h.window > 16 {
            return Err(bad("map.hazard.window", format!("{} not in 1..=16", h.window)));
        }
        if h.min_hits == 0 || h.min_hits > h.window {
            return Err(bad("map.hazard.min_hits", format!("{} not in 1..=window", h.min_hits)));
        }
        if let ForgettingPolicy::AfterMisses { frames: 0 } = h.forgetting {
            return Err(bad("map.hazard.forgetting.frames", "must be >= 1".into()));
        }
        let g = &self.gaussian;
        positive_finite("map.gaussian.truncation_sigmas", g.truncation_sigmas)?;
        match g.sigma {
            SigmaMethod::Fixed { sigmas_m } => {
                for (i, s) in sigmas_m.iter().enumerate() {
                    positive_finite(&format!("map.gaussian.sigma.sigmas_m[{i}]"), *s)?;
                }
            }
            SigmaMethod::WeberFechner { sigma_k_m, temperature, floor_m } => {
                positive_finite("map.gaussian.sigma.sigma_k_m", sigma_k_m)?;
                positive_finite("map.gaussian.sigma.temperature", temperature)?;
                positive_finite("map.gaussian.sigma.floor_m", floor_m)?;
            }
        }
        if !(g.max_reach_m.is_finite() && (0.0..=MAX_REACH_LIMIT_M).contains(&g.max_reach_m)) {
            return Err(bad(
                "map.gaussian.max_reach_m",
                format!("{} not in 0..={MAX_REACH_LIMIT_M} m", g.max_reach_m),
            ));
        }
        let max_radius_cells = (0..3u8)
            .map(|l| {
                (g.sigma_for_level(l + 1) * g.truncation_sigmas + g.reach_limit_m())
                    / self.resolution
            })
            .fold(0.0, f64::max);
        if max_radius_cells > 500.0 {
            return Err(bad(
                "map.gaussian",
                format!("kernel radius {max_radius_cells:.0} cells > 500"),
            ));
        }
        positive_finite("map.experience.truncation_sigmas", self.experience.truncation_sigmas)?;
        let i = &self.inflation;
        if !(i.inscribed_radius_m.is_finite() && i.inscribed_radius_m >= 0.0) {
            return Err(bad("map.inflation.inscribed_radius_m", "must be >= 0".into()));
        }
        if !(i.inflation_radius_m.is_finite()
            && i.inflation_radius_m >= 0.0
            && i.inflation_radius_m < 10.0)
        {
            return Err(bad("map.inflation.inflation_radius_m", "must be in 0..10 m".into()));
        }
        if !(i.cost_scaling_factor.is_finite() && i.cost_scaling_factor >= 0.0) {
            return Err(bad("map.inflation.cost_scaling_factor", "must be >= 0".into()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_reference_values_and_valid() {
        let c = MapConfig::default();
        c.validate().unwrap();
        assert_eq!(c.resolution, 0.05);
        assert_eq!((c.hazard.min_hits, c.hazard.window), (3, 6));
        assert_eq!(c.gaussian.sigma_for_level(1), 0.15);
        assert_eq!(c.gaussian.sigma_for_level(3), 0.25);
        assert_eq!(c.gaussian.truncation_sigmas, 3.0);
        assert_eq!(c.gaussian.reach, ReachMode::Off);
        assert_eq!(c.gaussian.reach_limit_m(), 0.0);
    }

    #[test]
    fn reach_reads_from_toml_and_its_limit_is_checked() {
        let c: MapConfig =
            toml::from_str("[gaussian]\nreach = \"on\"\nmax_reach_m = 1.2\n").unwrap();
        assert_eq!(c.gaussian.reach, ReachMode::On);
        assert_eq!(c.gaussian.reach_limit_m(), 1.2);
        c.validate().unwrap();
        for bad in [-0.1, 5.5, f64::NAN] {
            let mut c = c.clone();
            c.gaussian.max_reach_m = bad;
            let err = c.validate().unwrap_err().to_string();
            assert!(err.contains("max_reach_m"), "{err}");
        }
        assert!(toml::from_str::<MapConfig>("[gaussian]\nreach = \"maybe\"\n").is_err());
    }

    #[test]
    fn weber_fechner_sigma_is_floored_and_temperature_validated() {
        let mut c = MapConfig::default();
        c.gaussian.sigma =
            SigmaMethod::WeberFechner { sigma_k_m: 0.1, temperature: 2.0, floor_m: 0.01 };
        assert_eq!(c.gaussian.sigma_for_level(1), 0.01); // ln(0.5) < 0 -> floor
        assert!((c.gaussian.sigma_for_level(3) - 0.1 * 1.5f64.ln()).abs() < 1e-12);
        c.gaussian.sigma =
            SigmaMethod::WeberFechner { sigma_k_m: 0.1, temperature: 0.0, floor_m: 0.01 };
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains("temperature"), "{err}");
    }

    #[test]
    fn toml_round_trip_and_unknown_fields_rejected() {
        let c = MapConfig::default();
        let text = toml::to_string(&c).unwrap();
        let back: MapConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
        assert!(toml::from_str::<MapConfig>("resolutoin = 0.1").is_err());
    }
}
