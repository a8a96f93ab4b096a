//! What the render publishes and every page reads: the latest frame and status, and a short
//! list of notices (saved files, errors). Pages take the latest of each when they are ready,
//! so a slow or departed page holds up nothing: the render never waits for a page.

use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// Notices kept for pages that have not read them yet.
const NOTICES_KEPT: usize = 16;

/// The shared board.
#[derive(Debug, Default)]
pub struct Hub {
    board: Mutex<Board>,
    changed: Condvar,
}

/// What a page has seen: sequence numbers of the board's parts.
#[derive(Clone, Copy, Debug, Default)]
pub struct Seen {
    frame: u64,
    status: u64,
    notice: u64,
}

/// What is new for a page since its [`Seen`].
#[derive(Debug, Default)]
pub struct News {
    /// The latest status (JSON), if newer.
    pub status: Option<Arc<String>>,
    /// The latest frame (the binary message), if newer.
    pub frame: Option<Arc<Vec<u8>>>,
    /// Notices (JSON) not seen yet, oldest first.
    pub notices: Vec<Arc<String>>,
}

#[derive(Debug, Default)]
struct Board {
    frame: Option<Arc<Vec<u8>>>,
    frame_seq: u64,
    status: Option<Arc<String>>,
    status_seq: u64,
    notices: Vec<(u64, Arc<String>)>,
    notice_seq: u64,
    closing: bool,
}

impl Hub {
    /// Publishes a status and, with it, a frame.
    pub fn publish(&self, status: String, frame: Option<Vec<u8>>) {
        let mut b = self.board.lock().expect("hub lock");
        b.status = Some(Arc::new(status));
        b.status_seq += 1;
        if let Some(f) = frame {
            b.frame = Some(Arc::new(f));
            b.frame_seq += 1;
        }
        self.changed.notify_all();
    }

    /// Adds a notice for every page.
    pub fn notify(&self, notice: String) {
        let mut b = self.board.lock().expect("hub lock");
        b.notice_seq += 1;
        let seq = b.notice_seq;
        b.notices.push((seq, Arc::new(notice)));
        if b.notices.len() > NOTICES_KEPT {
            b.notices.remove(0);
        }
        self.changed.notify_all();
    }

    /// Tells every page to close.
    pub fn close(&self) {
        self.board.lock().expect("hub lock").closing = true;
        self.changed.notify_all();
    }

    /// Whether the server is closing.
    pub fn is_closing(&self) -> bool {
        self.board.lock().expect("hub lock").closing
    }

    /// What is new since `seen` (waiting up to `wait` for something), updating `seen`.
    pub fn news(&self, seen: &mut Seen, wait: Duration) -> News {
        let b = self.board.lock().expect("hub lock");
        let fresh = |b: &Board| {
            b.closing
                || b.frame_seq > seen.frame
                || b.status_seq > seen.status
                || b.notice_seq > seen.notice
        };
        let (b, _) = self
            .changed
            .wait_timeout_while(b, wait, |b| !fresh(b))
            .expect("hub lock");
        let news = News {
            status: b.status.clone().filter(|_| b.status_seq > seen.status),
            frame: b.frame.clone().filter(|_| b.frame_seq > seen.frame),
            notices: b
                .notices
                .iter()
                .filter(|(s, _)| *s > seen.notice)
                .map(|(_, n)| n.clone())
                .collect(),
        };
        *seen = Seen {
            frame: b.frame_seq,
            status: b.status_seq,
            notice: b.notice_seq,
        };
        news
    }

    /// A page that has seen everything so far but the latest status and frame (it is shown
    /// the current picture, not the notices of before it came).
    pub fn newcomer(&self) -> Seen {
        let b = self.board.lock().expect("hub lock");
        Seen {
            frame: 0,
            status: 0,
            notice: b.notice_seq,
        }
    }
}
