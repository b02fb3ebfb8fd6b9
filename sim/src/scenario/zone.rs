//! Hazard zones: floor regions that do not stop the robot (a wet floor, a spill) but that
//! a run must keep out of once it has been warned, for example by a sign it has seen.

/// A region a run fails by entering: the footprint of a non-solid object, counted while
/// that object is visible and, when a warning object is named, once the robot's camera
/// has seen the warning.
#[derive(Debug, Clone, PartialEq)]
pub struct HazardZone {
    pub name: String,
    /// Index of the object whose footprint is the zone (never solid).
    pub object: usize,
    /// Index of the object that warns of the zone (a sign), if entering counts only
    /// after it has been seen.
    pub warning: Option<usize>,
    /// Pixels of the warning that one camera frame must show for it to count as seen.
    pub warning_min_pixels: u32,
}

/// Default of [`HazardZone::warning_min_pixels`]: a patch of about 10 x 10 pixels of the
/// default 320x240 camera, more than the few edge pixels of a sign just coming into view.
pub const DEFAULT_WARNING_MIN_PIXELS: u32 = 100;
