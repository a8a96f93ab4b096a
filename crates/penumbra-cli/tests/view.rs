//! `penumbra view` with the real binary: bad input fails before serving, the URL is printed
//! with its token, the page is served, and Ctrl-C (SIGINT) stops it cleanly with exit 0.

mod common;

use common::{bin, TempDir};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::time::Duration;

const SCENE: &str = "size 32 24\nspp 32\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 1 1 3 1 1 1\n\
                     diffuse 1 0 0\nsphere 0 0 0 1\n";

#[test]
fn bad_input_fails_before_serving() {
    let d = TempDir::new("view-bad");
    let missing = bin().args(["view", "nope.test"]).output().unwrap();
    assert_eq!(missing.status.code(), Some(1));
    let scene = d.file("s.test", SCENE);
    let bad_out = bin()
        .args(["view", scene.to_str().unwrap(), "-o", "x.jpg"])
        .output()
        .unwrap();
    assert_eq!(bad_out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad_out.stderr).contains("unsupported output format"));
    let broken = d.file("broken.test", "size 32 24\nsphere 0 0\n");
    let o = bin()
        .args(["view", broken.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("broken.test:2"));
}

#[test]
fn serves_the_page_and_stops_on_sigint() {
    let d = TempDir::new("view-run");
    let scene = d.file("s.test", SCENE);
    let mut child = bin()
        .args(["view", scene.to_str().unwrap(), "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line
        .trim()
        .strip_prefix("penumbra view: ")
        .expect(&line)
        .to_string();
    let rest = url.strip_prefix("http://127.0.0.1:").expect(&url);
    let (port, query) = rest.split_once('/').unwrap();
    assert!(
        query.starts_with("?token=") && query.len() == "?token=".len() + 32,
        "{url}"
    );
    let mut s = TcpStream::connect(("127.0.0.1", port.parse::<u16>().unwrap())).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(s, "GET /{query} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n").unwrap();
    let mut reply = String::new();
    s.read_to_string(&mut reply).unwrap();
    assert!(reply.starts_with("HTTP/1.1 200 OK"), "{reply}");
    assert!(reply.contains("penumbra view"));
    let k = Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
