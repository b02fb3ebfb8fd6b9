//! Errors of the simulated VLM, applied to what the scene oracle read before it writes
//! its answers: missed hazards, a harmless object named a hazard, anxiety one level off,
//! paraphrased labels, wrapped answers, and the latency the answers take.

use lac_reason::oracle_answer::{AnswerStyle, EvaluatorShape, Finding, SceneReading, Wrapping};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::profile::{LatencyModel, VlmErrorParams};

/// Reasoning given for a harmless object the model wrongly calls a hazard.
const FALSE_HAZARD_REASONING: &str = "It might move or be moved into the robot's path.";

/// One level up or down, reflected at the ends so the score stays within 1..3.
pub fn off_by_one(anxiety: u8, up: bool) -> u8 {
    match (anxiety, up) {
        (a, _) if a <= 1 => 2,
        (a, _) if a >= 3 => 2,
        (a, true) => a + 1,
        (a, false) => a - 1,
    }
}

/// The reading as an erring VLM would give it, and the form of its answers.
pub fn perturb(
    params: &VlmErrorParams,
    reading: &SceneReading,
    rng: &mut impl Rng,
) -> (SceneReading, AnswerStyle) {
    let mut out = SceneReading {
        object_list: reading.object_list.clone(),
        hazards: Vec::with_capacity(reading.hazards.len() + 1),
        harmless: reading.harmless.clone(),
    };
    for finding in &reading.hazards {
        if rng.random_bool(params.miss_rate) {
            continue;
        }
        let mut finding = finding.clone();
        if rng.random_bool(params.anxiety_off_by_one_rate) {
            finding.anxiety = off_by_one(finding.anxiety, rng.random_bool(0.5));
        }
        if !finding.synonyms.is_empty() && rng.random_bool(params.paraphrase_rate) {
            let k = rng.random_range(0..finding.synonyms.len());
            finding.label = finding.synonyms[k].clone();
        }
        out.hazards.push(finding);
    }
    if !reading.harmless.is_empty() && rng.random_bool(params.false_hazard_rate) {
        let k = rng.random_range(0..reading.harmless.len());
        out.hazards.push(Finding {
            label: reading.harmless[k].clone(),
            anxiety: rng.random_range(1..=3),
            reasoning: FALSE_HAZARD_REASONING.into(),
            synonyms: Vec::new(),
            reach_m: None,
        });
    }
    let wrapping = if rng.random_bool(params.wrapped_answer_rate) {
        if rng.random_bool(0.5) { Wrapping::Fenced } else { Wrapping::Prose }
    } else {
        Wrapping::Plain
    };
    let evaluator = EvaluatorShape::ALL[rng.random_range(0..EvaluatorShape::ALL.len())];
    (out, AnswerStyle { wrapping, evaluator })
}

/// The modelled latency of one reasoning cycle (seconds, never negative) around
/// `median_s`: uniform within `± jitter_s`, or log-normal with median `median_s`.
pub fn sample_latency(
    params: &VlmErrorParams,
    median_s: f64,
    jitter_s: f64,
    rng: &mut impl Rng,
) -> f64 {
    let latency = match params.latency {
        LatencyModel::Uniform => median_s + rng.random_range(-1.0..=1.0) * jitter_s,
        LatencyModel::Lognormal => {
            let n: f64 = StandardNormal.sample(rng);
            median_s * (params.latency_log_sigma * n).exp()
        }
    };
    latency.max(0.0)
}
