//! One OpenAI-compatible chat-completion request: system prompt, user text with the
//! image as a base64 `data:image/jpeg` URL, optional follow-up turns, and the
//! `response_format` that asks for JSON (strict schema, plain JSON mode, or none).

use base64::Engine;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// How the request asks the server for JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResponseFormatMode {
    /// `{"type": "json_schema", "json_schema": {"strict": true, ...}}` (OpenAI, vLLM, recent Ollama/llama.cpp).
    #[default]
    JsonSchema,
    /// `{"type": "json_object"}` for servers without schema support.
    JsonObject,
    /// No `response_format` at all; the prompt alone asks for JSON.
    None,
}

/// The author of a follow-up turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Assistant,
    User,
}

/// A chat-completion request, independent of the endpoint it is sent to.
#[derive(Debug, Clone)]
pub struct ChatRequest {
    pub model: String,
    pub system: String,
    pub user_text: String,
    /// `data:image/jpeg;base64,...`, built once by [`ChatRequest::jpeg_data_url`].
    pub image_data_url: Option<String>,
    /// Turns after the first user message (used to re-ask after an unusable answer).
    pub follow_up: Vec<(Role, String)>,
    pub format: ResponseFormatMode,
    /// Name and JSON schema of the expected answer (used by `JsonSchema` mode).
    pub schema_name: String,
    pub schema: Value,
    pub temperature: f64,
    pub max_tokens: u32,
}

impl ChatRequest {
    /// Encodes JPEG bytes as a data URL.
    pub fn jpeg_data_url(jpeg: &[u8]) -> String {
        let mut url = String::with_capacity(23 + jpeg.len() * 4 / 3 + 4);
        url.push_str("data:image/jpeg;base64,");
        base64::engine::general_purpose::STANDARD.encode_string(jpeg, &mut url);
        url
    }

    /// The JSON body of `POST {base}/chat/completions`.
    pub fn body(&self) -> Value {
        let mut user_content = vec![json!({ "type": "text", "text": self.user_text })];
        if let Some(url) = &self.image_data_url {
            user_content.push(json!({ "type": "image_url", "image_url": { "url": url } }));
        }
        let mut messages = vec![
            json!({ "role": "system", "content": self.system }),
            json!({ "role": "user", "content": user_content }),
        ];
        for (role, text) in &self.follow_up {
            let role = match role {
                Role::Assistant => "assistant",
                Role::User => "user",
            };
            messages.push(json!({ "role": role, "content": text }));
        }
        let mut body = json!({
            "model": self.model,
            "messages": messages,
            "temperature": self.temperature,
            "max_tokens": self.max_tokens,
            "stream": false,
        });
        let format = match self.format {
            ResponseFormatMode::JsonSchema => Some(json!({
                "type": "json_schema",
                "json_schema": { "name": self.schema_name, "strict": true, "schema": self.schema },
            })),
            ResponseFormatMode::JsonObject => Some(json!({ "type": "json_object" })),
            ResponseFormatMode::None => None,
        };
        if let (Some(format), Some(map)) = (format, body.as_object_mut()) {
            map.insert("response_format".into(), format);
        }
        body
    }
}

/// The parts of a chat-completion response the reasoner uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ChatAnswer {
    /// `choices[0].message.content`.
    pub content: String,
    /// The model the server says answered (falls back to the requested one).
    pub model: String,
    /// `choices[0].finish_reason`, e.g. `stop` or `length`.
    pub finish_reason: Option<String>,
}

/// Why a response body is not a usable chat completion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnswerError {
    #[error("response is not JSON: {0}")]
    NotJson(String),
    #[error("response has no choices[0].message")]
    NoChoice,
    #[error("the model refused: {0}")]
    Refusal(String),
    #[error("choices[0].message.content is empty or missing")]
    NoContent,
}

/// Reads `choices[0].message` from a response body.
pub fn parse_answer(body: &[u8], requested_model: &str) -> Result<ChatAnswer, AnswerError> {
    let value: Value =
        serde_json::from_slice(body).map_err(|e| AnswerError::NotJson(e.to_string()))?;
    let choice = value.get("choices").and_then(|c| c.get(0)).ok_or(AnswerError::NoChoice)?;
    let message = choice.get("message").ok_or(AnswerError::NoChoice)?;
    if let Some(refusal) = message.get("refusal").and_then(Value::as_str).filter(|r| !r.is_empty())
    {
        return Err(AnswerError::Refusal(refusal.chars().take(200).collect()));
    }
    let content = match message.get("content") {
        Some(Value::String(text)) => text.clone(),
        // Some servers return content as a list of parts.
        Some(Value::Array(parts)) => parts
            .iter()
            .filter_map(|p| p.get("text").and_then(Value::as_str))
            .collect::<Vec<_>>()
            .join(""),
        _ => String::new(),
    };
    if content.trim().is_empty() {
        return Err(AnswerError::NoContent);
    }
    let model = value
        .get("model")
        .and_then(Value::as_str)
        .filter(|m| !m.is_empty())
        .unwrap_or(requested_model);
    Ok(ChatAnswer {
        content,
        model: model.to_owned(),
        finish_reason: choice.get("finish_reason").and_then(Value::as_str).map(str::to_owned),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn request(format: ResponseFormatMode) -> ChatRequest {
        ChatRequest {
            model: "m".into(),
            system: "sys".into(),
            user_text: "look".into(),
            image_data_url: Some(ChatRequest::jpeg_data_url(&[0xff, 0xd8, 0xff])),
            follow_up: vec![(Role::Assistant, "bad".into()), (Role::User, "again".into())],
            format,
            schema_name: "answer".into(),
            schema: json!({"type": "object"}),
            temperature: 0.1,
            max_tokens: 64,
        }
    }

    #[test]
    fn body_carries_image_turns_and_schema() {
        let body = request(ResponseFormatMode::JsonSchema).body();
        assert_eq!(body["messages"][0]["role"], "system");
        assert_eq!(
            body["messages"][1]["content"][1]["image_url"]["url"],
            "data:image/jpeg;base64,/9j/"
        );
        assert_eq!(body["messages"][2]["role"], "assistant");
        assert_eq!(body["messages"][3]["content"], "again");
        assert_eq!(body["response_format"]["json_schema"]["strict"], true);
        assert_eq!(
            request(ResponseFormatMode::JsonObject).body()["response_format"]["type"],
            "json_object"
        );
        assert!(request(ResponseFormatMode::None).body().get("response_format").is_none());
    }

    #[test]
    fn answers_and_their_failures() {
        let ok = br#"{"model":"served","choices":[{"message":{"content":"{}"},"finish_reason":"stop"}]}"#;
        let answer = parse_answer(ok, "asked").unwrap();
        assert_eq!((answer.content.as_str(), answer.model.as_str()), ("{}", "served"));
        let parts =
            br#"{"choices":[{"message":{"content":[{"type":"text","text":"a"},{"text":"b"}]}}]}"#;
        assert_eq!(parse_answer(parts, "asked").unwrap().content, "ab");
        assert_eq!(parse_answer(parts, "asked").unwrap().model, "asked");
        assert_eq!(parse_answer(b"{}", "m"), Err(AnswerError::NoChoice));
        assert!(matches!(parse_answer(b"<html>", "m"), Err(AnswerError::NotJson(_))));
        let refusal = br#"{"choices":[{"message":{"content":null,"refusal":"no"}}]}"#;
        assert_eq!(parse_answer(refusal, "m"), Err(AnswerError::Refusal("no".into())));
        let empty = br#"{"choices":[{"message":{"content":"  "}}]}"#;
        assert_eq!(parse_answer(empty, "m"), Err(AnswerError::NoContent));
    }

    proptest! {
        #[test]
        fn parse_answer_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
            let _ = parse_answer(&bytes, "m");
        }
    }
}
