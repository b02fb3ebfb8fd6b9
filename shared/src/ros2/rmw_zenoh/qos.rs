//! QoS profiles and their encoding in rmw_zenoh liveliness tokens (`qos_to_keyexpr` and
//! `keyexpr_to_qos` in liveliness_utils.cpp): six `:`-separated parts
//! `reliability:durability:history,depth:deadline_s,deadline_ns:lifespan_s,lifespan_ns:
//! liveliness,lease_s,lease_ns`, each value written only when it differs from
//! rmw_zenoh's default (qos.cpp), as the number of its rmw/types.h enum.

use serde::{Deserialize, Serialize};

/// `rmw_qos_reliability_policy_e`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    SystemDefault = 0,
    Reliable = 1,
    BestEffort = 2,
    Unknown = 3,
    BestAvailable = 4,
}

/// `rmw_qos_durability_policy_e`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Durability {
    SystemDefault = 0,
    TransientLocal = 1,
    Volatile = 2,
    Unknown = 3,
    BestAvailable = 4,
}

/// `rmw_qos_history_policy_e`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum History {
    SystemDefault = 0,
    KeepLast = 1,
    KeepAll = 2,
    Unknown = 3,
}

/// `rmw_qos_liveliness_policy_e` (2, manual by node, is deprecated and left out).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Liveliness {
    SystemDefault = 0,
    Automatic = 1,
    ManualByTopic = 3,
    Unknown = 4,
    BestAvailable = 5,
}

/// `rmw_time_t`: seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RmwDuration {
    pub sec: u64,
    pub nsec: u64,
}

impl RmwDuration {
    /// `RMW_DURATION_INFINITE`.
    pub const INFINITE: Self = Self { sec: 9_223_372_036, nsec: 854_775_807 };
}

/// A resolved QoS profile as rmw_zenoh puts it in a token.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct QosProfile {
    pub reliability: Reliability,
    pub durability: Durability,
    pub history: History,
    pub depth: u64,
    pub deadline: RmwDuration,
    pub lifespan: RmwDuration,
    pub liveliness: Liveliness,
    pub liveliness_lease_duration: RmwDuration,
}

impl Default for QosProfile {
    /// rmw_zenoh's default profile (qos.cpp, Jazzy): keep last 42, reliable, volatile,
    /// infinite deadline, lifespan and lease, automatic liveliness.
    fn default() -> Self {
        Self {
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            history: History::KeepLast,
            depth: 42,
            deadline: RmwDuration::INFINITE,
            lifespan: RmwDuration::INFINITE,
            liveliness: Liveliness::Automatic,
            liveliness_lease_duration: RmwDuration::INFINITE,
        }
    }
}

impl QosProfile {
    /// rclcpp's default for publishers and subscriptions (`QoS(10)`): keep last 10,
    /// reliable, volatile.
    pub fn keep_last(depth: u64) -> Self {
        Self { depth, ..Self::default() }
    }

    /// Keep last `depth`, reliable, transient local: what late joiners get the last
    /// samples of (a latched map).
    pub fn transient_local(depth: u64) -> Self {
        Self { depth, durability: Durability::TransientLocal, ..Self::default() }
    }

    /// The token encoding, e.g. `::,10:,:,:,,` for [`QosProfile::keep_last`]`(10)`.
    pub fn to_keyexpr(&self) -> String {
        let d = Self::default();
        let num =
            |differs: bool, value: u64| if differs { value.to_string() } else { String::new() };
        format!(
            "{}:{}:{},{}:{},{}:{},{}:{},{},{}",
            num(self.reliability != d.reliability, self.reliability as u64),
            num(self.durability != d.durability, self.durability as u64),
            num(self.history != d.history, self.history as u64),
            num(self.depth != d.depth, self.depth),
            num(self.deadline.sec != d.deadline.sec, self.deadline.sec),
            num(self.deadline.nsec != d.deadline.nsec, self.deadline.nsec),
            num(self.lifespan.sec != d.lifespan.sec, self.lifespan.sec),
            num(self.lifespan.nsec != d.lifespan.nsec, self.lifespan.nsec),
            num(self.liveliness != d.liveliness, self.liveliness as u64),
            num(
                self.liveliness_lease_duration.sec != d.liveliness_lease_duration.sec,
                self.liveliness_lease_duration.sec
            ),
            num(
                self.liveliness_lease_duration.nsec != d.liveliness_lease_duration.nsec,
                self.liveliness_lease_duration.nsec
            ),
        )
    }

    /// Parses a token's QoS part; empty values are the defaults. `None` when it is not
    /// rmw_zenoh's format.
    pub fn from_keyexpr(text: &str) -> Option<Self> {
        let d = Self::default();
        let parts: Vec<&str> = text.split(':').collect();
        let [reliability, durability, history, deadline, lifespan, liveliness] = parts[..] else {
            return None;
        };
        let pair = |s: &str| -> Option<(Option<u64>, Option<u64>)> {
            let (a, b) = s.split_once(',')?;
            Some((number(a)?, number(b)?))
        };
        let (history_kind, depth) = pair(history)?;
        let (deadline_s, deadline_ns) = pair(deadline)?;
        let (lifespan_s, lifespan_ns) = pair(lifespan)?;
        let mut live = liveliness.split(',');
        let (Some(kind), Some(lease_s), Some(lease_ns), None) =
            (live.next(), live.next(), live.next(), live.next())
        else {
            return None;
        };
        Some(Self {
            reliability: match number(reliability)? {
                None => d.reliability,
                Some(v) => reliability_from(v)?,
            },
            durability: match number(durability)? {
                None => d.durability,
                Some(v) => durability_from(v)?,
            },
            history: match history_kind {
                None => d.history,
                Some(v) => history_from(v)?,
            },
            depth: depth.unwrap_or(d.depth),
            deadline: RmwDuration {
                sec: deadline_s.unwrap_or(d.deadline.sec),
                nsec: deadline_ns.unwrap_or(d.deadline.nsec),
            },
            lifespan: RmwDuration {
                sec: lifespan_s.unwrap_or(d.lifespan.sec),
                nsec: lifespan_ns.unwrap_or(d.lifespan.nsec),
            },
            liveliness: match number(kind)? {
                None => d.liveliness,
                Some(v) => liveliness_from(v)?,
            },
            liveliness_lease_duration: RmwDuration {
                sec: number(lease_s)?.unwrap_or(d.liveliness_lease_duration.sec),
                nsec: number(lease_ns)?.unwrap_or(d.liveliness_lease_duration.nsec),
            },
        })
    }
}

/// `Some(None)` for an empty value, `Some(Some(n))` for digits, `None` otherwise.
fn number(s: &str) -> Option<Option<u64>> {
    if s.is_empty() {
        return Some(None);
    }
    if !s.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse().ok().map(Some)
}

fn reliability_from(v: u64) -> Option<Reliability> {
    Some(match v {
        0 => Reliability::SystemDefault,
        1 => Reliability::Reliable,
        2 => Reliability::BestEffort,
        3 => Reliability::Unknown,
        4 => Reliability::BestAvailable,
        _ => return None,
    })
}

fn durability_from(v: u64) -> Option<Durability> {
    Some(match v {
        0 => Durability::SystemDefault,
        1 => Durability::TransientLocal,
        2 => Durability::Volatile,
        3 => Durability::Unknown,
        4 => Durability::BestAvailable,
        _ => return None,
    })
}

fn history_from(v: u64) -> Option<History> {
    Some(match v {
        0 => History::SystemDefault,
        1 => History::KeepLast,
        2 => History::KeepAll,
        3 => History::Unknown,
        _ => return None,
    })
}

fn liveliness_from(v: u64) -> Option<Liveliness> {
    Some(match v {
        0 => Liveliness::SystemDefault,
        1 => Liveliness::Automatic,
        3 => Liveliness::ManualByTopic,
        4 => Liveliness::Unknown,
        5 => Liveliness::BestAvailable,
        _ => return None,
    })
}
