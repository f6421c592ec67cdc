//! Connection strings as the `mavlink` crate and MAVProxy write them, and the sockets behind
//! them: `udpin:BIND:PORT` (listen; reply to whoever last sent, a Solo's usual
//! `udpin:0.0.0.0:14550`), `udpout:HOST:PORT` (send to an address), `tcpout:HOST:PORT`
//! (connect; ArduCopter SITL's default is `tcpout:127.0.0.1:5760`) and `serial:DEV:BAUD`.
//!
//! The sockets carry raw bytes so that every frame in and out is exactly what the `.tlog`
//! records; framing is `frame`'s. Reads return within [`POLL`] so the reader thread can run
//! its watchdogs.

use std::fmt;
use std::io::{self, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs, UdpSocket};
use std::sync::Mutex;
use std::time::Duration;

/// Longest a read blocks.
pub const POLL: Duration = Duration::from_millis(20);

/// A parsed connection string.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LinkUrl {
    UdpIn(SocketAddr),
    UdpOut(SocketAddr),
    TcpOut(String),
    Serial { device: String, baud: u32 },
}

impl LinkUrl {
    pub fn parse(url: &str) -> Result<LinkUrl, String> {
        let (scheme, rest) = url.split_once(':').ok_or_else(|| {
            format!("`{url}` is not a connection string: expected udpin:HOST:PORT, udpout:HOST:PORT, tcpout:HOST:PORT or serial:DEV:BAUD")
        })?;
        let socket = |what: &str| {
            rest.parse::<SocketAddr>().map_err(|_| {
                format!("`{url}`: expected {what}:ADDRESS:PORT with a numeric address")
            })
        };
        match scheme {
            "udpin" => Ok(LinkUrl::UdpIn(socket("udpin")?)),
            "udpout" => Ok(LinkUrl::UdpOut(socket("udpout")?)),
            "tcpout" => {
                let (host, port) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| format!("`{url}`: expected tcpout:HOST:PORT"))?;
                if host.is_empty() || port.parse::<u16>().is_err() {
                    return Err(format!("`{url}`: expected tcpout:HOST:PORT"));
                }
                Ok(LinkUrl::TcpOut(rest.to_string()))
            }
            "serial" => {
                let (device, baud) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| format!("`{url}`: expected serial:DEV:BAUD"))?;
                let baud = baud
                    .parse::<u32>()
                    .ok()
                    .filter(|&b| b > 0)
                    .ok_or_else(|| format!("`{url}`: `{baud}` is not a baud rate"))?;
                Ok(LinkUrl::Serial {
                    device: device.to_string(),
                    baud,
                })
            }
            other => Err(format!(
                "`{url}`: unknown link type `{other}`: expected udpin, udpout, tcpout or serial"
            )),
        }
    }

    /// Open the socket.
    pub fn open(&self) -> io::Result<Transport> {
        match self {
            LinkUrl::UdpIn(bind) => {
                let socket = UdpSocket::bind(bind)?;
                socket.set_read_timeout(Some(POLL))?;
                Ok(Transport::Udp {
                    socket,
                    peer: Mutex::new(None),
                    fixed_peer: false,
                })
            }
            LinkUrl::UdpOut(target) => {
                let local: SocketAddr = if target.is_ipv4() {
                    "0.0.0.0:0".parse().expect("address")
                } else {
                    "[::]:0".parse().expect("address")
                };
                let socket = UdpSocket::bind(local)?;
                socket.set_read_timeout(Some(POLL))?;
                Ok(Transport::Udp {
                    socket,
                    peer: Mutex::new(Some(*target)),
                    fixed_peer: true,
                })
            }
            LinkUrl::TcpOut(address) => {
                let addr = address
                    .to_socket_addrs()?
                    .next()
                    .ok_or_else(|| io::Error::new(io::ErrorKind::NotFound, "no address"))?;
                let stream = TcpStream::connect_timeout(&addr, Duration::from_secs(2))?;
                stream.set_read_timeout(Some(POLL))?;
                stream.set_nodelay(true)?;
                let writer = stream.try_clone()?;
                Ok(Transport::Tcp {
                    reader: Mutex::new(stream),
                    writer: Mutex::new(writer),
                })
            }
            LinkUrl::Serial { device, baud } => {
                let port = serialport::new(device, *baud)
                    .timeout(POLL)
                    .open()
                    .map_err(io::Error::other)?;
                let writer = port.try_clone().map_err(io::Error::other)?;
                Ok(Transport::Serial {
                    reader: Mutex::new(port),
                    writer: Mutex::new(writer),
                })
            }
        }
    }
}

impl fmt::Display for LinkUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkUrl::UdpIn(a) => write!(f, "udpin:{a}"),
            LinkUrl::UdpOut(a) => write!(f, "udpout:{a}"),
            LinkUrl::TcpOut(a) => write!(f, "tcpout:{a}"),
            LinkUrl::Serial { device, baud } => write!(f, "serial:{device}:{baud}"),
        }
    }
}

/// An open link: bytes in and out, shareable between a reader and writers.
pub enum Transport {
    Udp {
        socket: UdpSocket,
        /// Where replies go: the configured target, or the last sender.
        peer: Mutex<Option<SocketAddr>>,
        fixed_peer: bool,
    },
    Tcp {
        reader: Mutex<TcpStream>,
        writer: Mutex<TcpStream>,
    },
    Serial {
        reader: Mutex<Box<dyn serialport::SerialPort>>,
        writer: Mutex<Box<dyn serialport::SerialPort>>,
    },
}

impl Transport {
    /// Read what has arrived (at most [`POLL`] of waiting); `Ok(0)` is a timeout for datagram
    /// links and a closed stream for TCP.
    pub fn recv(&self, buf: &mut [u8]) -> io::Result<usize> {
        match self {
            Transport::Udp {
                socket,
                peer,
                fixed_peer,
            } => {
                let (n, from) = socket.recv_from(buf)?;
                if !fixed_peer {
                    *peer.lock().unwrap_or_else(|e| e.into_inner()) = Some(from);
                }
                Ok(n)
            }
            Transport::Tcp { reader, .. } => {
                reader.lock().unwrap_or_else(|e| e.into_inner()).read(buf)
            }
            Transport::Serial { reader, .. } => {
                reader.lock().unwrap_or_else(|e| e.into_inner()).read(buf)
            }
        }
    }

    /// Reconnect a TCP link whose stream closed or failed (the other links have nothing to
    /// reconnect): one attempt at `address`, replacing both halves on success.
    pub fn reconnect(&self, url: &LinkUrl) -> io::Result<()> {
        let (Transport::Tcp { reader, writer }, LinkUrl::TcpOut(_)) = (self, url) else {
            return Ok(());
        };
        let Transport::Tcp {
            reader: new_reader,
            writer: new_writer,
        } = url.open()?
        else {
            unreachable!("a tcpout URL opens a TCP transport");
        };
        *reader.lock().unwrap_or_else(|e| e.into_inner()) =
            new_reader.into_inner().unwrap_or_else(|e| e.into_inner());
        *writer.lock().unwrap_or_else(|e| e.into_inner()) =
            new_writer.into_inner().unwrap_or_else(|e| e.into_inner());
        Ok(())
    }

    /// Whether a closed read (`Ok(0)`) or a read error means the connection is gone.
    pub fn is_stream(&self) -> bool {
        matches!(self, Transport::Tcp { .. })
    }

    /// Whether reads return whole datagrams (frames never span two).
    pub fn is_datagram(&self) -> bool {
        matches!(self, Transport::Udp { .. })
    }

    /// The local address of a UDP or TCP link.
    pub fn local_addr(&self) -> Option<SocketAddr> {
        match self {
            Transport::Udp { socket, .. } => socket.local_addr().ok(),
            Transport::Tcp { writer, .. } => writer.lock().ok()?.local_addr().ok(),
            Transport::Serial { .. } => None,
        }
    }

    /// Send one frame. A `udpin` link that has heard nobody yet cannot send.
    pub fn send(&self, frame: &[u8]) -> io::Result<()> {
        match self {
            Transport::Udp { socket, peer, .. } => {
                let to = *peer.lock().unwrap_or_else(|e| e.into_inner());
                let to = to.ok_or_else(|| {
                    io::Error::new(
                        io::ErrorKind::NotConnected,
                        "no vehicle has sent anything to this udpin link yet",
                    )
                })?;
                socket.send_to(frame, to).map(|_| ())
            }
            Transport::Tcp { writer, .. } => writer
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .write_all(frame),
            Transport::Serial { writer, .. } => writer
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .write_all(frame),
        }
    }
}

/// Whether a read error only means nothing arrived within the poll time.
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
    fn connection_strings_parse_and_print_back() {
        for url in [
            "udpin:0.0.0.0:14550",
            "udpout:127.0.0.1:14551",
            "tcpout:127.0.0.1:5760",
            "serial:/dev/ttyUSB0:57600",
        ] {
            assert_eq!(LinkUrl::parse(url).expect(url).to_string(), url);
        }
        for (url, says) in [
            ("14550", "not a connection string"),
            ("udpin:localhost:14550", "numeric"),
            ("tcpout:nohost", "HOST:PORT"),
            ("serial:/dev/ttyS0:fast", "baud"),
            ("udp:1.2.3.4:5", "unknown link type"),
        ] {
            let e = LinkUrl::parse(url).unwrap_err();
            assert!(e.contains(says), "{url}: {e}");
        }
    }
}
