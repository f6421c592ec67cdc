//! The worker's live shots: a move flown as a live source (its shot kept live on arrival),
//! previews and moves planned from the live camera's motion (`core::handover`, aimed at the
//! shot as it will be on arrival), the move planned again while it flies when the subjects'
//! prediction changes, live and locked, and what the console is shown of it all.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use crate::core::geometry::Vec3;
use crate::core::handover::{Handover, plan_to_arrival};
use crate::core::live::safety::MovingSphere;
use crate::core::live::{LiveController, LiveMode, LiveStatus, SubjectTrack, motion_allowance_m};
use crate::core::model::Scene;
use crate::core::shots::{ShotRequest, session_side};
use crate::director::live::{Handoff, LivePhase, LiveProgress, LiveSource, Subjects};
use crate::director::service::RECOMPOSE_EVERY;
use crate::director::snapshot::{LiveView, Preview, ShotOption};
use crate::director::worker::Worker;
use crate::director::{FLIGHT_MARGIN_M, flight_plan_settings, subjects};
use crate::link::setpoint::{GimbalCommand, WorldFrame};
use crate::link::{Stream, StreamSettings, flight_guards};

/// A move is planned again while it flies when the prediction moves its end this far, m.
const REPLAN_M: f64 = 0.5;
/// The framing error the console plots, seconds.
const FRAMING_SHOWN_S: f64 = 20.0;

/// A live source streaming, as the worker holds it.
pub(super) struct LiveStream {
    progress: Arc<Mutex<LiveProgress>>,
    mode: Arc<Mutex<LiveMode>>,
    handoffs: Arc<Mutex<Option<Handoff>>>,
    /// The shot being flown to or kept.
    request: ShotRequest,
    label: String,
    replans: usize,
    next_check: Instant,
}

impl LiveStream {
    fn progress(&self) -> LiveProgress {
        self.progress
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }
}

impl Worker {
    /// Stream `preview` as a live source: the move, then its shot kept live (or locked, with
    /// live shots off).
    pub(super) fn start_live(
        &mut self,
        preview: &Preview,
        world: WorldFrame,
        gimbal: GimbalCommand,
    ) -> Result<Stream, String> {
        let profile = &self.config.profile;
        let first = preview.plan.trajectory.samples[0];
        let controller = LiveController::new(
            preview.request,
            &first,
            profile,
            profile.live,
            FLIGHT_MARGIN_M,
        );
        let source = LiveSource::new(
            controller,
            self.config.scene.clone(),
            self.config.library.clone(),
            Subjects::Tracked(self.shared.hub.clone()),
            self.shared.session.clone(),
            world,
            profile.link.setpoint_rate_hz,
            None,
        )
        .opening_with(handoff_of(preview, 0));
        let mode = source.mode();
        *mode.lock().unwrap_or_else(PoisonError::into_inner) = self.live_mode();
        let live = LiveStream {
            progress: source.progress(),
            mode,
            handoffs: source.handoffs(),
            request: preview.request,
            label: preview.label.clone(),
            replans: 0,
            next_check: Instant::now() + RECOMPOSE_EVERY,
        };
        let session = &self.shared.session;
        let guard = flight_guards(
            session,
            profile,
            Some((&self.shared.hub, self.roles.as_slice())),
        );
        let stream = Stream::start_source(
            session.clone(),
            Box::new(source),
            StreamSettings { world, gimbal },
            Some(guard),
        )
        .map_err(|e| e.to_string())?;
        self.live = Some(live);
        Ok(stream)
    }

    fn live_mode(&self) -> LiveMode {
        if self.live_enabled {
            LiveMode::Live
        } else {
            LiveMode::Locked
        }
    }

    /// Live shots on or off; a live shot streaming switches between live and locked.
    pub(super) fn set_live(&mut self, enabled: bool) {
        self.live_enabled = enabled;
        let mode = self.live_mode();
        if let Some(live) = &self.live {
            *live.mode.lock().unwrap_or_else(PoisonError::into_inner) = mode;
            self.shared.log(format!(
                "{}: {}",
                live.label,
                if enabled {
                    "live (the camera follows the subjects)"
                } else {
                    "locked (the pose holds, the safety still on)"
                }
            ));
        }
        self.shared.update(|s| s.live.enabled = enabled);
    }

    /// Whether the stream running is a live source (previews and moves are planned from its
    /// motion).
    pub(super) fn streaming_live(&self) -> bool {
        self.live.is_some() && self.stream.is_some()
    }

    /// The subjects as tracked now.
    fn tracks(&self) -> [SubjectTrack; 2] {
        let standing = subjects::standing_tracks(&self.config.scene);
        subjects::tracks_now(&self.config.scene, &self.shared.hub, &standing)
    }

    /// Plan a move to `option` from the live source's latest setpoint, aimed at the shot as
    /// it will be on arrival; and the tick it is planned from.
    pub(super) fn plan_from_live(
        &mut self,
        option: &ShotOption,
        request: ShotRequest,
    ) -> Result<(Preview, usize), String> {
        let live = self.live.as_ref().ok_or("no live shot streams")?;
        let (tick, start) = live
            .progress()
            .cursor
            .ok_or("the live shot has not started")?;
        let tracks = self.tracks();
        let truth = subjects::planning_scene(&self.config.scene, Some(&self.shared.hub), 0.0)?;
        let planning = self.with_allowances(
            subjects::planning_scene(&self.config.scene, Some(&self.shared.hub), FLIGHT_MARGIN_M)?,
            &tracks,
            &start.look_from_m,
        );
        let side = request
            .side
            .map_or_else(|| session_side(&planning).map_err(|e| e.to_string()), Ok)?;
        let params = self.config.profile.live;
        // Predicted as the live shot predicts: a subject who sways (below the standing speed)
        // stands, the velocity fading in up to the moving speed.
        let velocities =
            tracks.map(|t| t.velocity_m_s * params.motion_share(t.velocity_m_s.norm()));
        // The camera arrives moving with the pair where live shots are on, at rest where not.
        let frame_velocity_m_s = if self.live_enabled {
            0.5 * (velocities[0] + velocities[1])
        } else {
            Vec3::zeros()
        };
        let moving: Vec<MovingSphere> = truth
            .subjects
            .iter()
            .zip(&velocities)
            .map(|(s, v)| MovingSphere {
                centre_m: s.position_m,
                velocity_m_s: *v,
                radius_m: s.d_min_m,
                growth_m_s: params.subject_speed_uncertainty_m_s,
            })
            .collect();
        let settings = flight_plan_settings(&self.config.profile);
        let profile = self.config.profile.paced(self.move_pace);
        let handover = Handover {
            side,
            profile: &profile,
            settings: &settings,
            moving: &moving,
            after_stop_s: params.after_stop_s,
            frame_velocity_m_s,
        };
        let arrival = plan_to_arrival(
            &handover,
            &planning,
            &velocities,
            &self.config.library,
            &request,
            &start,
            &mut self.workspace,
        )
        .map_err(|e| e.to_string())?;
        let framing = arrival.shot.framing_target(&self.config.scene.camera);
        Ok((
            Preview {
                label: option.label.clone(),
                target: option.target,
                plan: arrival.plan,
                planning_scene: arrival.scene,
                side,
                pace: self.move_pace,
                request,
                framing,
                from_motion: true,
            },
            tick,
        ))
    }

    /// `planning` with each walking subject's sphere grown by the live shot's motion
    /// allowance (its stops stay clear of a camera moving with it).
    fn with_allowances(
        &self,
        mut planning: Scene,
        tracks: &[SubjectTrack; 2],
        camera_m: &Vec3,
    ) -> Scene {
        let (profile, params) = (&self.config.profile, &self.config.profile.live);
        for (subject, track) in planning.subjects.iter_mut().zip(tracks) {
            let share = params.motion_share(track.velocity_m_s.norm());
            subject.d_min_m += motion_allowance_m(profile, params, camera_m, track, share);
        }
        planning
    }

    /// Fly `preview`'s shot from the live camera: planned again from its latest setpoint
    /// (the preview was planned from an earlier one) and handed over at the next tick.
    pub(super) fn fly_from_live(&mut self, preview: &Preview) {
        let option = ShotOption {
            label: preview.label.clone(),
            shot: preview.request.shot,
            primary: preview.request.primary,
            pose: Ok(preview.plan.trajectory.samples[0].pose()),
            target: preview.target,
            framing: Some(preview.framing),
        };
        match self.plan_from_live(&option, preview.request) {
            Ok((fresh, tick)) => {
                let duration_s = fresh.plan.trajectory.timing.duration_s;
                self.queue(&fresh, tick);
                if let Some(live) = &mut self.live {
                    live.request = fresh.request;
                    live.label = fresh.label.clone();
                }
                self.streaming = Some(fresh.label.clone());
                self.shared.log(format!(
                    "fly {}: from the moving camera, {duration_s:.1} s",
                    fresh.label
                ));
                self.wanted_preview = None;
                self.shared.update(|s| s.preview = None);
            }
            Err(e) => self.shared.warn(format!("fly {}: {e}", preview.label)),
        }
    }

    fn queue(&self, preview: &Preview, tick: usize) {
        if let Some(live) = &self.live {
            *live.handoffs.lock().unwrap_or_else(PoisonError::into_inner) =
                Some(handoff_of(preview, tick));
        }
    }

    /// Publish the live shot; while its move flies, plan it again when the prediction of
    /// where the shot will be on arrival has moved.
    pub(super) fn watch_live(&mut self) {
        let Some(live) = &self.live else {
            return;
        };
        let progress = live.progress();
        let now = Instant::now();
        let recheck = now >= live.next_check;
        let (request, label) = (live.request, live.label.clone());
        let view = live_view(&progress, live.replans);
        let framing = recent(&progress.errors);
        self.shared.update(|s| {
            s.live.view = Some(view.clone());
            s.live.framing = framing.clone();
        });
        let Some(LivePhase::Moving {
            end_m, last_tick, ..
        }) = progress.phase
        else {
            return;
        };
        if !recheck || progress.cursor.is_none_or(|(k, _)| k + 5 >= last_tick) {
            return;
        }
        if let Some(live) = &mut self.live {
            live.next_check = now + RECOMPOSE_EVERY;
        }
        let option = ShotOption {
            label: label.clone(),
            shot: request.shot,
            primary: request.primary,
            pose: Err(String::new()),
            target: None,
            framing: None,
        };
        let Ok((fresh, tick)) = self.plan_from_live(&option, request) else {
            return;
        };
        let moved_m = fresh
            .plan
            .trajectory
            .samples
            .last()
            .map_or(0.0, |s| (s.look_from_m - end_m).norm());
        if moved_m > REPLAN_M {
            self.queue(&fresh, tick);
            if let Some(live) = &mut self.live {
                live.replans += 1;
            }
            self.shared.log(format!(
                "fly {label}: planned again in flight (the subjects' prediction moved the shot \
                 {moved_m:.1} m)"
            ));
        }
    }

    /// Plan the preview again from where the moving camera is now (twice a second), so that
    /// what is shown is what would fly; a preview the motion refused is tried again each time
    /// (the subjects walk on) until one is planned or another shot is asked for.
    pub(super) fn refresh_live_preview(&mut self) {
        if !self.streaming_live() {
            return;
        }
        let snapshot = self.shared.snapshot.load_full();
        let label = match (&snapshot.preview, &self.wanted_preview) {
            (Some(p), _) if p.from_motion => p.label.clone(),
            (None, Some(label)) => label.clone(),
            _ => return,
        };
        let Some(option) = snapshot.shots.iter().find(|o| o.label == label) else {
            return;
        };
        let Some(side) = snapshot.side else {
            return;
        };
        let request = ShotRequest {
            shot: option.shot,
            primary: option.primary,
            side: Some(side),
        };
        match self.plan_from_live(option, request) {
            Ok((fresh, _)) => {
                if snapshot.preview.is_none() {
                    self.shared.log(format!(
                        "preview {label}: from the moving camera, {:.1} s",
                        fresh.plan.trajectory.timing.duration_s
                    ));
                }
                self.shared
                    .update(|s| s.preview = Some(Arc::new(fresh.clone())));
            }
            Err(e) => {
                if snapshot.preview.is_some() {
                    self.shared.warn(format!("preview {label}: {e}"));
                }
                self.shared.update(|s| s.preview = None);
            }
        }
    }

    /// The live stream has ended.
    pub(super) fn end_live(&mut self) {
        self.wanted_preview = None;
        if self.live.take().is_some() {
            self.shared.update(|s| s.live.view = None);
        }
    }
}

/// A preview as a move for the live source, from tick `tick`'s setpoint.
fn handoff_of(preview: &Preview, tick: usize) -> Handoff {
    Handoff {
        from_tick: tick,
        trajectory: preview.plan.trajectory.clone(),
        request: preview.request,
        label: preview.label.clone(),
        framing: preview.framing,
    }
}

fn live_view(progress: &LiveProgress, replans: usize) -> LiveView {
    let (label, moving, mode) = match &progress.phase {
        Some(LivePhase::Moving { label, .. }) => (label.clone(), true, LiveMode::Live),
        Some(LivePhase::Live { label, mode }) => (label.clone(), false, *mode),
        None => (String::new(), true, LiveMode::Live),
    };
    let warning = matches!(
        progress.status,
        Some(LiveStatus::Escaping { short_m: Some(_) }) | Some(LiveStatus::Hold(_))
    );
    LiveView {
        label,
        moving,
        mode,
        status: (!moving)
            .then(|| progress.status.as_ref().map(|s| s.describe()))
            .flatten(),
        warning,
        replans,
    }
}

/// The errors of the last [`FRAMING_SHOWN_S`].
pub(super) fn recent(errors: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let Some(&(latest, _)) = errors.last() else {
        return Vec::new();
    };
    let from = errors.partition_point(|e| e.0 < latest - FRAMING_SHOWN_S);
    errors[from..].to_vec()
}
