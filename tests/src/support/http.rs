//! A minimal HTTP/1.1 client over a loopback TCP stream (`Connection: close`), enough to
//! read the processes' `/healthz`, `/status` and `/metrics` in tests.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// Status code and body of one response.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HttpResponse {
    pub code: u16,
    pub body: String,
}

/// Sends `method path` to 127.0.0.1:`port` with an empty body.
pub fn http_request(port: u16, method: &str, path: &str) -> std::io::Result<HttpResponse> {
    let mut stream = TcpStream::connect(("127.0.0.1", port))?;
    stream.set_read_timeout(Some(Duration::from_secs(10)))?;
    let request = format!(
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
    );
    stream.write_all(request.as_bytes())?;
    let mut response = String::new();
    stream.read_to_string(&mut response)?;
    let code = response.split(' ').nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let body = response.split_once("\r\n\r\n").map(|(_, b)| b.to_string()).unwrap_or_default();
    Ok(HttpResponse { code, body })
}

/// `GET path`.
pub fn http_get(port: u16, path: &str) -> std::io::Result<HttpResponse> {
    http_request(port, "GET", path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_code_and_body_from_a_real_socket() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("binds");
        let port = listener.local_addr().expect("has an address").port();
        let server = std::thread::spawn(move || {
            let (mut conn, _) = listener.accept().expect("accepts");
            // Read the whole head: closing with unread bytes would reset the connection.
            let mut request = Vec::new();
            let mut byte = [0u8; 1];
            while !request.ends_with(b"\r\n\r\n") {
                let n = conn.read(&mut byte).expect("reads");
                assert!(n == 1, "request head ends early: {request:?}");
                request.push(byte[0]);
            }
            let request = String::from_utf8_lossy(&request).into_owned();
            conn.write_all(b"HTTP/1.1 404 Not Found\r\nContent-Length: 4\r\n\r\nnope")
                .expect("writes");
            request
        });
        let response = http_get(port, "/healthz").expect("answers");
        assert_eq!(response, HttpResponse { code: 404, body: "nope".into() });
        assert!(server.join().expect("server ends").starts_with("GET /healthz HTTP/1.1\r\n"));
    }
}
