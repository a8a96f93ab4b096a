//! The HTTP side: a request head read with bounds (size, header count, time) and parsed by
//! `httparse`, and the few responses the viewer sends. Only `GET` is served; bodies are
//! never read.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// The most bytes a request head may take.
pub const MAX_HEAD_BYTES: usize = 8 * 1024;
/// The most headers a request may have.
const MAX_HEADERS: usize = 32;

/// A parsed request head.
#[derive(Debug)]
pub struct Request {
    /// The method (`GET`, ...).
    pub method: String,
    /// The path without the query.
    pub path: String,
    /// The query's `token` parameter.
    pub token: Option<String>,
    /// Headers, names in lower case, in order.
    pub headers: Vec<(String, String)>,
    /// Bytes read after the head (a client that did not wait for the handshake's answer).
    pub rest: Vec<u8>,
}

impl Request {
    /// The first header named `name` (lower case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// Whether a header's comma-separated list holds `token` (any case).
    pub fn header_has(&self, name: &str, token: &str) -> bool {
        self.header(name)
            .is_some_and(|v| v.split(',').any(|t| t.trim().eq_ignore_ascii_case(token)))
    }
}

/// Why no request was read.
#[derive(Debug)]
pub enum BadRequest {
    /// The connection failed or closed, or the client was too slow.
    Io(std::io::Error),
    /// The head is larger than [`MAX_HEAD_BYTES`].
    TooLarge,
    /// The head is not HTTP/1.1 as `httparse` reads it.
    Malformed,
}

/// Reads and parses one request head from `stream`, all of it within `timeout`.
pub fn read_request(stream: &mut TcpStream, timeout: Duration) -> Result<Request, BadRequest> {
    let deadline = Instant::now() + timeout;
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 1024];
    loop {
        // The whole head within `timeout`, not each read: a client trickling bytes would
        // otherwise hold its connection (and a connection slot) for hours.
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(BadRequest::Io(std::io::ErrorKind::TimedOut.into()));
        }
        stream
            .set_read_timeout(Some(left))
            .map_err(BadRequest::Io)?;
        let n = stream.read(&mut chunk).map_err(BadRequest::Io)?;
        if n == 0 {
            return Err(BadRequest::Io(std::io::ErrorKind::UnexpectedEof.into()));
        }
        buf.extend_from_slice(&chunk[..n]);
        let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
        let mut req = httparse::Request::new(&mut headers);
        match req.parse(&buf) {
            Ok(httparse::Status::Complete(len)) => return parsed(&req, buf[len..].to_vec()),
            Ok(httparse::Status::Partial) if buf.len() < MAX_HEAD_BYTES => continue,
            Ok(httparse::Status::Partial) => return Err(BadRequest::TooLarge),
            Err(httparse::Error::TooManyHeaders) => return Err(BadRequest::TooLarge),
            Err(_) => return Err(BadRequest::Malformed),
        }
    }
}

/// The parts of `req` the viewer uses.
fn parsed(req: &httparse::Request, rest: Vec<u8>) -> Result<Request, BadRequest> {
    let (Some(method), Some(target)) = (req.method, req.path) else {
        return Err(BadRequest::Malformed);
    };
    let (path, query) = target.split_once('?').unwrap_or((target, ""));
    let token = query
        .split('&')
        .find_map(|kv| kv.strip_prefix("token="))
        .map(str::to_string);
    let mut headers = Vec::with_capacity(req.headers.len());
    for h in req.headers.iter() {
        let value = std::str::from_utf8(h.value).map_err(|_| BadRequest::Malformed)?;
        headers.push((h.name.to_ascii_lowercase(), value.trim().to_string()));
    }
    Ok(Request {
        method: method.to_string(),
        path: path.to_string(),
        token,
        headers,
        rest,
    })
}

/// Writes a complete response and does not keep the connection.
pub fn respond(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    extra_headers: &str,
    body: &[u8],
) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nReferrer-Policy: no-referrer\r\nX-Frame-Options: DENY\r\n\
         X-Content-Type-Options: nosniff\r\nConnection: close\r\n{extra_headers}\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)?;
    stream.flush()
}

/// A plain-text error response.
pub fn respond_error(stream: &mut TcpStream, status: &str, message: &str) {
    // The client may be gone already; there is no one to tell.
    let _ = respond(
        stream,
        status,
        "text/plain; charset=utf-8",
        "",
        format!("{message}\n").as_bytes(),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::TcpListener;

    #[test]
    fn a_trickled_head_times_out_as_a_whole() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let client = std::thread::spawn(move || {
            let mut s = TcpStream::connect(addr).unwrap();
            // One byte every 100 ms: each read is quick, the head never completes.
            for b in b"GET / HTTP/1.1\r\nHost: localhost\r\n"
                .iter()
                .cycle()
                .take(40)
            {
                if s.write_all(&[*b]).is_err() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        let (mut stream, _) = listener.accept().unwrap();
        // With a limit per read, this would read on until the client stops (4 s) and end
        // with UnexpectedEof.
        let result = read_request(&mut stream, Duration::from_millis(500));
        assert!(
            matches!(&result, Err(BadRequest::Io(e)) if e.kind() == std::io::ErrorKind::TimedOut
                || e.kind() == std::io::ErrorKind::WouldBlock),
            "{result:?}"
        );
        drop(stream);
        client.join().unwrap();
    }
}
