//! Bearer-token check for the HTTP API: `Authorization: Bearer TOKEN`, or
//! `?access_token=TOKEN` for what a browser loads by URL (the dashboard page).

use axum::http::{HeaderMap, Uri};

/// Compares in time independent of where the first difference is.
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Whether a request carries the expected token.
pub fn authorized(expected: &str, headers: &HeaderMap, uri: &Uri) -> bool {
    let from_header = headers
        .get(axum::http::header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .map(str::trim);
    if from_header.is_some_and(|t| same(t.as_bytes(), expected.as_bytes())) {
        return true;
    }
    uri.query()
        .into_iter()
        .flat_map(|q| q.split('&'))
        .filter_map(|pair| pair.strip_prefix("access_token="))
        .any(|t| same(t.as_bytes(), expected.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_or_query_token() {
        let mut headers = HeaderMap::new();
        let uri: Uri = "/api/v1/robots".parse().unwrap();
        assert!(!authorized("s3cret", &headers, &uri));
        headers.insert("authorization", "Bearer s3cret".parse().unwrap());
        assert!(authorized("s3cret", &headers, &uri));
        headers.insert("authorization", "Bearer s3cre".parse().unwrap());
        assert!(!authorized("s3cret", &headers, &uri));
        let uri: Uri = "/?x=1&access_token=s3cret".parse().unwrap();
        assert!(authorized("s3cret", &HeaderMap::new(), &uri));
    }
}
