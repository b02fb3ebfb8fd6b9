//! Hazard reasoning: the prompts, the parsing of model answers, and the backends that
//! turn a keyframe into a hazard report (`openai`, `scene-oracle`, `replay`).

pub mod parse;
pub mod prompts;
