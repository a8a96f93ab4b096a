//! Who may talk to the viewer: every HTTP and WebSocket request must carry the random token
//! of the printed URL, name the server by an address it is bound to (or `localhost`) in its
//! `Host` header, so that a DNS name rebound to 127.0.0.1 by another site is refused, and,
//! where it has an `Origin` (browsers send one with every WebSocket and cross-site request),
//! come from the viewer's own origin.

use std::net::{IpAddr, SocketAddr};

/// Bytes of randomness in a token (written as twice as many hex digits).
const TOKEN_BYTES: usize = 16;

/// Why a request was refused (said in the response, which names nothing secret).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// No token, or not this server's.
    Token,
    /// The `Host` header is missing or names another server.
    Host,
    /// The `Origin` header is another site's (or missing where one is required).
    Origin,
}

impl Refusal {
    /// The reason in words.
    pub fn reason(self) -> &'static str {
        match self {
            Refusal::Token => "missing or wrong token",
            Refusal::Host => "the Host header does not name this server",
            Refusal::Origin => "the Origin header is not this server's",
        }
    }
}

/// The checks of one server.
#[derive(Clone, Debug)]
pub struct Guard {
    token: String,
    bound: SocketAddr,
}

impl Guard {
    /// A guard with a fresh random token for a server bound to `bound`.
    pub fn new(bound: SocketAddr) -> std::io::Result<Guard> {
        let mut bytes = [0u8; TOKEN_BYTES];
        getrandom::fill(&mut bytes).map_err(|e| std::io::Error::other(e.to_string()))?;
        let token = bytes.iter().map(|b| format!("{b:02x}")).collect();
        Ok(Guard { token, bound })
    }

    /// The token.
    pub fn token(&self) -> &str {
        &self.token
    }

    /// Checks a request's token (from its query), `Host` and `Origin`; `origin_required`
    /// for WebSocket handshakes, which every browser sends with an origin.
    pub fn check(
        &self,
        token: Option<&str>,
        host: Option<&str>,
        origin: Option<&str>,
        origin_required: bool,
    ) -> Result<(), Refusal> {
        if !token.is_some_and(|t| constant_time_eq(t.as_bytes(), self.token.as_bytes())) {
            return Err(Refusal::Token);
        }
        if !host.is_some_and(|h| self.is_our_host(h)) {
            return Err(Refusal::Host);
        }
        match origin {
            Some(o) => match o.strip_prefix("http://") {
                Some(h) if self.is_our_host(h) => Ok(()),
                _ => Err(Refusal::Origin),
            },
            None if origin_required => Err(Refusal::Origin),
            None => Ok(()),
        }
    }

    /// Whether `host` (`name:port`) names this server: our port, and `localhost`, a
    /// loopback address, the bound address, or (bound to every interface) any IP address.
    /// Names other than `localhost` are refused: they are what DNS rebinding points here.
    fn is_our_host(&self, host: &str) -> bool {
        let Some((name, port)) = host.rsplit_once(':') else {
            return false;
        };
        if port.parse::<u16>().ok() != Some(self.bound.port()) {
            return false;
        }
        if name.eq_ignore_ascii_case("localhost") {
            return true;
        }
        let literal = name
            .strip_prefix('[')
            .and_then(|n| n.strip_suffix(']'))
            .unwrap_or(name);
        match literal.parse::<IpAddr>() {
            Ok(ip) => ip.is_loopback() || ip == self.bound.ip() || self.bound.ip().is_unspecified(),
            Err(_) => false,
        }
    }
}

/// Equality whose time does not depend on where the bytes first differ.
fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |d, (x, y)| d | (x ^ y)) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guard(addr: &str) -> Guard {
        Guard::new(addr.parse().unwrap()).unwrap()
    }

    #[test]
    fn tokens_are_random_hex() {
        let (a, b) = (guard("127.0.0.1:8000"), guard("127.0.0.1:8000"));
        assert_eq!(a.token().len(), 2 * TOKEN_BYTES);
        assert!(a.token().bytes().all(|c| c.is_ascii_hexdigit()));
        assert_ne!(a.token(), b.token());
    }

    #[test]
    fn token_host_and_origin_are_each_checked() {
        let g = guard("127.0.0.1:8000");
        let t = g.token().to_string();
        let ok = |token: Option<&str>, host, origin, req| g.check(token, host, origin, req);
        let host = Some("127.0.0.1:8000");
        assert_eq!(ok(Some(&t), host, None, false), Ok(()));
        assert_eq!(
            ok(
                Some(&t),
                Some("localhost:8000"),
                Some("http://localhost:8000"),
                true
            ),
            Ok(())
        );
        assert_eq!(ok(Some(&t), Some("[::1]:8000"), None, false), Ok(()));
        assert_eq!(ok(None, host, None, false), Err(Refusal::Token));
        // The last digit changed (a fixed replacement would equal it one time in 16).
        let last = if t.ends_with('0') { '1' } else { '0' };
        let wrong = format!("{}{last}", &t[..t.len() - 1]);
        assert_eq!(ok(Some(&wrong), host, None, false), Err(Refusal::Token));
        assert_eq!(ok(Some(&t[1..]), host, None, false), Err(Refusal::Token));
        assert_eq!(ok(Some(&t), None, None, false), Err(Refusal::Host));
        assert_eq!(
            ok(Some(&t), Some("evil.example:8000"), None, false),
            Err(Refusal::Host)
        );
        assert_eq!(
            ok(Some(&t), Some("127.0.0.1:8001"), None, false),
            Err(Refusal::Host)
        );
        assert_eq!(
            ok(Some(&t), Some("127.0.0.1"), None, false),
            Err(Refusal::Host)
        );
        assert_eq!(
            ok(Some(&t), Some("10.0.0.1:8000"), None, false),
            Err(Refusal::Host)
        );
        let evil = Some("http://evil.example");
        assert_eq!(ok(Some(&t), host, evil, false), Err(Refusal::Origin));
        assert_eq!(
            ok(Some(&t), host, Some("https://127.0.0.1:8000"), false),
            Err(Refusal::Origin)
        );
        assert_eq!(
            ok(Some(&t), host, Some("null"), false),
            Err(Refusal::Origin)
        );
        assert_eq!(ok(Some(&t), host, None, true), Err(Refusal::Origin));
    }

    #[test]
    fn bound_to_every_interface_any_address_but_no_name() {
        let g = guard("0.0.0.0:9000");
        let t = g.token().to_string();
        assert_eq!(
            g.check(Some(&t), Some("192.168.1.5:9000"), None, false),
            Ok(())
        );
        assert_eq!(
            g.check(Some(&t), Some("rebound.example:9000"), None, false),
            Err(Refusal::Host)
        );
    }
}
