//! The set of cloud liveliness tokens alive now: the link is up while at least one
//! cloud's token is present, whichever clouds come and go.

use std::collections::BTreeSet;

#[derive(Debug, Default)]
pub(super) struct CloudTokens {
    alive: BTreeSet<String>,
}

impl CloudTokens {
    /// Applies one token change; `Some(up)` when the link state changed.
    pub(super) fn change(&mut self, key: String, alive: bool) -> Option<bool> {
        let was_up = !self.alive.is_empty();
        if alive {
            self.alive.insert(key);
        } else {
            self.alive.remove(&key);
        }
        let up = !self.alive.is_empty();
        (up != was_up).then_some(up)
    }

    pub(super) fn count(&self) -> usize {
        self.alive.len()
    }
}
