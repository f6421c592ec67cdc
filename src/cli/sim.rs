//! `cinepilot sim vehicle`: the simulated Solo on 127.0.0.1 (MAVLink 2 over UDP), for
//! `cinepilot fly --vehicle udpin:127.0.0.1:14550` or any ground station.
//!
//! `cinepilot sim piksi`: run one simulated Piksi that sends real SBP frames over UDP to a
//! loopback address, so `cinepilot track --source udp://...` (or the console) can be tried with
//! no hardware. Commands on stdin steer it while it runs (fix loss and recovery, packet loss and
//! delay, where the subject walks); at the end it prints one JSON line of what it sent.

use std::io::{BufRead, Write};
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use clap::{Args, Subcommand, ValueEnum};
use serde_json::json;

use crate::cli::CliError;
use crate::core::geometry::Vec3;
use crate::sim::piksi::{LinkImpairment, Motion, MotionScript, MotionTarget, NoiseProfile};
use crate::sim::{FixRequest, PiksiConfig, PiksiControl, PiksiEmitter, SimPiksi};
use crate::tracking::GeodeticOrigin;

#[derive(Debug, Args)]
pub struct SimArgs {
    #[command(subcommand)]
    pub what: SimWhat,
}

#[derive(Debug, Subcommand)]
pub enum SimWhat {
    /// A simulated Piksi tracker sending SBP over UDP to 127.0.0.1.
    Piksi(PiksiArgs),
    /// The simulated Solo: ArduCopter over MAVLink 2 on UDP, 127.0.0.1 only.
    Vehicle(VehicleArgs),
}

#[derive(Debug, Args)]
pub struct VehicleArgs {
    /// Where telemetry goes (a ground station listening with udpin:127.0.0.1:14550).
    #[arg(long, default_value = "127.0.0.1:14550", value_name = "ADDR:PORT")]
    pub gcs: SocketAddr,
    /// Also carry a simulated RTK Piksi sending SBP here.
    #[arg(long, value_name = "ADDR:PORT")]
    pub piksi_to: Option<SocketAddr>,
    /// Light gusts instead of calm air.
    #[arg(long)]
    pub wind: bool,
    /// Where it stands at boot: east and north of its origin (37.4275, -122.1697, 30 m), metres.
    #[arg(long, num_args = 2, value_names = ["E", "N"], allow_negative_numbers = true, default_values_t = [0.0, 0.0])]
    pub at: Vec<f64>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Boot as a real autopilot does: a GPS 3D fix (and home) after GPS_S seconds, a position
    /// estimate good enough to arm after EKF_S (ArduCopter SITL: 7 and 38). Default: ready at
    /// once.
    #[arg(long, num_args = 2, value_names = ["GPS_S", "EKF_S"])]
    pub boot: Option<Vec<f64>>,
    /// Stop after this many seconds (else on Ctrl-C).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ProfileArg {
    Rtk,
    Conventional,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MotionArg {
    Standing,
    Swaying,
    Walking,
    HeadTurn,
    Interactive,
}

#[derive(Debug, Args)]
pub struct PiksiArgs {
    /// Where to send the datagrams (a loopback address only).
    #[arg(long, default_value = "127.0.0.1:55601", value_name = "ADDR:PORT")]
    pub to: SocketAddr,
    #[arg(long, value_enum, default_value = "rtk")]
    pub profile: ProfileArg,
    #[arg(long, value_enum, default_value = "swaying")]
    pub motion: MotionArg,
    /// SBP sender id.
    #[arg(long, default_value_t = 4242)]
    pub sender: u16,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the subject stands: east and north of the base station, metres.
    #[arg(long, num_args = 2, value_names = ["E", "N"], allow_negative_numbers = true, default_values_t = [0.0, 0.0])]
    pub at: Vec<f64>,
    /// The base station (the ENU origin): latitude, longitude (degrees), height (m).
    #[arg(long, num_args = 3, value_names = ["LAT", "LON", "ALT"], allow_negative_numbers = true, default_values_t = [37.4275, -122.1697, 30.0])]
    pub base: Vec<f64>,
    /// Probability that a frame is lost.
    #[arg(long, default_value_t = 0.0)]
    pub loss: f64,
    /// Extra delay of every frame, seconds.
    #[arg(long, default_value_t = 0.0)]
    pub delay: f64,
    /// Stop after this many seconds (else at the end of stdin or on Ctrl-C).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
}

/// What the stdin commands look like, for the error message.
const COMMANDS: &str = "fix auto|fixed|float|spp|none, loss P, delay S, goto E N [BEARING_DEG]";

fn config(args: &PiksiArgs) -> Result<PiksiConfig, CliError> {
    let bad = |m: String| CliError::BadInput(m);
    if !args.to.ip().is_loopback() {
        return Err(bad(format!(
            "--to: the simulator sends only to loopback (127.0.0.1), not to {}",
            args.to
        )));
    }
    if !(0.0..=1.0).contains(&args.loss) {
        return Err(bad(format!("--loss: {} is not a probability", args.loss)));
    }
    if !(args.delay.is_finite() && args.delay >= 0.0) {
        return Err(bad(format!("--delay: {} s is not a delay", args.delay)));
    }
    check_duration(args.duration)?;
    let origin = GeodeticOrigin {
        lat_deg: args.base[0],
        lon_deg: args.base[1],
        height_m: args.base[2],
    };
    if !(origin.lat_deg.abs() <= 90.0 && origin.lon_deg.abs() <= 180.0) {
        return Err(bad("--base: latitude or longitude out of range".into()));
    }
    let script = match args.motion {
        MotionArg::Standing => MotionScript::Standing,
        MotionArg::Swaying => MotionScript::Swaying,
        MotionArg::Walking => MotionScript::walking(),
        MotionArg::HeadTurn => MotionScript::head_turn(),
        MotionArg::Interactive => MotionScript::interactive(),
    };
    let profile = match args.profile {
        ProfileArg::Rtk => NoiseProfile::rtk(),
        ProfileArg::Conventional => NoiseProfile::conventional(),
    };
    let ground = Vec3::new(args.at[0], args.at[1], 0.0);
    let motion = Motion::new(script, ground, 0.0);
    Ok(PiksiConfig::new(
        args.sender,
        profile,
        motion,
        origin,
        args.seed,
    ))
}

/// Apply one stdin command; the error says what was wrong with it.
fn command(line: &str, control: &PiksiControl) -> Result<(), String> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let number = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{s}` is not a number"))
    };
    match words.as_slice() {
        [] => Ok(()),
        ["fix", mode] => {
            let request = match *mode {
                "auto" => FixRequest::Auto,
                "fixed" => FixRequest::Fixed,
                "float" => FixRequest::Float,
                "spp" => FixRequest::Spp,
                "none" => FixRequest::NoFix,
                other => return Err(format!("unknown fix `{other}`")),
            };
            control.set_fix(request);
            Ok(())
        }
        ["loss", p] => {
            let p = number(p)?;
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("{p} is not a probability"));
            }
            control.set_loss_probability(p);
            Ok(())
        }
        ["delay", s] => {
            let s = number(s)?;
            if s < 0.0 {
                return Err(format!("{s} s is not a delay"));
            }
            control.set_extra_delay_s(s);
            Ok(())
        }
        ["goto", e, n, rest @ ..] if rest.len() <= 1 => {
            let bearing_deg = rest.first().map_or(Ok(0.0), |b| number(b))?;
            let target = MotionTarget {
                ground_m: Vec3::new(number(e)?, number(n)?, 0.0),
                heading_rad: bearing_deg.to_radians(),
            };
            control.set_target(target).map_err(|e| e.to_string())
        }
        _ => Err(format!("unknown command `{line}`: expected {COMMANDS}")),
    }
}

fn run_piksi(args: &PiksiArgs, out: &mut impl Write) -> Result<(), CliError> {
    let config = config(args)?;
    let impairment = LinkImpairment {
        loss_probability: args.loss,
        extra_delay_s: args.delay,
    };
    let name = format!("{}", args.sender);
    let emitter = PiksiEmitter::spawn(&name, SimPiksi::new(config), args.to, impairment)
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    let control = emitter.control();
    let done = Arc::new(AtomicBool::new(false));
    {
        let done = done.clone();
        let _ = ctrlc::set_handler(move || done.store(true, Ordering::SeqCst));
    }
    {
        // Stdin commands steer the simulator; its end stops it when no duration is given.
        let done = done.clone();
        let control = control.clone();
        let until_end = args.duration.is_none();
        std::thread::Builder::new()
            .name("sim-piksi-stdin".into())
            .spawn(move || {
                for line in std::io::stdin().lock().lines().map_while(Result::ok) {
                    if let Err(e) = command(&line, &control) {
                        eprintln!("sim piksi: {e}");
                    }
                }
                if until_end {
                    done.store(true, Ordering::SeqCst);
                }
            })
            .map_err(|e| CliError::BadInput(format!("cannot start the stdin reader: {e}")))?;
    }
    run_until(&done, args.duration);
    let stats = emitter.stop();
    writeln!(
        out,
        "{}",
        json!({"summary": {
            "generated": stats.generated,
            "sent": stats.sent,
            "dropped": stats.dropped,
            "send_errors": stats.send_errors,
        }})
    )?;
    Ok(())
}

/// Wait until `done` is set (Ctrl-C, the end of stdin) or `duration_s` has passed.
fn run_until(done: &AtomicBool, duration_s: Option<f64>) {
    let started = Instant::now();
    while !done.load(Ordering::SeqCst)
        && duration_s.is_none_or(|d| started.elapsed().as_secs_f64() < d)
    {
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Fails for a `--duration` that is not a positive number of seconds.
fn check_duration(duration_s: Option<f64>) -> Result<(), CliError> {
    match duration_s {
        Some(d) if !(d.is_finite() && d > 0.0) => Err(CliError::BadInput(format!(
            "--duration: {d} is not a positive number"
        ))),
        _ => Ok(()),
    }
}

fn run_vehicle(args: &VehicleArgs, out: &mut impl Write) -> Result<(), CliError> {
    use crate::sim::solo::{SoloPiksiConfig, WindConfig};
    use crate::sim::{SoloConfig, SoloServer};
    check_duration(args.duration)?;
    let mut config = SoloConfig::with_gcs(args.gcs);
    config.seed = args.seed;
    config.start_m = Vec3::new(args.at[0], args.at[1], 0.0);
    config.piksi = args.piksi_to.map(SoloPiksiConfig::rtk);
    if args.wind {
        config.wind = WindConfig::light();
    }
    if let Some(boot) = &args.boot {
        if !boot.iter().all(|s| s.is_finite() && *s >= 0.0) {
            return Err(CliError::BadInput(format!(
                "--boot: {} {} are not times from boot",
                boot[0], boot[1]
            )));
        }
        config.boot = crate::sim::solo::BootTimes {
            gps_fix_after_s: boot[0],
            position_estimate_after_s: boot[0].max(boot[1]),
        };
    }
    let server =
        SoloServer::spawn(config).map_err(|e| CliError::BadInput(format!("--gcs: {e}")))?;
    eprintln!(
        "sim vehicle: MAVLink on udp {} (telemetry to {}); Ctrl-C stops it",
        server.local_addr(),
        args.gcs
    );
    let done = Arc::new(AtomicBool::new(false));
    {
        let done = done.clone();
        let _ = ctrlc::set_handler(move || done.store(true, Ordering::SeqCst));
    }
    run_until(&done, args.duration);
    let stats = server.stop();
    writeln!(
        out,
        "{}",
        json!({"summary": {"frames_in": stats.frames_in, "frames_out": stats.frames_out,
                           "frames_rejected": stats.frames_rejected}})
    )?;
    Ok(())
}

pub fn run(args: &SimArgs, out: &mut impl Write) -> Result<(), CliError> {
    match &args.what {
        SimWhat::Piksi(p) => run_piksi(p, out),
        SimWhat::Vehicle(v) => run_vehicle(v, out),
    }
}
