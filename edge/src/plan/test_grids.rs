//! Shared proptest strategies for the planner's unit tests: random cell values with free
//! cells most common, some costed and some impassable.

use proptest::prelude::*;

/// One raw cell value: free (60 %), a cost below 0.9 (30 %) or impassable (10 %).
pub(super) fn cell_value() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![6 => Just(0.0f32), 3 => 0.0f32..0.9, 1 => Just(1.0f32)]
}
