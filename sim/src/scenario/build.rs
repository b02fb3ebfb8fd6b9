//! Validation of a parsed scenario file and its conversion into a world, routes and robot
//! configuration. Every rejection names the offending field.

use super::file::{
    ActionFile, EventFile, HazardZoneFile, ObjectFile, RouteFile, ScenarioFile, ShapeFile,
    SignFile, TriggerFile, WallFile,
};
use super::{DEFAULT_WARNING_MIN_PIXELS, FloorPlan, HazardZone, Route, Scenario, ScenarioError};
use crate::font;
use crate::geom::{Pose2, Vec2};
use crate::world::events::{Action, Event, EventQueue, ObjectChanges, ScheduledAction, Trigger};
use crate::world::shape::{is_simple_polygon, signed_area};
use crate::world::{Appearance, Object, Shape, Sign, SignFaces, World};
use std::collections::{BTreeMap, HashMap};

/// Most objects (walls included) a scenario may hold: instance ids are u16 and 0 is the floor.
pub const MAX_OBJECTS: usize = 65_000;
/// Most vertices of one polygon.
pub const MAX_POLYGON_VERTICES: usize = 256;
/// Longest sign text, in characters.
pub const MAX_SIGN_CHARS: usize = 200;

const DEFAULT_WALL_COLOR: [u8; 3] = [214, 208, 196];
const DEFAULT_WALL_HEIGHT: f64 = 2.5;
const DEFAULT_WALL_THICKNESS: f64 = 0.1;

struct Ctx<'a> {
    origin: &'a str,
}

impl Ctx<'_> {
    fn err(&self, field: impl Into<String>, reason: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            field: field.into(),
            reason: reason.into(),
        }
    }

    fn finite(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() { Ok(v) } else { Err(self.err(field, "must be a finite number")) }
    }

    fn positive(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be a positive number, got {v}")))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be zero or positive, got {v}")))
        }
    }

    fn point(&self, field: &str, p: [f64; 2]) -> Result<Vec2, ScenarioError> {
        self.finite(field, p[0])?;
        self.finite(field, p[1])?;
        Ok(Vec2::new(p[0], p[1]))
    }

    fn z_range(&self, field: &str, z: [f64; 2]) -> Result<(f64, f64), ScenarioError> {
        let lo = self.non_negative(field, z[0])?;
        let hi = self.finite(field, z[1])?;
        if hi <= lo {
            return Err(self.err(field, format!("top {hi} must be above bottom {lo}")));
        }
        Ok((lo, hi))
    }
}

/// Converts a parsed file into a scenario, checking every field.
pub fn build(file: ScenarioFile, origin: &str) -> Result<Scenario, ScenarioError> {
    let ctx = Ctx { origin };
    if file.name.trim().is_empty() {
        return Err(ctx.err("name", "must not be empty"));
    }
    let ws = &file.world;
    let appearance = build_appearance(&ctx, ws)?;
    let wall_defaults = WallDefaults {
        color: ws.wall_color.unwrap_or(DEFAULT_WALL_COLOR),
        height: ctx.positive("world.wall_height", ws.wall_height.unwrap_or(DEFAULT_WALL_HEIGHT))?,
        thickness: ctx.positive(
            "world.wall_thickness",
            ws.wall_thickness.unwrap_or(DEFAULT_WALL_THICKNESS),
        )?,
    };

    let mut objects = Vec::with_capacity(file.walls.len() + file.objects.len());
    for (i, w) in file.walls.iter().enumerate() {
        objects.push(build_wall(&ctx, i, w, &wall_defaults)?);
    }
    let wall_count = objects.len();
    for (i, o) in file.objects.iter().enumerate() {
        objects.push(build_object(&ctx, i, o)?);
    }
    if objects.len() > MAX_OBJECTS {
        return Err(ctx.err("objects", format!("at most {MAX_OBJECTS} walls and objects")));
    }
    let mut names: HashMap<String, usize> = HashMap::new();
    for (i, o) in objects.iter().enumerate() {
        let field = object_field(i, wall_count, &o.name);
        if names.insert(o.name.clone(), i).is_some() {
            return Err(ctx.err(format!("{field}.name"), format!("duplicate name {:?}", o.name)));
        }
    }
    for (i, o) in file.objects.iter().enumerate() {
        if let Some(parent) = &o.part_of {
            let field = format!("objects[{i}].part_of");
            let p = *names
                .get(parent)
                .ok_or_else(|| ctx.err(&field, format!("no object named {parent:?}")))?;
            if p == wall_count + i {
                return Err(ctx.err(field, "an object cannot be part of itself"));
            }
            objects[wall_count + i].part_of = Some(p);
        }
    }
    check_part_of_cycles(&ctx, &objects, wall_count)?;

    let mut events = Vec::with_capacity(file.events.len());
    for (i, e) in file.events.iter().enumerate() {
        events.push(build_event(&ctx, i, e, &names, &objects)?);
    }

    let bounds = match &ws.bounds {
        Some(b) => {
            let lo = ctx.point("world.bounds.min", b.min)?;
            let hi = ctx.point("world.bounds.max", b.max)?;
            if hi.x <= lo.x || hi.y <= lo.y {
                return Err(ctx.err("world.bounds", "max must exceed min on both axes"));
            }
            (lo, hi)
        }
        None => auto_bounds(&objects).ok_or_else(|| {
            ctx.err("world.bounds", "needed when the scenario has no walls or objects")
        })?,
    };

    let robot = file.robot.unwrap_or_default();
    check_robot(&ctx, &robot)?;

    if file.routes.is_empty() {
        return Err(ctx.err("routes", "at least one route is needed"));
    }
    let mut routes = Vec::with_capacity(file.routes.len());
    for (i, r) in file.routes.iter().enumerate() {
        let route = build_route(&ctx, i, r, bounds, &objects)?;
        if routes.iter().any(|x: &Route| x.name == route.name) {
            return Err(ctx.err(format!("routes[{i}].name"), format!("duplicate {:?}", r.name)));
        }
        routes.push(route);
    }

    let mut hazard_zones = Vec::with_capacity(file.hazard_zones.len());
    for (i, z) in file.hazard_zones.iter().enumerate() {
        let zone = build_hazard_zone(&ctx, i, z, &names, &objects)?;
        if hazard_zones.iter().any(|x: &HazardZone| x.name == zone.name) {
            let field = format!("hazard_zones[{i}].name");
            return Err(ctx.err(field, format!("duplicate {:?}", z.name)));
        }
        hazard_zones.push(zone);
    }

    // The floor plan shows the walls no event moves, shows, hides or changes.
    let floor_plan = file.prior_map.as_ref().filter(|p| p.walls).map(|_| {
        let acted_on: Vec<usize> =
            events.iter().flat_map(|e| e.actions.iter().map(|a| a.action.object())).collect();
        FloorPlan { walls: (0..wall_count).filter(|i| !acted_on.contains(i)).collect() }
    });
    let world = World::new(objects, EventQueue::new(events), appearance, bounds);
    Ok(Scenario {
        name: file.name,
        description: file.description,
        world,
        routes,
        robot,
        hazard_zones,
        floor_plan,
    })
}

fn build_hazard_zone(
    ctx: &Ctx,
    i: usize,
    z: &HazardZoneFile,
    names: &HashMap<String, usize>,
    objects: &[Object],
) -> Result<HazardZone, ScenarioError> {
    let f = |k: &str| format!("hazard_zones[{i}].{k}");
    if z.name.trim().is_empty() {
        return Err(ctx.err(f("name"), "must not be empty"));
    }
    let object = lookup(ctx, &f("object"), &z.object, names)?;
    if objects[object].solid {
        return Err(ctx.err(
            f("object"),
            format!("{:?} is solid: a zone is a region the robot can drive into", z.object),
        ));
    }
    let warning = z.warning.as_deref().map(|w| lookup(ctx, &f("warning"), w, names)).transpose()?;
    let warning_min_pixels = z.warning_min_pixels.unwrap_or(DEFAULT_WARNING_MIN_PIXELS);
    if warning_min_pixels == 0 {
        return Err(ctx.err(f("warning_min_pixels"), "must be at least 1"));
    }
    Ok(HazardZone { name: z.name.clone(), object, warning, warning_min_pixels })
}

fn object_field(index: usize, wall_count: usize, name: &str) -> String {
    if index < wall_count {
        format!("walls[{index}]")
    } else {
        format!("objects[{}] ({name})", index - wall_count)
    }
}

fn build_appearance(
    ctx: &Ctx,
    ws: &super::file::WorldSection,
) -> Result<Appearance, ScenarioError> {
    let d = Appearance::default();
    Ok(Appearance {
        floor_color: ws.floor_color.unwrap_or(d.floor_color),
        floor_tile_color: ws.floor_tile_color.unwrap_or(d.floor_tile_color),
        floor_tile_size: ctx.non_negative(
            "world.floor_tile_size",
            ws.floor_tile_size.unwrap_or(d.floor_tile_size),
        )?,
        sky_color: ws.sky_color.unwrap_or(d.sky_color),
    })
}

struct WallDefaults {
    color: [u8; 3],
    height: f64,
    thickness: f64,
}

fn build_wall(
    ctx: &Ctx,
    i: usize,
    w: &WallFile,
    defaults: &WallDefaults,
) -> Result<Object, ScenarioError> {
    let f = |k: &str| format!("walls[{i}].{k}");
    let a = ctx.point(&f("from"), w.from)?;
    let b = ctx.point(&f("to"), w.to)?;
    let length = a.distance(b);
    if length <= 0.0 {
        return Err(ctx.err(f("to"), "must differ from `from`"));
    }
    let thickness = ctx.positive(&f("thickness"), w.thickness.unwrap_or(defaults.thickness))?;
    let (z_min, z_max) = ctx.z_range(&f("z"), w.z.unwrap_or([0.0, defaults.height]))?;
    let mid = (a + b) * 0.5;
    let yaw = (b - a).y.atan2((b - a).x);
    let label = w.label.clone().unwrap_or_else(|| "wall".to_string());
    if label.trim().is_empty() {
        return Err(ctx.err(f("label"), "must not be empty"));
    }
    Ok(Object {
        name: w.name.clone().unwrap_or_else(|| format!("wall_{i}")),
        label,
        // Extended by half the thickness at each end so that corners close.
        shape: Shape::centered_box(length + thickness, thickness),
        position: mid,
        yaw,
        z_min,
        z_max,
        color: w.color.unwrap_or(defaults.color),
        attributes: attributes(&w.attributes),
        sign: None,
        visible: true,
        solid: true,
        part_of: None,
        rotation: None,
        translation: None,
    })
}

fn attributes(raw: &BTreeMap<String, toml::Value>) -> BTreeMap<String, String> {
    raw.iter()
        .map(|(k, v)| {
            let s = match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            (k.clone(), s)
        })
        .collect()
}

/// Rejects keys that were given but mean nothing for this kind.
fn only(
    ctx: &Ctx,
    base: &str,
    kind: &str,
    given: &[(&str, bool)],
    allowed: &[&str],
) -> Result<(), ScenarioError> {
    match given.iter().find(|(k, present)| *present && !allowed.contains(k)) {
        Some((k, _)) => {
            Err(ctx.err(format!("{base}.{k}"), format!("does not apply to type {kind:?}")))
        }
        None => Ok(()),
    }
}

fn required<T: Copy>(
    ctx: &Ctx,
    field: String,
    kind: &str,
    v: Option<T>,
) -> Result<T, ScenarioError> {
    v.ok_or_else(|| ctx.err(field, format!("required for type {kind:?}")))
}

fn build_shape(ctx: &Ctx, field: &str, s: &ShapeFile) -> Result<Shape, ScenarioError> {
    let f = |k: &str| format!("{field}.{k}");
    let given = [
        ("size", s.size.is_some()),
        ("radius", s.radius.is_some()),
        ("vertices", s.vertices.is_some()),
        ("width", s.width.is_some()),
        ("thickness", s.thickness.is_some()),
    ];
    let kind = s.kind.as_str();
    Ok(match kind {
        "box" => {
            only(ctx, field, kind, &given, &["size"])?;
            let size = required(ctx, f("size"), kind, s.size)?;
            Shape::centered_box(
                ctx.positive(&f("size"), size[0])?,
                ctx.positive(&f("size"), size[1])?,
            )
        }
        "cylinder" => {
            only(ctx, field, kind, &given, &["radius"])?;
            Shape::circle(ctx.positive(&f("radius"), required(ctx, f("radius"), kind, s.radius)?)?)
        }
        "door" => {
            only(ctx, field, kind, &given, &["width", "thickness"])?;
            Shape::door(
                ctx.positive(&f("width"), required(ctx, f("width"), kind, s.width)?)?,
                ctx.positive(&f("thickness"), required(ctx, f("thickness"), kind, s.thickness)?)?,
            )
        }
        "polygon" => {
            only(ctx, field, kind, &given, &["vertices"])?;
            let vf = f("vertices");
            let vertices =
                s.vertices.as_ref().ok_or_else(|| ctx.err(&vf, "required for type \"polygon\""))?;
            if vertices.len() < 3 || vertices.len() > MAX_POLYGON_VERTICES {
                return Err(ctx.err(vf, format!("needs 3 to {MAX_POLYGON_VERTICES} vertices")));
            }
            let pts: Vec<Vec2> =
                vertices.iter().map(|p| ctx.point(&vf, *p)).collect::<Result<_, _>>()?;
            if signed_area(&pts).abs() < 1e-9 {
                return Err(ctx.err(vf, "polygon has no area"));
            }
            if !is_simple_polygon(&pts) {
                return Err(ctx.err(vf, "edges cross or touch (the polygon must be simple)"));
            }
            Shape::polygon(pts)
        }
        other => {
            return Err(ctx.err(
                f("type"),
                format!("{other:?} is not one of \"box\", \"cylinder\", \"polygon\", \"door\""),
            ));
        }
    })
}

fn build_sign(
    ctx: &Ctx,
    field: &str,
    s: &SignFile,
    shape: &Shape,
    z: (f64, f64),
) -> Result<Sign, ScenarioError> {
    if !matches!(shape, Shape::Rect { .. }) {
        return Err(ctx.err(field, "signs are only printed on box and door shapes"));
    }
    let tf = format!("{field}.text");
    if s.text.trim().is_empty() {
        return Err(ctx.err(tf, "must not be empty"));
    }
    if s.text.chars().count() > MAX_SIGN_CHARS {
        return Err(ctx.err(tf, format!("at most {MAX_SIGN_CHARS} characters")));
    }
    if let Some(c) = s.text.chars().find(|&c| c != '\n' && !font::is_supported(c)) {
        return Err(
            ctx.err(tf, format!("character {c:?} is not in the sign font (printable ASCII)"))
        );
    }
    let faces = match s.faces.as_deref().unwrap_or("both") {
        "front" => SignFaces::Front,
        "back" => SignFaces::Back,
        "both" => SignFaces::Both,
        other => {
            return Err(ctx.err(
                format!("{field}.faces"),
                format!("{other:?} is not one of \"front\", \"back\", \"both\""),
            ));
        }
    };
    let band = match s.band {
        None => None,
        Some(b) => {
            let bf = format!("{field}.band");
            let (lo, hi) = ctx.z_range(&bf, b)?;
            if lo < z.0 || hi > z.1 {
                return Err(ctx.err(bf, "must lie within the object's z range"));
            }
            Some((lo, hi))
        }
    };
    Ok(Sign {
        text: s.text.clone(),
        text_color: s.text_color.unwrap_or([0, 0, 0]),
        background: s.background,
        faces,
        band,
    })
}

fn build_object(ctx: &Ctx, i: usize, o: &ObjectFile) -> Result<Object, ScenarioError> {
    let f = |k: &str| format!("objects[{i}].{k}");
    if o.name.trim().is_empty() {
        return Err(ctx.err(f("name"), "must not be empty"));
    }
    if o.label.trim().is_empty() {
        return Err(ctx.err(f("label"), "must not be empty"));
    }
    let shape = build_shape(ctx, &f("shape"), &o.shape)?;
    let z = ctx.z_range(&f("z"), o.z)?;
    let sign = match &o.sign {
        Some(s) => Some(build_sign(ctx, &f("sign"), s, &shape, z)?),
        None => None,
    };
    Ok(Object {
        name: o.name.clone(),
        label: o.label.clone(),
        shape,
        position: ctx.point(&f("position"), o.position)?,
        yaw: ctx.finite(&f("yaw_deg"), o.yaw_deg)?.to_radians(),
        z_min: z.0,
        z_max: z.1,
        color: o.color,
        attributes: with_leaf_width(attributes(&o.attributes), &o.shape),
        sign,
        visible: o.visible.unwrap_or(true),
        solid: o.solid.unwrap_or(true),
        part_of: None,
        rotation: None,
        translation: None,
    })
}

/// A door's annotations carry its leaf width (`leaf_width_m`, unless the file gives one),
/// as a model would judge it from the image; the scene oracle's reach knowledge reads it.
fn with_leaf_width(
    mut attributes: BTreeMap<String, String>,
    shape: &ShapeFile,
) -> BTreeMap<String, String> {
    if shape.kind == "door"
        && let Some(width) = shape.width
    {
        attributes.entry("leaf_width_m".to_string()).or_insert_with(|| width.to_string());
    }
    attributes
}

fn check_part_of_cycles(
    ctx: &Ctx,
    objects: &[Object],
    wall_count: usize,
) -> Result<(), ScenarioError> {
    for start in 0..objects.len() {
        let mut i = start;
        for _ in 0..=objects.len() {
            match objects[i].part_of {
                None => break,
                Some(p) if p == start => {
                    return Err(ctx.err(
                        format!(
                            "{}.part_of",
                            object_field(start, wall_count, &objects[start].name)
                        ),
                        "part_of forms a cycle",
                    ));
                }
                Some(p) => i = p,
            }
        }
    }
    Ok(())
}

fn lookup(
    ctx: &Ctx,
    field: &str,
    name: &str,
    names: &HashMap<String, usize>,
) -> Result<usize, ScenarioError> {
    names.get(name).copied().ok_or_else(|| ctx.err(field, format!("no object named {name:?}")))
}

fn build_event(
    ctx: &Ctx,
    i: usize,
    e: &EventFile,
    names: &HashMap<String, usize>,
    initial: &[Object],
) -> Result<Event, ScenarioError> {
    let f = |k: &str| format!("events[{i}].{k}");
    if e.name.trim().is_empty() {
        return Err(ctx.err(f("name"), "must not be empty"));
    }
    let trigger = build_trigger(ctx, &f("trigger"), &e.trigger, names)?;
    if e.actions.is_empty() {
        return Err(ctx.err(f("actions"), "an event needs at least one action"));
    }
    let mut actions = Vec::with_capacity(e.actions.len());
    for (j, a) in e.actions.iter().enumerate() {
        let af = format!("events[{i}].actions[{j}]");
        actions.push(build_action(ctx, &af, a, names, initial)?);
    }
    Ok(Event {
        name: e.name.clone(),
        trigger,
        delay: ctx.non_negative(&f("delay_s"), e.delay_s)?,
        actions,
    })
}

fn build_trigger(
    ctx: &Ctx,
    field: &str,
    t: &TriggerFile,
    names: &HashMap<String, usize>,
) -> Result<Trigger, ScenarioError> {
    let f = |k: &str| format!("{field}.{k}");
    let kind = t.kind.as_str();
    let given = [
        ("at", t.at.is_some()),
        ("point", t.point.is_some()),
        ("object", t.object.is_some()),
        ("distance", t.distance.is_some()),
        ("from", t.from.is_some()),
        ("to", t.to.is_some()),
    ];
    Ok(match kind {
        "time" => {
            only(ctx, field, kind, &given, &["at"])?;
            Trigger::AtTime {
                time: ctx.non_negative(&f("at"), required(ctx, f("at"), kind, t.at)?)?,
            }
        }
        "robot_near" => {
            only(ctx, field, kind, &given, &["point", "distance"])?;
            Trigger::RobotNearPoint {
                point: ctx.point(&f("point"), required(ctx, f("point"), kind, t.point)?)?,
                distance: ctx
                    .positive(&f("distance"), required(ctx, f("distance"), kind, t.distance)?)?,
            }
        }
        "robot_near_object" => {
            only(ctx, field, kind, &given, &["object", "distance"])?;
            let name = t
                .object
                .as_deref()
                .ok_or_else(|| ctx.err(f("object"), format!("required for type {kind:?}")))?;
            Trigger::RobotNearObject {
                object: lookup(ctx, &f("object"), name, names)?,
                distance: ctx.non_negative(
                    &f("distance"),
                    required(ctx, f("distance"), kind, t.distance)?,
                )?,
            }
        }
        "robot_crosses" => {
            only(ctx, field, kind, &given, &["from", "to"])?;
            let from = ctx.point(&f("from"), required(ctx, f("from"), kind, t.from)?)?;
            let to = ctx.point(&f("to"), required(ctx, f("to"), kind, t.to)?)?;
            if from.distance(to) <= 0.0 {
                return Err(ctx.err(f("to"), "must differ from `from`"));
            }
            Trigger::RobotCrossesLine { from, to }
        }
        other => {
            return Err(ctx.err(
                f("type"),
                format!(
                    "{other:?} is not one of \"time\", \"robot_near\", \"robot_near_object\", \"robot_crosses\""
                ),
            ));
        }
    })
}

fn build_action(
    ctx: &Ctx,
    af: &str,
    a: &ActionFile,
    names: &HashMap<String, usize>,
    initial: &[Object],
) -> Result<ScheduledAction, ScenarioError> {
    let f = |k: &str| format!("{af}.{k}");
    let kind = a.kind.as_str();
    let given = [
        ("to_yaw_deg", a.to_yaw_deg.is_some()),
        ("speed_deg_s", a.speed_deg_s.is_some()),
        ("to", a.to.is_some()),
        ("by", a.by.is_some()),
        ("speed", a.speed.is_some()),
        ("label", a.label.is_some()),
        ("z", a.z.is_some()),
        ("shape", a.shape.is_some()),
        ("color", a.color.is_some()),
        ("attributes", a.attributes.is_some()),
        ("part_of", a.part_of.is_some()),
        ("solid", a.solid.is_some()),
        ("sign", a.sign.is_some()),
        ("remove_sign", a.remove_sign.is_some()),
    ];
    let index = lookup(ctx, &f("object"), &a.object, names)?;
    let action = match kind {
        "rotate" => {
            only(ctx, af, kind, &given, &["to_yaw_deg", "speed_deg_s"])?;
            Action::Rotate {
                object: index,
                to_yaw: ctx
                    .finite(&f("to_yaw_deg"), required(ctx, f("to_yaw_deg"), kind, a.to_yaw_deg)?)?
                    .to_radians(),
                speed: ctx
                    .positive(
                        &f("speed_deg_s"),
                        required(ctx, f("speed_deg_s"), kind, a.speed_deg_s)?,
                    )?
                    .to_radians(),
            }
        }
        "move" => {
            only(ctx, af, kind, &given, &["to", "by", "speed"])?;
            let target = match (a.to, a.by) {
                (Some(t), None) => ctx.point(&f("to"), t)?,
                (None, Some(b)) => initial[index].position + ctx.point(&f("by"), b)?,
                _ => return Err(ctx.err(af, "give exactly one of `to` and `by`")),
            };
            Action::Move {
                object: index,
                to: target,
                speed: ctx.positive(&f("speed"), required(ctx, f("speed"), kind, a.speed)?)?,
            }
        }
        "set" => {
            only(
                ctx,
                af,
                kind,
                &given,
                &[
                    "label",
                    "z",
                    "shape",
                    "color",
                    "attributes",
                    "part_of",
                    "solid",
                    "sign",
                    "remove_sign",
                ],
            )?;
            Action::Set {
                object: index,
                changes: build_changes(ctx, af, a, index, names, initial)?,
            }
        }
        "show" | "hide" => {
            only(ctx, af, kind, &given, &[])?;
            if kind == "show" {
                Action::Show { object: index }
            } else {
                Action::Hide { object: index }
            }
        }
        other => {
            return Err(ctx.err(
                f("type"),
                format!(
                    "{other:?} is not one of \"rotate\", \"move\", \"set\", \"show\", \"hide\""
                ),
            ));
        }
    };
    Ok(ScheduledAction { delay: ctx.non_negative(&f("delay_s"), a.delay_s)?, action })
}

fn build_changes(
    ctx: &Ctx,
    af: &str,
    a: &ActionFile,
    index: usize,
    names: &HashMap<String, usize>,
    initial: &[Object],
) -> Result<ObjectChanges, ScenarioError> {
    let f = |k: &str| format!("{af}.{k}");
    if a.label.as_deref().is_some_and(|l| l.trim().is_empty()) {
        return Err(ctx.err(f("label"), "must not be empty"));
    }
    let z = a.z.map(|z| ctx.z_range(&f("z"), z)).transpose()?;
    let shape = a.shape.as_ref().map(|s| build_shape(ctx, &f("shape"), s)).transpose()?;
    let part_of = match a.part_of.as_deref() {
        None => None,
        Some("") => Some(None),
        Some(p) => {
            let pi = lookup(ctx, &f("part_of"), p, names)?;
            if pi == index {
                return Err(ctx.err(f("part_of"), "an object cannot be part of itself"));
            }
            Some(Some(pi))
        }
    };
    let remove_sign = a.remove_sign.unwrap_or(false);
    let sign = match (&a.sign, remove_sign) {
        (Some(_), true) => return Err(ctx.err(f("sign"), "give either `sign` or `remove_sign`")),
        (Some(s), false) => {
            // Checked against the shape and height the object has in the file unless
            // this action changes them.
            let o = &initial[index];
            let check_shape = shape.clone().unwrap_or_else(|| o.shape.clone());
            let check_z = z.unwrap_or((o.z_min, o.z_max));
            Some(Some(build_sign(ctx, &f("sign"), s, &check_shape, check_z)?))
        }
        (None, true) => Some(None),
        (None, false) => None,
    };
    Ok(ObjectChanges {
        label: a.label.clone(),
        z,
        shape,
        color: a.color,
        attributes: a.attributes.as_ref().map(attributes).unwrap_or_default(),
        part_of,
        solid: a.solid,
        sign,
    })
}

fn auto_bounds(objects: &[Object]) -> Option<(Vec2, Vec2)> {
    let mut it = objects.iter().map(|o| o.placed().bounds());
    let first = it.next()?;
    Some(it.fold(first, |(lo, hi), (a, b)| {
        (Vec2::new(lo.x.min(a.x), lo.y.min(a.y)), Vec2::new(hi.x.max(b.x), hi.y.max(b.y)))
    }))
}

fn check_robot(ctx: &Ctx, r: &crate::robot::RobotConfig) -> Result<(), ScenarioError> {
    ctx.positive("robot.radius", r.radius)?;
    ctx.positive("robot.height", r.height)?;
    let l = &r.limits;
    ctx.non_negative("robot.limits.max_forward", l.max_forward)?;
    ctx.non_negative("robot.limits.max_backward", l.max_backward)?;
    ctx.non_negative("robot.limits.max_lateral", l.max_lateral)?;
    ctx.non_negative("robot.limits.max_angular", l.max_angular)?;
    if l.max_linear_accel.is_nan() || l.max_linear_accel < 0.0 {
        return Err(ctx.err("robot.limits.max_linear_accel", "must be zero or positive"));
    }
    if l.max_angular_accel.is_nan() || l.max_angular_accel < 0.0 {
        return Err(ctx.err("robot.limits.max_angular_accel", "must be zero or positive"));
    }
    let c = &r.camera;
    ctx.finite("robot.camera.x", c.x)?;
    ctx.finite("robot.camera.y", c.y)?;
    ctx.positive("robot.camera.z", c.z)?;
    let pitch = ctx.finite("robot.camera.pitch_deg", c.pitch_deg)?;
    if pitch.abs() >= 89.0 {
        return Err(ctx.err("robot.camera.pitch_deg", "must lie within -89..89 degrees"));
    }
    ctx.finite("robot.camera.yaw_deg", c.yaw_deg)?;
    Ok(())
}

fn build_route(
    ctx: &Ctx,
    i: usize,
    r: &RouteFile,
    bounds: (Vec2, Vec2),
    objects: &[Object],
) -> Result<Route, ScenarioError> {
    let f = |k: &str| format!("routes[{i}].{k}");
    if r.name.trim().is_empty() {
        return Err(ctx.err(f("name"), "must not be empty"));
    }
    let start = ctx.point(&f("start.position"), r.start.position)?;
    let goal = ctx.point(&f("goal"), r.goal)?;
    let inside =
        |p: Vec2| p.x >= bounds.0.x && p.x <= bounds.1.x && p.y >= bounds.0.y && p.y <= bounds.1.y;
    if !inside(start) {
        return Err(ctx.err(f("start.position"), "lies outside the world bounds"));
    }
    if !inside(goal) {
        return Err(ctx.err(f("goal"), "lies outside the world bounds"));
    }
    for (name, p) in [("start.position", start), ("goal", goal)] {
        if let Some(o) = objects.iter().find(|o| o.visible && o.solid && o.placed().contains(p)) {
            return Err(ctx.err(f(name), format!("lies inside object {:?}", o.name)));
        }
    }
    Ok(Route {
        name: r.name.clone(),
        start: Pose2::new(
            start.x,
            start.y,
            ctx.finite(&f("start.yaw_deg"), r.start.yaw_deg)?.to_radians(),
        ),
        goal,
        goal_tolerance: ctx.positive(&f("goal_tolerance"), r.goal_tolerance.unwrap_or(0.3))?,
        time_limit_s: ctx.positive(&f("time_limit_s"), r.time_limit_s)?,
    })
}
