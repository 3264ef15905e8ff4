//! A fake chat-completions endpoint for the language-model translator's tests: a server on
//! 127.0.0.1 that answers one connection per reply, in order, and records the requests; the
//! recorded answers live in `data/llm-recordings/`.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde_json::Value;

/// The recorded answer `data/llm-recordings/{name}`.
pub fn llm_recording(name: &str) -> String {
    let path = crate::data("llm-recordings").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// What the server does with one connection.
#[derive(Debug)]
pub enum Reply {
    /// Status and body.
    Send(u16, String),
    /// The body, after a pause.
    Slow(Duration, String),
}

/// A request as the server received it.
#[derive(Debug)]
pub struct Received {
    /// `POST /v1/chat/completions HTTP/1.1`.
    pub request_line: String,
    /// The headers, as received.
    pub headers: Vec<(String, String)>,
    /// The request body as JSON (null when it is not JSON).
    pub body: Value,
}

impl Received {
    /// The value of header `name` (any case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
}

/// A server on a free port that answers one connection per reply, in order; the base URL and
/// the requests it received.
pub fn serve(replies: Vec<Reply>) -> (String, Arc<Mutex<Vec<Received>>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let base = format!("http://{}/v1", listener.local_addr().unwrap());
    let received = Arc::new(Mutex::new(Vec::new()));
    let log = received.clone();
    std::thread::spawn(move || {
        for reply in replies {
            let Ok((stream, _)) = listener.accept() else {
                return;
            };
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            let mut request_line = String::new();
            reader.read_line(&mut request_line).unwrap();
            let mut headers = Vec::new();
            loop {
                let mut line = String::new();
                reader.read_line(&mut line).unwrap();
                let line = line.trim_end();
                if line.is_empty() {
                    break;
                }
                let (k, v) = line.split_once(':').unwrap();
                headers.push((k.trim().to_string(), v.trim().to_string()));
            }
            let length: usize = headers
                .iter()
                .find(|(k, _)| k.eq_ignore_ascii_case("content-length"))
                .map_or(0, |(_, v)| v.parse().unwrap());
            let mut body = vec![0; length];
            reader.read_exact(&mut body).unwrap();
            log.lock().unwrap().push(Received {
                request_line: request_line.trim_end().to_string(),
                headers,
                body: serde_json::from_slice(&body).unwrap_or(Value::Null),
            });
            let (status, body) = match reply {
                Reply::Send(status, body) => (status, body),
                Reply::Slow(pause, body) => {
                    std::thread::sleep(pause);
                    (200, body)
                }
            };
            let mut stream = stream;
            let head = format!(
                "HTTP/1.1 {status} X\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                body.len()
            );
            // The client may have gone (time-out, size limit): ignore write errors.
            let _ = stream
                .write_all(head.as_bytes())
                .and_then(|_| stream.write_all(body.as_bytes()));
        }
    });
    (base, received)
}

/// A server that answers one connection per body with HTTP 200, in order; its base URL.
pub fn serve_ok(bodies: Vec<String>) -> String {
    serve(bodies.into_iter().map(|b| Reply::Send(200, b)).collect()).0
}
