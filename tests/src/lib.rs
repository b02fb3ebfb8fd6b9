//! Helpers shared by LaC's end-to-end tests that run several processes together.
