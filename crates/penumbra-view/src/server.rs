//! The accept loop and each connection: an HTTP request is checked ([`Guard`]) and answered
//! with the page, its script, or a WebSocket session; everything else is refused. One thread
//! per connection, at most [`MAX_CONNECTIONS`] at once.

use crate::guard::Guard;
use crate::http::{read_request, respond, respond_error, BadRequest, Request};
use crate::hub::Hub;
use crate::protocol::Command;
use std::io::{ErrorKind, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tungstenite::protocol::{Role, WebSocketConfig};
use tungstenite::{Message, WebSocket};

/// Connections served at once; more are refused with 503.
pub const MAX_CONNECTIONS: usize = 32;
/// The largest message (and frame) a page may send.
pub const MAX_MESSAGE_BYTES: usize = 16 * 1024;
/// Messages a page may send per second on average (a page sends one per animation frame
/// while dragging), and in a burst; past them the session is closed.
const MESSAGES_PER_SECOND: f64 = 120.0;
const MESSAGE_BURST: f64 = 240.0;
/// How long a client may take to send its request head.
const HEAD_TIMEOUT: Duration = Duration::from_secs(5);
/// How long a page's socket is read before looking for a new frame.
const POLL: Duration = Duration::from_millis(3);
/// How long a write to a page may block before the page is dropped.
const WRITE_TIMEOUT: Duration = Duration::from_secs(5);

const PAGE: &str = include_str!("page/index.html");
const SCRIPT: &str = include_str!("page/viewer.js");

/// What every connection shares.
pub struct Shared {
    /// The request checks.
    pub guard: Guard,
    /// Why denoising is unavailable, if it is (a page asking for it is refused).
    pub denoiser_missing: Option<String>,
    /// Whether loopback pages may frame the viewer.
    pub embeddable: bool,
    /// The board the render publishes on.
    pub hub: Arc<Hub>,
    /// Commands to the render thread.
    pub commands: Mutex<Sender<Command>>,
    /// Cancels the render in flight.
    pub cancel: Arc<AtomicBool>,
    /// Set to stop the server.
    pub stop: Arc<AtomicBool>,
    /// Connections open.
    pub open: AtomicUsize,
}

/// Accepts connections until `shared.stop` is set.
pub fn accept_loop(listener: TcpListener, shared: Arc<Shared>) {
    // Non-blocking, so that the loop sees the stop flag.
    if listener.set_nonblocking(true).is_err() {
        return;
    }
    while !shared.stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, _)) => {
                if shared.open.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
                    shared.open.fetch_sub(1, Ordering::SeqCst);
                    let mut stream = stream;
                    respond_error(
                        &mut stream,
                        "503 Service Unavailable",
                        "too many connections",
                    );
                    continue;
                }
                let conn = shared.clone();
                let spawned = std::thread::Builder::new()
                    .name("penumbra-view-conn".into())
                    .spawn(move || {
                        serve(stream, &conn);
                        conn.open.fetch_sub(1, Ordering::SeqCst);
                    });
                if spawned.is_err() {
                    // The closure was dropped unrun (the stream closes with it): give its
                    // slot back.
                    shared.open.fetch_sub(1, Ordering::SeqCst);
                }
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(10))
            }
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
}

/// Serves one connection.
fn serve(mut stream: TcpStream, shared: &Shared) {
    if stream.set_nonblocking(false).is_err() {
        return;
    }
    let _ = stream.set_nodelay(true);
    let _ = stream.set_write_timeout(Some(WRITE_TIMEOUT));
    let request = match read_request(&mut stream, HEAD_TIMEOUT) {
        Ok(r) => r,
        Err(BadRequest::TooLarge) => {
            return respond_error(
                &mut stream,
                "431 Request Header Fields Too Large",
                "too large",
            )
        }
        Err(BadRequest::Malformed) => {
            return respond_error(&mut stream, "400 Bad Request", "malformed request")
        }
        Err(BadRequest::Io(_)) => return,
    };
    if request.method != "GET" {
        return respond_error(&mut stream, "405 Method Not Allowed", "only GET is served");
    }
    let websocket = request.path == "/ws";
    let checked = shared.guard.check(
        request.token.as_deref(),
        request.header("host"),
        request.header("origin"),
        websocket,
    );
    if let Err(refusal) = checked {
        return respond_error(&mut stream, "403 Forbidden", refusal.reason());
    }
    let host = request.header("host").unwrap_or_default().to_string();
    // A notebook (a page of a local Jupyter server) shows the viewer inline in a frame.
    let ancestors = match shared.embeddable {
        true => "'self' http://localhost:* http://127.0.0.1:* http://[::1]:*",
        false => "'none'",
    };
    let csp = format!(
        "Content-Security-Policy: default-src 'none'; script-src 'self'; style-src 'unsafe-inline'; \
         img-src 'self' blob:; connect-src ws://{host}; base-uri 'none'; form-action 'none'; \
         frame-ancestors {ancestors}\r\n"
    );
    let _ = match request.path.as_str() {
        "/" => {
            // The script is fetched with the token too (the token is hex: nothing to escape).
            let page = PAGE.replace("__TOKEN__", shared.guard.token());
            respond(
                &mut stream,
                "200 OK",
                "text/html; charset=utf-8",
                &csp,
                page.as_bytes(),
            )
        }
        "/viewer.js" => respond(
            &mut stream,
            "200 OK",
            "text/javascript; charset=utf-8",
            &csp,
            SCRIPT.as_bytes(),
        ),
        "/ws" => {
            websocket_session(stream, request, shared);
            Ok(())
        }
        _ => {
            respond_error(&mut stream, "404 Not Found", "not found");
            Ok(())
        }
    };
}

/// Completes the WebSocket handshake and runs the session.
fn websocket_session(mut stream: TcpStream, request: Request, shared: &Shared) {
    let key = request.header("sec-websocket-key").map(str::to_string);
    let upgrade = request.header_has("upgrade", "websocket")
        && request.header_has("connection", "upgrade")
        && request.header("sec-websocket-version") == Some("13");
    let Some(key) = key.filter(|_| upgrade) else {
        return respond_error(&mut stream, "400 Bad Request", "not a WebSocket handshake");
    };
    let accept = tungstenite::handshake::derive_accept_key(key.as_bytes());
    let head = format!(
        "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Accept: {accept}\r\n\r\n"
    );
    if stream.write_all(head.as_bytes()).is_err() || stream.set_read_timeout(Some(POLL)).is_err() {
        return;
    }
    let config = WebSocketConfig::default()
        .max_message_size(Some(MAX_MESSAGE_BYTES))
        .max_frame_size(Some(MAX_MESSAGE_BYTES));
    let ws = WebSocket::from_partially_read(stream, request.rest, Role::Server, Some(config));
    Session::new(ws, shared).run();
}

/// One page's WebSocket: commands in, frames and statuses out.
struct Session<'a> {
    ws: WebSocket<TcpStream>,
    shared: &'a Shared,
    allowance: f64,
    last: Instant,
}

impl<'a> Session<'a> {
    fn new(ws: WebSocket<TcpStream>, shared: &'a Shared) -> Self {
        Session {
            ws,
            shared,
            allowance: MESSAGE_BURST,
            last: Instant::now(),
        }
    }

    /// Until the page leaves, misbehaves or the server stops.
    fn run(mut self) {
        let hub = self.shared.hub.clone();
        let mut seen = hub.newcomer();
        loop {
            match self.ws.read() {
                Ok(message) => {
                    if !self.take(message) {
                        break;
                    }
                    continue;
                }
                Err(tungstenite::Error::Io(e))
                    if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
                Err(_) => break,
            }
            if hub.is_closing() {
                let _ = self.ws.close(None);
                let _ = self.ws.flush();
                break;
            }
            let news = hub.news(&mut seen, Duration::ZERO);
            let mut sent = Ok(());
            for n in news.notices {
                sent = sent.and_then(|_| self.ws.send(Message::text(n.as_str())));
            }
            if let Some(s) = news.status {
                sent = sent.and_then(|_| self.ws.send(Message::text(s.as_str())));
            }
            if let Some(f) = news.frame {
                sent = sent.and_then(|_| self.ws.send(Message::binary(f.as_slice().to_vec())));
            }
            if sent.is_err() {
                break;
            }
        }
    }

    /// Handles one message; false ends the session.
    fn take(&mut self, message: Message) -> bool {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        self.allowance = (self.allowance + dt * MESSAGES_PER_SECOND).min(MESSAGE_BURST) - 1.0;
        if self.allowance < 0.0 {
            let _ = self.ws.close(Some(tungstenite::protocol::CloseFrame {
                code: tungstenite::protocol::frame::coding::CloseCode::Policy,
                reason: "too many messages".into(),
            }));
            return false;
        }
        match message {
            Message::Text(text) => match serde_json::from_str::<Command>(text.as_str()) {
                Ok(command) => {
                    if let Err(e) = command.check(self.shared.denoiser_missing.as_deref()) {
                        // Refused here: the render in flight is not even interrupted.
                        let notice = crate::protocol::Notice::json("error", &e);
                        return self.ws.send(Message::text(notice)).is_ok();
                    }
                    let restarts = command.restarts();
                    let sent = self
                        .shared
                        .commands
                        .lock()
                        .expect("sender lock")
                        .send(command);
                    if restarts {
                        self.shared.cancel.store(true, Ordering::SeqCst);
                    }
                    sent.is_ok()
                }
                Err(e) => {
                    let notice =
                        crate::protocol::Notice::json("error", &format!("bad message: {e}"));
                    self.ws.send(Message::text(notice)).is_ok()
                }
            },
            Message::Close(_) => false,
            Message::Binary(_) => {
                let notice =
                    crate::protocol::Notice::json("error", "binary messages are not accepted");
                self.ws.send(Message::text(notice)).is_ok()
            }
            Message::Ping(_) | Message::Pong(_) | Message::Frame(_) => true,
        }
    }
}
