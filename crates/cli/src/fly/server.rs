//! A small HTTP/1.1 server on `std::net` for the cockpit page: loopback only, one short-lived
//! thread per connection, `Connection: close` after every response, bounded request sizes and
//! timeouts. No dependency is needed for the handful of requests per second a cockpit makes.
//!
//! Limits: request head ≤ 16 KiB, body ≤ 64 KiB (`Content-Length` only, no chunked bodies), 5 s
//! read and write timeouts, at most 64 connections served at once (more get `503`).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

const MAX_HEAD: usize = 16 * 1024;
const MAX_BODY: usize = 64 * 1024;
const MAX_CONNECTIONS: usize = 64;
const IO_TIMEOUT: Duration = Duration::from_secs(5);

/// A parsed request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    /// `GET`, `POST`, …
    pub method: String,
    /// The path without the query, e.g. `/api/state`.
    pub path: String,
    /// The raw query string (after `?`, empty if none).
    pub query: String,
    /// The body (empty without `Content-Length`).
    pub body: Vec<u8>,
}

impl Request {
    /// The value of query parameter `key` (no percent-decoding: the cockpit sends plain numbers).
    pub fn param(&self, key: &str) -> Option<&str> {
        self.query.split('&').filter_map(|kv| kv.split_once('=')).find(|(k, _)| *k == key).map(|(_, v)| v)
    }
}

/// A response.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Response {
    /// Status code.
    pub status: u16,
    /// `Content-Type`.
    pub content_type: &'static str,
    /// Body.
    pub body: Vec<u8>,
}

impl Response {
    /// `200` with a body.
    pub fn ok(content_type: &'static str, body: impl Into<Vec<u8>>) -> Self {
        Self { status: 200, content_type, body: body.into() }
    }

    /// `200` with a JSON body.
    pub fn json(v: &serde_json::Value) -> Self {
        Self::ok("application/json", v.to_string())
    }

    /// An error status with a plain-text message.
    pub fn error(status: u16, message: &str) -> Self {
        Self { status, content_type: "text/plain; charset=utf-8", body: message.as_bytes().to_vec() }
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        405 => "Method Not Allowed",
        413 => "Payload Too Large",
        503 => "Service Unavailable",
        _ => "Error",
    }
}

/// The request handler.
pub type Handler = Arc<dyn Fn(&Request) -> Response + Send + Sync>;

/// A running server; dropping it (or [`Server::stop`]) stops accepting connections.
pub struct Server {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for Server {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Server({})", self.addr)
    }
}

impl Server {
    /// Binds `127.0.0.1:port` (0 picks a free port) and serves `handler` on a background thread.
    ///
    /// # Errors
    /// The bind error (e.g. the port is in use).
    pub fn start(port: u16, handler: Handler) -> std::io::Result<Self> {
        let listener = TcpListener::bind(("127.0.0.1", port))?;
        listener.set_nonblocking(true)?;
        let addr = listener.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let active = Arc::new(AtomicUsize::new(0));
        let thread = std::thread::Builder::new().name("cockpit-http".into()).spawn(move || {
            while !flag.load(Ordering::Relaxed) {
                match listener.accept() {
                    Ok((stream, _)) => {
                        if active.load(Ordering::Relaxed) >= MAX_CONNECTIONS {
                            let _ = respond(stream, &Response::error(503, "too many connections"));
                            continue;
                        }
                        active.fetch_add(1, Ordering::Relaxed);
                        let (h, a) = (handler.clone(), active.clone());
                        let spawned = std::thread::Builder::new().name("cockpit-conn".into()).spawn(move || {
                            let _ = serve_one(stream, &h);
                            a.fetch_sub(1, Ordering::Relaxed);
                        });
                        if spawned.is_err() {
                            active.fetch_sub(1, Ordering::Relaxed);
                        }
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                        std::thread::sleep(Duration::from_millis(5));
                    }
                    Err(_) => std::thread::sleep(Duration::from_millis(20)),
                }
            }
        })?;
        Ok(Self { addr, stop, thread: Some(thread) })
    }

    /// The bound address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Stops accepting connections and joins the accept thread.
    pub fn stop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop();
    }
}

fn respond(mut stream: TcpStream, r: &Response) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_write_timeout(Some(IO_TIMEOUT))?;
    let head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        r.status,
        reason(r.status),
        r.content_type,
        r.body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(&r.body)?;
    stream.flush()
}

/// Reads one request; `Err(response)` for a malformed or oversized one.
fn read_request(stream: &TcpStream) -> std::io::Result<Result<Request, Response>> {
    let mut reader = BufReader::new(stream.take((MAX_HEAD + MAX_BODY) as u64));
    let mut line = String::new();
    let mut head_len = 0;
    reader.read_line(&mut line)?;
    head_len += line.len();
    let mut parts = line.split_whitespace();
    let (Some(method), Some(target)) = (parts.next(), parts.next()) else {
        return Ok(Err(Response::error(400, "malformed request line")));
    };
    let (method, target) = (method.to_string(), target.to_string());
    let mut content_length = 0usize;
    loop {
        let mut h = String::new();
        let n = reader.read_line(&mut h)?;
        head_len += n;
        if head_len > MAX_HEAD {
            return Ok(Err(Response::error(413, "request head too large")));
        }
        if n == 0 || h == "\r\n" || h == "\n" {
            break;
        }
        if let Some((k, v)) = h.split_once(':') {
            if k.trim().eq_ignore_ascii_case("content-length") {
                match v.trim().parse::<usize>() {
                    Ok(l) if l <= MAX_BODY => content_length = l,
                    Ok(_) => return Ok(Err(Response::error(413, "body too large"))),
                    Err(_) => return Ok(Err(Response::error(400, "malformed Content-Length"))),
                }
            }
        }
    }
    let mut body = vec![0u8; content_length];
    reader.read_exact(&mut body)?;
    let (path, query) = match target.split_once('?') {
        Some((p, q)) => (p.to_string(), q.to_string()),
        None => (target, String::new()),
    };
    Ok(Ok(Request { method, path, query, body }))
}

fn serve_one(stream: TcpStream, handler: &Handler) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_read_timeout(Some(IO_TIMEOUT))?;
    let response = match read_request(&stream)? {
        Ok(req) => handler(&req),
        Err(resp) => resp,
    };
    respond(stream, &response)
}

/// A minimal blocking HTTP client for loopback tests and tools: sends one request to
/// `127.0.0.1:port` and returns `(status, body)`.
///
/// # Errors
/// Connection and I/O errors, or a malformed response.
pub fn http_request(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> std::io::Result<(u16, Vec<u8>)> {
    let mut s = TcpStream::connect_timeout(&addr, IO_TIMEOUT)?;
    s.set_read_timeout(Some(IO_TIMEOUT))?;
    s.set_write_timeout(Some(IO_TIMEOUT))?;
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes())?;
    s.write_all(body)?;
    // Read the head, then exactly Content-Length bytes (servers may keep the connection open),
    // or to the end of the stream without a Content-Length.
    let mut reader = BufReader::new(s);
    let mut status_line = String::new();
    reader.read_line(&mut status_line)?;
    let status = status_line.split_whitespace().nth(1).and_then(|c| c.parse().ok()).ok_or_else(|| bad("no status"))?;
    let mut length = None;
    loop {
        let mut h = String::new();
        if reader.read_line(&mut h)? == 0 || h == "\r\n" || h == "\n" {
            break;
        }
        if let Some((k, v)) = h.split_once(':') {
            if k.trim().eq_ignore_ascii_case("content-length") {
                length = Some(v.trim().parse::<usize>().map_err(|_| bad("Content-Length"))?);
            }
        }
    }
    let mut body = Vec::new();
    match length {
        Some(n) => {
            body.resize(n, 0);
            reader.read_exact(&mut body)?;
        }
        None => {
            reader.read_to_end(&mut body)?;
        }
    }
    Ok((status, body))
}

fn bad(what: &str) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidData, format!("malformed HTTP response: {what}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serves_routes_and_rejects_bad_requests() {
        let handler: Handler = Arc::new(|r: &Request| match (r.method.as_str(), r.path.as_str()) {
            ("GET", "/hello") => Response::ok("text/plain", format!("hi {}", r.param("name").unwrap_or("?"))),
            ("POST", "/echo") => Response::ok("application/octet-stream", r.body.clone()),
            _ => Response::error(404, "no such page"),
        });
        let mut s = Server::start(0, handler).unwrap();
        let a = s.addr();
        assert!(a.ip().is_loopback());
        assert_eq!(http_request(a, "GET", "/hello?name=pilot", b"").unwrap(), (200, b"hi pilot".to_vec()));
        assert_eq!(http_request(a, "POST", "/echo", b"{\"x\":1}").unwrap(), (200, b"{\"x\":1}".to_vec()));
        assert_eq!(http_request(a, "GET", "/nope", b"").unwrap().0, 404);
        // An oversized Content-Length is refused before reading the body.
        let mut raw = TcpStream::connect(a).unwrap();
        raw.write_all(b"POST /echo HTTP/1.1\r\nContent-Length: 999999999\r\n\r\n").unwrap();
        let mut resp = String::new();
        raw.read_to_string(&mut resp).unwrap();
        assert!(resp.starts_with("HTTP/1.1 413"), "{resp}");
        s.stop();
        assert!(http_request(a, "GET", "/hello", b"").is_err());
    }
}
