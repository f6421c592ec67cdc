//! A UDP relay between a ground station and the simulated Solo, dropping a share of the
//! datagrams each way on a fixed, seeded sequence (shared with `#[path]`).

#![allow(dead_code)]

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// A running relay; dropping it stops it.
pub struct Relay {
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
}

impl Relay {
    /// Bind on 127.0.0.1; the vehicle is told where it is later (`forward_to`).
    pub fn bind() -> (UdpSocket, SocketAddr) {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
        let addr = socket.local_addr().expect("addr");
        (socket, addr)
    }

    /// Relay on `socket` between the ground station (whoever sends from anywhere but the
    /// vehicle) and the vehicle at `vehicle`, dropping a share `loss` of the datagrams.
    pub fn start(socket: UdpSocket, vehicle: SocketAddr, loss: f64) -> Relay {
        let addr = socket.local_addr().expect("addr");
        socket
            .set_read_timeout(Some(Duration::from_millis(5)))
            .expect("timeout");
        let stop = Arc::new(AtomicBool::new(false));
        let stopped = stop.clone();
        std::thread::spawn(move || {
            let mut gcs: Option<SocketAddr> = None;
            let mut buf = [0u8; 4096];
            let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
            while !stopped.load(Ordering::SeqCst) {
                let Ok((n, from)) = socket.recv_from(&mut buf) else {
                    continue;
                };
                // xorshift64: a fixed, seeded sequence of drops.
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let dropped = (state % 1000) as f64 / 1000.0 < loss;
                let to = if from == vehicle {
                    gcs
                } else {
                    gcs = Some(from);
                    Some(vehicle)
                };
                if let (Some(to), false) = (to, dropped) {
                    let _ = socket.send_to(&buf[..n], to);
                }
            }
        });
        Relay { addr, stop }
    }
}

impl Drop for Relay {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}
