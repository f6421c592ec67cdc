//! The tracking path's speed (one core for the throughput, loopback for the latency).
//!
//! - `decode/only`: the real one-minute Piksi recording (`swift-toolbox__piksi-relay-1min.sbp`,
//!   9,739 frames, 661 epochs, read into memory once) pushed into a fresh `Framer` in 4 KiB
//!   chunks, as a socket delivers it, taking every message out after each chunk.
//! - `decode/filter`: the same with every message fed to a fresh `Tracker` (epochs, Kalman
//!   fusion, attitude), and `finish` at the end: what one tracker thread does per byte.
//! - `udp_latency` (not a criterion benchmark): a `TrackingHub` with a UDP source on 127.0.0.1
//!   gets hand-built fixed-RTK epochs, one datagram per frame, one epoch every 1.5 ms, each with
//!   its own time of week; a sample is the time from just before sending the epoch's last frame
//!   (MSG_BASELINE_NED, whose arrival completes the epoch) to the `TrackingEvent::State`'s `at` instant
//!   (stamped by the tracker thread as it publishes), and to the moment this thread received
//!   that event from the channel (what a reader sees).
//!
//! After criterion's own report, a table gives frames per second (from the median iteration)
//! and the latency percentiles. `cargo test --benches` (no `--bench` flag) runs everything once,
//! with a short latency run.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::net::UdpSocket;
use std::path::Path;
use std::time::{Duration, Instant};

use cinepilot::tracking::decode::Framer;
use cinepilot::tracking::{
    Delivery, LinkState, Source, Tracker, TrackerSettings, TrackerSpec, TrackingEvent, TrackingHub,
};
use criterion::{Criterion, Throughput};

#[path = "../tests/support/sbp_epochs.rs"]
mod sbp_epochs;

const RECORDING: &str = "tests/data/sbp/swift-toolbox__piksi-relay-1min.sbp";
const FRAMES: u64 = 9_739;
const EPOCHS: usize = 661;
const CHUNK: usize = 4096;

/// Latency samples kept (after the warm-up ones are dropped), and the gap between epochs.
const LATENCY_SAMPLES: usize = 4_000;
const LATENCY_WARMUP: usize = 100;
const EPOCH_GAP: Duration = Duration::from_micros(1_500);
const PATIENCE: Duration = Duration::from_secs(5);

thread_local! {
    /// Per benchmark: the time per iteration of each measured batch, seconds.
    static TIMES: RefCell<BTreeMap<&'static str, Vec<f64>>> = RefCell::default();
}

fn record(name: &'static str, per_iter: Duration) {
    TIMES.with(|t| {
        t.borrow_mut()
            .entry(name)
            .or_default()
            .push(per_iter.as_secs_f64())
    });
}

/// Decode the whole recording; returns the frames taken out.
fn decode_only(bytes: &[u8]) -> u64 {
    let mut framer = Framer::new();
    let mut frames = 0u64;
    for chunk in bytes.chunks(CHUNK) {
        framer.push(chunk);
        while let Some(msg) = framer.next_message() {
            black_box(&msg);
            frames += 1;
        }
    }
    framer.finish();
    while let Some(msg) = framer.next_message() {
        black_box(&msg);
        frames += 1;
    }
    frames
}

/// Decode the whole recording and run one tracker on it; returns (frames, states).
fn decode_and_filter(bytes: &[u8]) -> (u64, usize) {
    let mut framer = Framer::new();
    let mut tracker = Tracker::new(TrackerSettings::named("relay"));
    let mut frames = 0u64;
    let mut states = 0usize;
    let mut feed = |framer: &mut Framer, tracker: &mut Tracker| {
        while let Some(msg) = framer.next_message() {
            frames += 1;
            for state in tracker.ingest(&msg) {
                black_box(&state);
                states += 1;
            }
        }
    };
    for chunk in bytes.chunks(CHUNK) {
        framer.push(chunk);
        feed(&mut framer, &mut tracker);
    }
    framer.finish();
    feed(&mut framer, &mut tracker);
    if let Some(state) = tracker.finish() {
        black_box(&state);
        states += 1;
    }
    (frames, states)
}

fn bench_throughput(c: &mut Criterion, bytes: &[u8]) {
    // The figures mean something only if the whole recording goes through.
    assert_eq!(decode_only(bytes), FRAMES);
    assert_eq!(decode_and_filter(bytes), (FRAMES, EPOCHS));
    let mut g = c.benchmark_group("decode");
    g.throughput(Throughput::Elements(FRAMES))
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("only", |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                black_box(decode_only(black_box(bytes)));
            }
            let elapsed = start.elapsed();
            record("decode/only", elapsed / iters.max(1) as u32);
            elapsed
        })
    });
    g.bench_function("filter", |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                black_box(decode_and_filter(black_box(bytes)));
            }
            let elapsed = start.elapsed();
            record("decode/filter", elapsed / iters.max(1) as u32);
            elapsed
        })
    });
    g.finish();
}

/// The next event that `pick` accepts, skipping others.
fn wait_for<T>(hub: &TrackingHub, mut pick: impl FnMut(&TrackingEvent) -> Option<T>) -> T {
    let until = Instant::now() + PATIENCE;
    loop {
        let left = until.saturating_duration_since(Instant::now());
        let event = hub
            .events()
            .recv_timeout(left)
            .expect("the hub answers in time");
        if let Some(found) = pick(&event) {
            return found;
        }
    }
}

/// A hub with one UDP tracker bound on a free loopback port, once its socket is bound.
fn udp_hub() -> (TrackingHub, u16) {
    for _ in 0..20 {
        let port = UdpSocket::bind("127.0.0.1:0")
            .and_then(|s| s.local_addr())
            .expect("a free loopback port")
            .port();
        let spec = TrackerSpec {
            settings: TrackerSettings::named("bench"),
            source: Source::parse(&format!("udp://127.0.0.1:{port}")).expect("url"),
        };
        let hub =
            TrackingHub::start_with(vec![spec], None, Delivery::Every).expect("the hub starts");
        // The worker binds in `open` and then says Connected; a bind failure says Reconnecting.
        let bound = wait_for(&hub, |e| match e {
            TrackingEvent::Link {
                link: LinkState::Connected,
                ..
            } => Some(true),
            TrackingEvent::Link {
                link: LinkState::Reconnecting { .. },
                ..
            } => Some(false),
            _ => None,
        });
        if bound {
            return (hub, port);
        }
        // Taken in between: drop this hub (its thread stops) and pick another port.
    }
    panic!("no free loopback UDP port after 20 tries");
}

struct Latencies {
    /// From the last frame's send to the State event's `at`, microseconds.
    to_at: Vec<f64>,
    /// From the last frame's send to this thread having the event, microseconds.
    to_reader: Vec<f64>,
}

fn udp_latency(samples: usize, warmup: usize) -> Latencies {
    let (hub, port) = udp_hub();
    let socket = UdpSocket::bind("127.0.0.1:0").expect("a sending socket");
    socket.connect(("127.0.0.1", port)).expect("connects");
    // Every epoch's frames, encoded before timing starts.
    let total = samples + warmup;
    let epochs: Vec<(f64, Vec<Vec<u8>>)> = (0..total)
        .map(|i| {
            let tow_ms = 200_000_000 + 100 * i as u32;
            let frames = sbp_epochs::epoch(tow_ms, (i % 500) as i32)
                .iter()
                .map(|m| sbp::to_vec(m).expect("encodes"))
                .collect();
            (f64::from(tow_ms) / 1000.0, frames)
        })
        .collect();
    let mut out = Latencies {
        to_at: Vec::with_capacity(samples),
        to_reader: Vec::with_capacity(samples),
    };
    let mut next = Instant::now();
    for (i, (t_s, frames)) in epochs.iter().enumerate() {
        if let Some(wait) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        next += EPOCH_GAP;
        let (last, first) = frames.split_last().expect("four frames");
        for frame in first {
            socket.send(frame).expect("sends");
        }
        let sent = Instant::now();
        socket.send(last).expect("sends");
        let at = wait_for(&hub, |e| match e {
            TrackingEvent::State { state, at } if state.t_s == *t_s => Some(*at),
            _ => None,
        });
        let seen = Instant::now();
        if i >= warmup {
            out.to_at
                .push(at.saturating_duration_since(sent).as_secs_f64() * 1e6);
            out.to_reader.push((seen - sent).as_secs_f64() * 1e6);
        }
        // A slow sample must not make the next ones queue behind it.
        next = next.max(Instant::now());
    }
    drop(hub);
    out
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let rank = (p * (sorted.len() - 1) as f64).round() as usize;
    sorted[rank]
}

fn summary(latencies: &Latencies) {
    println!("\n| benchmark | frames | median per pass (ms) | frames/s (one core) |");
    println!("|---|---|---|---|");
    TIMES.with(|t| {
        for (name, times) in t.borrow().iter() {
            let m = median(times.clone());
            println!(
                "| {name} | {FRAMES} | {:.3} | {:.3} M |",
                m * 1e3,
                FRAMES as f64 / m / 1e6
            );
        }
    });
    println!("\n| loopback UDP, last frame sent to | samples | p50 (us) | p99 (us) | max (us) |");
    println!("|---|---|---|---|---|");
    for (what, xs) in [
        ("State event `at` (published)", &latencies.to_at),
        ("event received by the reader", &latencies.to_reader),
    ] {
        let mut sorted = xs.clone();
        sorted.sort_by(f64::total_cmp);
        println!(
            "| {what} | {} | {:.1} | {:.1} | {:.1} |",
            sorted.len(),
            percentile(&sorted, 0.5),
            percentile(&sorted, 0.99),
            sorted[sorted.len() - 1]
        );
    }
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` does not, and runs each once.
    let measuring = std::env::args().any(|a| a == "--bench");
    let mut c = Criterion::default().without_plots().configure_from_args();
    let bytes =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(RECORDING)).expect("recording");
    bench_throughput(&mut c, &bytes);
    let latencies = if measuring {
        udp_latency(LATENCY_SAMPLES, LATENCY_WARMUP)
    } else {
        udp_latency(50, 5)
    };
    c.final_summary();
    summary(&latencies);
}
