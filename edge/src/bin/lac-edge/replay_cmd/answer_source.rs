//! What answers the replay's keyframes, chosen from the command line: recorded reports
//! (`--reports`), a running cloud (`--cloud`), the OpenAI-compatible backend directly
//! (`--base-url`), or nothing (a LaC recording's own reports, if any).

use std::path::{Path, PathBuf};

use anyhow::Context;
use lac_edge::replay::answers::KeyframeAnswers;
use lac_edge::replay::report_log::ReportLogWriter;
use lac_edge::replay::reports::ReportSchedule;

use super::cloud::CloudReasoner;
use super::live_answers::LiveAnswers;
use super::openai::{OpenAiDirect, OpenAiOptions};
use crate::run::config::RunConfig;

/// The report log live answers are written to, in the output folder.
pub const REPORT_LOG: &str = "reports.jsonl";

/// The keyframes' answerer.
pub enum AnswerSource {
    /// Nothing answers keyframes (a LaC recording's reports still apply).
    None,
    Recorded(ReportSchedule),
    Cloud(Box<LiveAnswers<CloudReasoner>>),
    OpenAi(Box<LiveAnswers<OpenAiDirect>>),
}

/// How the command line chose.
pub enum AnswerChoice<'a> {
    None,
    Recorded(&'a Path),
    Cloud,
    OpenAi(OpenAiOptions),
}

impl AnswerSource {
    /// Opens the chosen source; live sources log into `out`/[`REPORT_LOG`].
    pub fn open(choice: AnswerChoice<'_>, config: &RunConfig, out: &Path) -> anyhow::Result<Self> {
        let log = || {
            let path = out.join(REPORT_LOG);
            ReportLogWriter::create(&path).context("the replay's report log")
        };
        Ok(match choice {
            AnswerChoice::None => Self::None,
            AnswerChoice::Recorded(path) => Self::Recorded(ReportSchedule::load(path)?),
            AnswerChoice::Cloud => {
                Self::Cloud(Box::new(LiveAnswers::new(CloudReasoner::connect(config)?, log()?)))
            }
            AnswerChoice::OpenAi(options) => {
                Self::OpenAi(Box::new(LiveAnswers::new(OpenAiDirect::new(&options)?, log()?)))
            }
        })
    }

    /// The answerer the driver asks, if any.
    pub fn answers(&mut self) -> Option<&mut dyn KeyframeAnswers> {
        match self {
            Self::None => None,
            Self::Recorded(schedule) => Some(schedule),
            Self::Cloud(live) => Some(live.as_mut()),
            Self::OpenAi(live) => Some(live.as_mut()),
        }
    }

    /// Recorded reports held (0 for live sources).
    pub fn recorded(&self) -> usize {
        match self {
            Self::Recorded(schedule) => schedule.len(),
            _ => 0,
        }
    }

    /// The report log written, for live sources.
    pub fn log_path(&self) -> Option<PathBuf> {
        match self {
            Self::Cloud(live) => Some(live.log().path().to_owned()),
            Self::OpenAi(live) => Some(live.log().path().to_owned()),
            _ => None,
        }
    }

    /// The source's name, for the summary.
    pub fn name(&self) -> &'static str {
        match self {
            Self::None => "recording",
            Self::Recorded(_) => "reports",
            Self::Cloud(_) => "cloud",
            Self::OpenAi(_) => "openai",
        }
    }
}
