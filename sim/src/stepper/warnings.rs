//! Which hazard zones' warnings a rendered camera frame shows. Kept apart from the
//! stepper so a render thread (`lac-sim serve`) can judge its own frames and hand the
//! stepper only the zones it saw.

use crate::render::RenderedFrame;
use crate::scenario::HazardZone;
use crate::world::World;

/// The zones (indices into `zones`) whose warning object `frame` shows with at least the
/// zone's `warning_min_pixels` unobstructed pixels (the label image carries the object
/// a warning is part of). Zones without a warning are never listed.
pub fn warnings_in_view(zones: &[HazardZone], world: &World, frame: &RenderedFrame) -> Vec<usize> {
    zones
        .iter()
        .enumerate()
        .filter_map(|(i, zone)| {
            let root = world.root_of(zone.warning?);
            let seen = frame.annotations.iter().any(|a| {
                a.pixel_count >= zone.warning_min_pixels
                    && world.index_of_instance(a.instance_id) == Some(root)
            });
            seen.then_some(i)
        })
        .collect()
}
