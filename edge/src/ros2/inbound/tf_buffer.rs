//! A TF buffer as tf2 keeps one: static transforms and per-edge histories of dynamic ones,
//! looked up between any two frames of the tree at a time stamp, each dynamic edge
//! interpolated between its two neighbouring stamps (linear translation, slerp rotation).

use std::collections::{BTreeMap, VecDeque};

use lac_shared::Pose3;

/// Most frames followed from a frame up to the tree's root (guards against cycles).
const MAX_CHAIN: usize = 64;
/// Most samples kept per dynamic edge, beside the time window.
const MAX_SAMPLES_PER_EDGE: usize = 4096;

/// Why a lookup gave no transform.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LookupError {
    /// The stamp is later than the newest sample of an edge, or the frames are not yet
    /// connected: a later message may still answer.
    NotYet(String),
    /// The stamp is earlier than the oldest sample kept: it never will be answered.
    Past(String),
}

#[derive(Debug, Clone)]
enum Edge {
    Static(Pose3),
    Dynamic(VecDeque<(f64, Pose3)>),
}

/// Transforms `child -> parent` by child frame (each frame has one parent, as in tf2).
#[derive(Debug, Clone)]
pub struct TfBuffer {
    edges: BTreeMap<String, (String, Edge)>,
    window_s: f64,
}

/// A frame name without tf1's leading slash.
pub fn frame_name(name: &str) -> &str {
    name.strip_prefix('/').unwrap_or(name)
}

impl TfBuffer {
    pub fn new(window_s: f64) -> Self {
        Self { edges: BTreeMap::new(), window_s }
    }

    /// Sets the static transform of `child` in `parent`.
    pub fn set_static(&mut self, parent: &str, child: &str, pose: Pose3) {
        self.edges.insert(
            frame_name(child).to_owned(),
            (frame_name(parent).to_owned(), Edge::Static(pose)),
        );
    }

    /// Adds a dynamic sample of `child` in `parent` at `stamp`. Samples may come out of
    /// order; they are kept sorted, within the window behind the newest.
    pub fn add(&mut self, parent: &str, child: &str, stamp: f64, pose: Pose3) {
        let (parent, child) = (frame_name(parent), frame_name(child));
        let entry = self
            .edges
            .entry(child.to_owned())
            .or_insert_with(|| (parent.to_owned(), Edge::Dynamic(VecDeque::new())));
        if entry.0 != parent || matches!(entry.1, Edge::Static(_)) {
            // A frame re-parented (or a static edge turned dynamic): start its history anew.
            *entry = (parent.to_owned(), Edge::Dynamic(VecDeque::new()));
        }
        let Edge::Dynamic(samples) = &mut entry.1 else { return };
        let at = samples.partition_point(|(t, _)| *t < stamp);
        if samples.get(at).is_some_and(|(t, _)| *t == stamp) {
            samples[at].1 = pose;
        } else {
            samples.insert(at, (stamp, pose));
        }
        let newest = samples.back().map_or(stamp, |(t, _)| *t);
        while samples.len() > MAX_SAMPLES_PER_EDGE
            || samples.front().is_some_and(|(t, _)| *t < newest - self.window_s)
        {
            samples.pop_front();
        }
    }

    /// The newest dynamic stamp of any edge, if any.
    pub fn newest_stamp(&self) -> Option<f64> {
        self.edges
            .values()
            .filter_map(|(_, e)| match e {
                Edge::Dynamic(s) => s.back().map(|(t, _)| *t),
                Edge::Static(_) => None,
            })
            .reduce(f64::max)
    }

    fn edge_at(&self, child: &str, stamp: f64) -> Result<(String, Pose3), LookupError> {
        let Some((parent, edge)) = self.edges.get(child) else {
            return Err(LookupError::NotYet(format!("no transform has child frame {child:?}")));
        };
        let pose = match edge {
            Edge::Static(pose) => *pose,
            Edge::Dynamic(samples) => interpolate(samples, stamp).map_err(|e| match e {
                Side::After(newest) => LookupError::NotYet(format!(
                    "{parent} -> {child}: stamp {stamp:.6} is after the newest transform {newest:.6}"
                )),
                Side::Before(oldest) => LookupError::Past(format!(
                    "{parent} -> {child}: stamp {stamp:.6} is before the oldest transform kept {oldest:.6}"
                )),
            })?,
        };
        Ok((parent.clone(), pose))
    }

    /// Frames from `frame` up to the root.
    fn ancestors(&self, frame: &str) -> Vec<String> {
        let mut chain = vec![frame.to_owned()];
        while chain.len() < MAX_CHAIN {
            let Some((parent, _)) = self.edges.get(chain.last().map_or("", String::as_str)) else {
                break;
            };
            if chain.contains(parent) {
                break;
            }
            chain.push(parent.clone());
        }
        chain
    }

    /// The pose of `frame` in its ancestor `ancestor` at `stamp` (maps `frame` points into
    /// `ancestor`).
    fn up_to(&self, frame: &str, ancestor: &str, stamp: f64) -> Result<Pose3, LookupError> {
        let mut pose = Pose3::IDENTITY;
        let mut current = frame.to_owned();
        while current != ancestor {
            let (parent, edge) = self.edge_at(&current, stamp)?;
            pose = edge.compose(&pose);
            current = parent;
        }
        Ok(pose)
    }

    /// The pose of `source` in `target` at `stamp`: `p_target = T * p_source`.
    pub fn lookup(&self, target: &str, source: &str, stamp: f64) -> Result<Pose3, LookupError> {
        let (target, source) = (frame_name(target), frame_name(source));
        if target == source {
            return Ok(Pose3::IDENTITY);
        }
        let up_source = self.ancestors(source);
        let up_target = self.ancestors(target);
        let Some(common) = up_source.iter().find(|f| up_target.contains(f)) else {
            return Err(LookupError::NotYet(format!(
                "frames {target:?} and {source:?} are not connected (roots {:?} and {:?})",
                up_target.last().map_or("", String::as_str),
                up_source.last().map_or("", String::as_str)
            )));
        };
        let source_in_common = self.up_to(source, common, stamp)?;
        let target_in_common = self.up_to(target, common, stamp)?;
        Ok(target_in_common.inverse().compose(&source_in_common))
    }
}

enum Side {
    Before(f64),
    After(f64),
}

fn interpolate(samples: &VecDeque<(f64, Pose3)>, stamp: f64) -> Result<Pose3, Side> {
    let (Some(&(first, first_pose)), Some(&(last, _))) = (samples.front(), samples.back()) else {
        return Err(Side::After(f64::NEG_INFINITY));
    };
    if stamp < first {
        return Err(Side::Before(first));
    }
    if stamp > last {
        return Err(Side::After(last));
    }
    if stamp == first {
        return Ok(first_pose);
    }
    let at = samples.partition_point(|(t, _)| *t < stamp);
    let (t1, p1) = samples[at];
    if t1 == stamp || at == 0 {
        return Ok(p1);
    }
    let (t0, p0) = samples[at - 1];
    Ok(interpolate_pose(&p0, &p1, (stamp - t0) / (t1 - t0)))
}

/// `p0` to `p1` at fraction `s`: translation linearly, rotation by slerp (shortest arc).
pub fn interpolate_pose(p0: &Pose3, p1: &Pose3, s: f64) -> Pose3 {
    let lerp = |a: f64, b: f64| a + (b - a) * s;
    let translation = [
        lerp(p0.translation[0], p1.translation[0]),
        lerp(p0.translation[1], p1.translation[1]),
        lerp(p0.translation[2], p1.translation[2]),
    ];
    Pose3 { translation, rotation: slerp(p0.rotation, p1.rotation, s) }
}

fn slerp(a: [f64; 4], b: [f64; 4], s: f64) -> [f64; 4] {
    let mut dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    let mut b = b;
    if dot < 0.0 {
        dot = -dot;
        b = b.map(|v| -v);
    }
    let (wa, wb) = if dot > 0.9995 {
        (1.0 - s, s)
    } else {
        let theta = dot.clamp(-1.0, 1.0).acos();
        let sin = theta.sin();
        (((1.0 - s) * theta).sin() / sin, (s * theta).sin() / sin)
    };
    let q = [0, 1, 2, 3].map(|i| wa * a[i] + wb * b[i]);
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 0.0 { q.map(|v| v / norm) } else { a }
}
