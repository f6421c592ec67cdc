//! Where a tracker's bytes come from (DESIGN section 8): `tcp://HOST:PORT` (a Piksi Multi serves
//! SBP on TCP 55555), `udp://BIND:PORT`, `serial:///dev/ttyX?baud=N`, and `file://PATH.sbp`
//! (replayed at recorded speed, or as fast as possible with `?fast`).
//!
//! Owns the URL syntax and opening a source as a byte reader whose reads return within
//! [`POLL_S`] (so the reader thread can watch for silence and for a stop request). Pacing a file
//! and reconnecting are the service's.

use std::fmt;
use std::io::{self, Read};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs, UdpSocket};
use std::path::PathBuf;
use std::time::Duration;

/// Longest a read blocks, seconds.
pub const POLL_S: f64 = 0.02;
/// Longest a TCP connect attempt takes, seconds.
const CONNECT_TIMEOUT_S: f64 = 1.0;

/// How fast a recording is replayed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pace {
    /// At the speed it was recorded (by the navigation messages' GPS time).
    Recorded,
    /// As fast as the bytes can be read.
    Fast,
}

/// A tracker's byte source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// Connect to `HOST:PORT` (reconnected with back-off when it drops).
    Tcp {
        address: String,
    },
    /// Receive datagrams on a local address.
    Udp {
        bind: SocketAddr,
    },
    Serial {
        device: PathBuf,
        baud: u32,
    },
    File {
        path: PathBuf,
        pace: Pace,
    },
}

impl Source {
    /// Parse a source URL; the error says what is wrong with it.
    pub fn parse(url: &str) -> Result<Source, String> {
        let (scheme, rest) = url
            .split_once("://")
            .ok_or_else(|| format!("`{url}` is not a source URL: expected tcp://HOST:PORT, udp://BIND:PORT, serial:///dev/ttyX?baud=N or file://PATH.sbp"))?;
        let (body, query) = match rest.split_once('?') {
            Some((body, query)) => (body, Some(query)),
            None => (rest, None),
        };
        let no_query = |what: &str| match query {
            Some(q) => Err(format!("`{url}`: a {what} source takes no `?{q}`")),
            None => Ok(()),
        };
        match scheme {
            "tcp" => {
                no_query("tcp")?;
                let (host, port) = body
                    .rsplit_once(':')
                    .ok_or_else(|| format!("`{url}`: expected tcp://HOST:PORT"))?;
                if host.is_empty() {
                    return Err(format!("`{url}`: the host is missing"));
                }
                port.parse::<u16>()
                    .map_err(|_| format!("`{url}`: `{port}` is not a port number"))?;
                Ok(Source::Tcp {
                    address: body.to_string(),
                })
            }
            "udp" => {
                no_query("udp")?;
                let bind = body.parse::<SocketAddr>().map_err(|_| {
                    format!("`{url}`: expected udp://BIND:PORT with a numeric address, as udp://0.0.0.0:55556")
                })?;
                Ok(Source::Udp { bind })
            }
            "serial" => {
                if body.is_empty() {
                    return Err(format!("`{url}`: the device is missing"));
                }
                let baud = match query {
                    None => 115_200,
                    Some(q) => q
                        .strip_prefix("baud=")
                        .and_then(|b| b.parse::<u32>().ok())
                        .filter(|&b| b > 0)
                        .ok_or_else(|| format!("`{url}`: expected ?baud=N, not ?{q}"))?,
                };
                Ok(Source::Serial {
                    device: PathBuf::from(body),
                    baud,
                })
            }
            "file" => {
                if body.is_empty() {
                    return Err(format!("`{url}`: the path is missing"));
                }
                let pace = match query {
                    None => Pace::Recorded,
                    Some("fast") => Pace::Fast,
                    Some(q) => return Err(format!("`{url}`: expected ?fast, not ?{q}")),
                };
                Ok(Source::File {
                    path: PathBuf::from(body),
                    pace,
                })
            }
            other => Err(format!(
                "`{url}`: unknown scheme `{other}`: expected tcp, udp, serial or file"
            )),
        }
    }

    /// Whether a lost connection is retried (a file just ends).
    pub fn reconnects(&self) -> bool {
        !matches!(self, Source::File { .. })
    }

    /// Open the source. Reads block at most [`POLL_S`] (files do not block). A file source that
    /// is a directory is an error.
    pub fn open(&self) -> io::Result<Box<dyn Read + Send>> {
        let poll = Some(Duration::from_secs_f64(POLL_S));
        match self {
            Source::Tcp { address } => {
                let mut last = io::Error::new(io::ErrorKind::NotFound, "no address");
                for addr in address.to_socket_addrs()? {
                    match TcpStream::connect_timeout(
                        &addr,
                        Duration::from_secs_f64(CONNECT_TIMEOUT_S),
                    ) {
                        Ok(stream) => {
                            stream.set_read_timeout(poll)?;
                            stream.set_nodelay(true)?;
                            return Ok(Box::new(stream));
                        }
                        Err(e) => last = e,
                    }
                }
                Err(last)
            }
            Source::Udp { bind } => {
                let socket = UdpSocket::bind(bind)?;
                socket.set_read_timeout(poll)?;
                Ok(Box::new(Datagrams(socket)))
            }
            Source::Serial { device, baud } => {
                let port = serialport::new(device.to_string_lossy(), *baud)
                    .timeout(Duration::from_secs_f64(POLL_S))
                    .open()
                    .map_err(io::Error::other)?;
                Ok(Box::new(port))
            }
            Source::File { path, .. } => {
                // A directory opens, and then every read fails: say so now instead.
                if path.is_dir() {
                    return Err(io::Error::new(
                        io::ErrorKind::InvalidInput,
                        "it is a directory, not an SBP recording",
                    ));
                }
                Ok(Box::new(std::fs::File::open(path)?))
            }
        }
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Tcp { address } => write!(f, "tcp://{address}"),
            Source::Udp { bind } => write!(f, "udp://{bind}"),
            Source::Serial { device, baud } => {
                write!(f, "serial://{}?baud={baud}", device.display())
            }
            Source::File { path, pace } => {
                write!(f, "file://{}", path.display())?;
                if *pace == Pace::Fast {
                    f.write_str("?fast")?;
                }
                Ok(())
            }
        }
    }
}

/// A UDP socket read as a byte stream: each datagram's bytes in turn (SBP frames never span
/// datagrams from a Piksi, but the framer would cope if they did).
struct Datagrams(UdpSocket);

impl Read for Datagrams {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.0.recv(buf)
    }
}

/// Whether a read error only means that nothing arrived within the poll time.
pub fn is_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut | io::ErrorKind::Interrupted
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scheme_parses_and_prints_back() {
        for url in [
            "tcp://192.168.0.222:55555",
            "udp://0.0.0.0:55556",
            "serial:///dev/ttyUSB0?baud=230400",
            "file://tests/data/sbp/x.sbp",
            "file:///abs/x.sbp?fast",
        ] {
            let source = Source::parse(url).expect(url);
            assert_eq!(source.to_string(), url);
        }
        assert_eq!(
            Source::parse("serial:///dev/ttyS0").unwrap(),
            Source::Serial {
                device: "/dev/ttyS0".into(),
                baud: 115_200
            }
        );
    }

    #[test]
    fn malformed_urls_say_what_is_wrong() {
        for (url, says) in [
            ("192.168.0.222:55555", "not a source URL"),
            ("tcp://host", "HOST:PORT"),
            ("tcp://host:99999", "not a port"),
            ("udp://localhost:5", "numeric address"),
            ("serial:///dev/ttyS0?baud=fast", "baud=N"),
            ("file://x.sbp?slow", "?fast"),
            ("http://x:1", "unknown scheme"),
        ] {
            let e = Source::parse(url).unwrap_err();
            assert!(e.contains(says), "{url}: {e}");
        }
    }
}
