//! `tma run`'s driver: launch the cell (or attach to one), wait until every
//! process is alive and every bridge says `ready` in its heartbeat
//! ([`crate::cell_ready`]), send the task, follow it to the end and stop what
//! it started.
//!
//! A peer that dies or falls silent, a task that does not finish in time and
//! Ctrl-C all end the run with a [`Report`] saying so, never a hang. With the
//! sim bridge a task the GMP reports done fails when MuJoCo has a piece off
//! its place pose or saw an unplanned contact with a piece.

use crate::cell_ready::{alive, blockers, Beats, LOST_DURING_TASK};
use crate::launch::{Launch, LaunchError, ProcessSpec};
use crate::run::report::Report;
use crate::run::watch::{Outcome, Watch};
use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};
use tma_auth::{Sessions, Signer};
use tma_bus::{BusError, Lcm, Received};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{
    CellState, Heartbeat, Sequence, SequenceFeedback, TaskRequest, TaskStatus,
};

/// After `STATE_DONE`, how long pieces may settle before placement is judged.
pub const SETTLE: Duration = Duration::from_millis(600);

/// What to run.
pub struct RunConfig {
    /// Processes to start; empty with `attach`.
    pub launch: Vec<ProcessSpec>,
    /// Names whose heartbeats must be there (the launch file's processes).
    pub expect: Vec<String>,
    /// Names whose heartbeats must say `ready` before the task is sent (the
    /// launch file's `ready = true` processes: the bridges).
    pub ready: Vec<String>,
    /// The bus.
    pub url: String,
    /// Whether a sim bridge publishes `CELL_STATE` (pieces and contacts).
    pub sim: bool,
    /// How long processes may take to come up.
    pub ready_timeout: Duration,
    /// How long the task may take from the request to `STATE_DONE`.
    pub timeout: Duration,
    /// Signs the task request (with the cell's key).
    pub signer: Signer,
    /// The task planner's process name: the request names its session.
    pub task_planner: String,
}

/// Why a run could not even start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The bus failed.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// A process could not be started.
    #[error(transparent)]
    Launch(#[from] LaunchError),
}

/// Rewrites the sim bridge's `--speed`/`--seed`/`--pieces`/`--scenario` (a
/// bridge is recognised by its binary `tma-sim-bridge`), so the model it
/// generates at start holds the task's pieces (it would rebuild for the task
/// anyway, but then a stale start is never seen);
/// gives every process `--log warn` unless its arguments set `--log`.
pub fn prepare(
    mut specs: Vec<ProcessSpec>,
    speed: &str,
    scenario_file: &Path,
    models: &Path,
) -> Vec<ProcessSpec> {
    for s in specs.iter_mut() {
        let name = Path::new(&s.bin)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned());
        let is_sim = name.as_deref() == Some("tma-sim-bridge");
        // Every process that reads the cell file reads the run's, unless its
        // launch-file entry names one (the task planner reads none).
        let reads_cell = matches!(
            name.as_deref(),
            Some("tma-sim-bridge" | "tma-motion-planner" | "tma-global-motion-planner")
        );
        if reads_cell
            && !s
                .args
                .iter()
                .any(|a| a == "--models" || a.starts_with("--models="))
        {
            s.args
                .extend(["--models".into(), models.display().to_string()]);
        }
        if is_sim {
            for flag in ["--speed", "--seed", "--pieces", "--scenario"] {
                remove_flag(&mut s.args, flag);
            }
            s.args.extend([
                "--speed".into(),
                speed.into(),
                "--scenario".into(),
                scenario_file.display().to_string(),
            ]);
        }
        if !s
            .args
            .iter()
            .any(|a| a == "--log" || a.starts_with("--log="))
        {
            s.args.extend(["--log".into(), "warn".into()]);
        }
    }
    specs
}

/// Removes `flag VALUE` and `flag=VALUE` from `args`.
fn remove_flag(args: &mut Vec<String>, flag: &str) {
    let mut out = Vec::with_capacity(args.len());
    let mut it = args.drain(..);
    while let Some(a) = it.next() {
        if a == flag {
            it.next();
        } else if !a.starts_with(&format!("{flag}=")) {
            out.push(a);
        }
    }
    drop(it);
    *args = out;
}

struct Inboxes {
    heartbeat: Receiver<Received<Heartbeat>>,
    status: Receiver<Received<TaskStatus>>,
    sequence: Receiver<Received<Sequence>>,
    feedback: Receiver<Received<SequenceFeedback>>,
    cell: Receiver<Received<CellState>>,
}

/// Runs one task. `progress` gets a line per event; `stop` ends the run
/// (Ctrl-C). Returns the report, whose `state` says how it ended.
pub fn run(
    config: &RunConfig,
    request: TaskRequest,
    mut watch: Watch,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&str),
) -> Result<Report, RunError> {
    let started = Instant::now();
    let mut lcm = Lcm::new(&config.url)?;
    let ib = Inboxes {
        heartbeat: lcm.inbox(channels::HEARTBEAT)?.1,
        status: lcm.inbox(channels::TASK_STATUS)?.1,
        sequence: lcm.inbox(channels::SEQUENCE)?.1,
        feedback: lcm.inbox(channels::SEQUENCE_FEEDBACK)?.1,
        cell: lcm.inbox(channels::CELL_STATE)?.1,
    };
    let mut launch = if config.launch.is_empty() {
        None
    } else {
        progress(&format!(
            "launching {} process(es) on {}",
            config.launch.len(),
            config.url
        ));
        Some(Launch::start(config.launch.clone(), &config.url)?)
    };
    let mut beats: Beats = HashMap::new();
    let mut sessions = Sessions::default();
    let end = |state: &str, error: String, watch: &Watch| {
        Ok(watch.report(state, Some(error), started.elapsed().as_secs_f64()))
    };

    // Every process alive, every bridge ready, the pieces where the task says.
    let deadline = Instant::now() + config.ready_timeout;
    let mut said: HashMap<String, String> = HashMap::new();
    loop {
        lcm.handle_timeout(Duration::from_millis(50))?;
        drain_heartbeats(&ib, &mut beats, &mut sessions);
        for c in ib.cell.try_iter() {
            watch.on_cell_state(&c.msg);
        }
        if let Some((state, why)) = stopped_or_dead(stop, launch.as_mut(), "while starting") {
            return end(state, why, &watch);
        }
        let mut what = blockers(&config.expect, &config.ready, &beats, Instant::now());
        // A bridge alive but not ready yet: say so once per reason.
        for n in &config.ready {
            if let Some((_, s)) = beats.get(n).filter(|(_, s)| alive(s)) {
                if !tma_wire::readiness::is_ready(s) && said.get(n) != Some(s) {
                    progress(&format!("waiting for {n}: {s}"));
                }
                said.insert(n.clone(), s.clone());
            }
        }
        if config.sim && watch.cell_state().is_none() {
            what.push("CELL_STATE from the sim bridge".into());
        }
        if what.is_empty() {
            break;
        }
        if Instant::now() >= deadline {
            return end(
                "not_ready",
                format!(
                    "not ready within {:.0} s on {}: {}",
                    config.ready_timeout.as_secs_f64(),
                    config.url,
                    what.join(", ")
                ),
                &watch,
            );
        }
    }
    if !config.ready.is_empty() {
        progress(&format!(
            "every bridge is ready: {}",
            config.ready.join(", ")
        ));
    }
    // A bridge whose model holds other pieces rebuilds it for the task when
    // it receives it (idle) or says `waiting` (busy): the start is checked
    // again on every CELL_STATE until it holds, and must before done.
    let mut start_error = watch.cell_state().and_then(|c| watch.check_start(c).err());
    if let Some(e) = &start_error {
        progress(&format!(
            "the sim bridge's model is not the task's yet (it rebuilds for the task): {e}"
        ));
    }
    progress(&format!(
        "every process is up ({}); sending task {}",
        config.expect.join(", "),
        request.request_id
    ));

    let mut request = request;
    let session = sessions.of(&config.task_planner);
    if let Err(e) = config.signer.sign(&mut request, session) {
        return end(
            "failed",
            format!("the task request cannot be signed: {e}"),
            &watch,
        );
    }
    let sent = Instant::now();
    lcm.publish(channels::TASK_REQUEST, &request)?;
    // The cell as the task found it: a process that comes back with another
    // session died during the task (and was started again).
    let at_start = sessions.clone();
    let mut done_at: Option<Instant> = None;
    loop {
        lcm.handle_timeout(Duration::from_millis(20))?;
        let t = sent.elapsed().as_secs_f64();
        let mut lines = Vec::new();
        for c in ib.cell.try_iter() {
            if start_error.is_some() {
                start_error = watch.check_start(&c.msg).err();
            }
            lines.extend(watch.on_cell_state(&c.msg));
        }
        for s in ib.sequence.try_iter() {
            lines.extend(watch.on_sequence(&s.msg));
        }
        for f in ib.feedback.try_iter() {
            lines.extend(watch.on_feedback(&f.msg));
        }
        for s in ib.status.try_iter() {
            lines.extend(watch.on_status(&s.msg, t));
        }
        for l in lines {
            progress(&format!("[{t:6.1} s] {l}"));
        }
        drain_heartbeats(&ib, &mut beats, &mut sessions);
        match watch.outcome() {
            Some(Outcome::Failed(e)) => {
                let e = e.clone();
                return end("failed", e, &watch);
            }
            Some(Outcome::Done) => {
                let at = *done_at.get_or_insert_with(Instant::now);
                if !config.sim || at.elapsed() >= SETTLE {
                    if let Some(e) = start_error.take() {
                        return end(
                            "failed",
                            format!("the sim bridge never held the task's pieces: {e}"),
                            &watch,
                        );
                    }
                    let r = watch.report("done", None, started.elapsed().as_secs_f64());
                    if config.sim && r.pieces_placed < r.pieces_total {
                        let e = format!(
                            "the global motion planner reported done, but in MuJoCo piece(s) {:?} are not at their place pose",
                            r.pieces_not_placed
                        );
                        return end("failed", e, &watch);
                    }
                    if let Some(e) = watch.piece_contacts_error().filter(|_| config.sim) {
                        let e = format!("the global motion planner reported done, but {e}");
                        return end("failed", e, &watch);
                    }
                    return Ok(r);
                }
                continue;
            }
            None => {}
        }
        if let Some((state, why)) = stopped_or_dead(stop, launch.as_mut(), "during the task") {
            return end(state, why, &watch);
        }
        let silent: Vec<String> = config
            .expect
            .iter()
            .filter(|n| {
                beats
                    .get(*n)
                    .is_none_or(|(at, s)| at.elapsed() > LOST_DURING_TASK || !alive(s))
            })
            .cloned()
            .collect();
        let restarted: Vec<&String> = config
            .expect
            .iter()
            .filter(|n| at_start.of(n) != 0 && sessions.of(n) != at_start.of(n))
            .collect();
        if let Some(n) = restarted.first() {
            return end(
                "process_died",
                format!("{n} died during the task and was started again (a new session)"),
                &watch,
            );
        }
        if !silent.is_empty() {
            return end(
                "process_died",
                format!(
                    "no live heartbeat from {} for {:.0} s: it stopped or hangs",
                    silent.join(", "),
                    LOST_DURING_TASK.as_secs_f64()
                ),
                &watch,
            );
        }
        if sent.elapsed() > config.timeout {
            return end(
                "timeout",
                format!(
                    "task not done within --timeout-s {:.0}; last status: {}",
                    config.timeout.as_secs_f64(),
                    match watch.last_status() {
                        "" => "none",
                        l => l,
                    }
                ),
                &watch,
            );
        }
    }
}

/// Ctrl-C, or a launched process that exited: the report's state and why.
fn stopped_or_dead(
    stop: &AtomicBool,
    launch: Option<&mut Launch>,
    when: &str,
) -> Option<(&'static str, String)> {
    if stop.load(Ordering::Relaxed) {
        return Some(("interrupted", format!("interrupted (Ctrl-C) {when}")));
    }
    let dead = launch.map(Launch::supervise).unwrap_or_default();
    (!dead.is_empty()).then(|| {
        let why = format!(
            "process(es) {} exited {when} (their output is above)",
            dead.join(", ")
        );
        ("process_died", why)
    })
}

fn drain_heartbeats(ib: &Inboxes, beats: &mut Beats, sessions: &mut Sessions) {
    for h in ib.heartbeat.try_iter() {
        sessions.on_heartbeat(&h.msg);
        beats.insert(h.msg.name.clone(), (Instant::now(), h.msg.state.clone()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(name: &str, bin: &str, args: &[&str]) -> ProcessSpec {
        ProcessSpec {
            name: name.into(),
            bin: bin.into(),
            args: args.iter().map(|s| s.to_string()).collect(),
            bridge: None,
            restart: false,
            max_restarts: 0,
            ready: false,
        }
    }

    #[test]
    fn the_sim_bridge_gets_the_task_scenario_and_speed() {
        let specs = vec![
            spec(
                "sim",
                "tma-sim-bridge",
                &[
                    "--speed", "1.0", "--seed=4", "--pieces", "8", "--models", "m",
                ],
            ),
            spec(
                "mp",
                "tma-motion-planner",
                &["--arm", "left", "--log", "debug"],
            ),
        ];
        let out = prepare(
            specs,
            "max",
            Path::new("/tmp/s.json"),
            Path::new("/tmp/cell"),
        );
        assert_eq!(
            out[0].args,
            [
                "--models",
                "m",
                "--speed",
                "max",
                "--scenario",
                "/tmp/s.json",
                "--log",
                "warn"
            ]
        );
        // The run's cell file goes to every process that reads one.
        assert_eq!(
            out[1].args,
            ["--arm", "left", "--log", "debug", "--models", "/tmp/cell"]
        );
    }

    /// A udpm URL of this test's own (random group and port).
    fn unique_url(salt: u64) -> String {
        let x = (tma_bus::runtime::now_utime() as u64
            ^ (u64::from(std::process::id()) << 20)
            ^ (salt << 40)) as u32;
        format!(
            "udpm://239.255.{}.{}:{}?ttl=0",
            (x >> 8) & 0xff,
            (x & 0xfe) | 1,
            20000 + (x >> 16) % 30000
        )
    }

    /// A process `name` on `url` whose heartbeat says `waiting: x` and, from
    /// `ready_after` on, `ready`; every 50 ms until `stop`.
    fn fake_bridge(
        url: &str,
        name: &str,
        ready_after: Option<Duration>,
        stop: std::sync::Arc<AtomicBool>,
    ) -> std::thread::JoinHandle<()> {
        let lcm = Lcm::new(url).expect("udpm needs a multicast route");
        let name = name.to_string();
        std::thread::spawn(move || {
            let t0 = Instant::now();
            while !stop.load(Ordering::Relaxed) {
                let ready = ready_after.is_some_and(|d| t0.elapsed() >= d);
                let hb = Heartbeat {
                    name: name.clone(),
                    state: if ready {
                        tma_wire::readiness::READY.into()
                    } else {
                        tma_wire::readiness::waiting("x")
                    },
                    ..Default::default()
                };
                let _ = lcm.publish(channels::HEARTBEAT, &hb);
                std::thread::sleep(Duration::from_millis(50));
            }
        })
    }

    fn bridge_config(url: String, ready_timeout: Duration) -> RunConfig {
        RunConfig {
            launch: Vec::new(),
            expect: vec!["fake-bridge".into()],
            ready: vec!["fake-bridge".into()],
            url,
            sim: false,
            ready_timeout,
            timeout: Duration::from_millis(300),
            signer: Signer::new(tma_auth::Key::from_hex(&"0".repeat(64)).unwrap(), "tma-run"),
            task_planner: "task-planner".into(),
        }
    }

    #[test]
    fn a_bridge_that_stays_waiting_ends_not_ready_with_its_reason() {
        let config = bridge_config(unique_url(1), Duration::from_millis(800));
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let fake = fake_bridge(&config.url, "fake-bridge", None, stop.clone());
        let req = TaskRequest {
            request_id: 4,
            ..Default::default()
        };
        let mut lines = Vec::new();
        let t = Instant::now();
        let watch = Watch::new(req.clone(), Vec::new());
        let r = run(&config, req, watch, &AtomicBool::new(false), &mut |l| {
            lines.push(l.to_string())
        })
        .unwrap();
        stop.store(true, Ordering::Relaxed);
        fake.join().unwrap();
        assert!(t.elapsed() < Duration::from_secs(3), "{:?}", t.elapsed());
        assert_eq!(r.state, "not_ready");
        let e = r.error.unwrap();
        assert!(
            e.starts_with("not ready within 1 s on udpm://")
                && e.ends_with(": fake-bridge (waiting: x)"),
            "{e}"
        );
        assert_eq!(lines, ["waiting for fake-bridge: waiting: x"]);
    }

    #[test]
    fn the_task_goes_out_only_once_every_bridge_is_ready() {
        let config = bridge_config(unique_url(2), Duration::from_secs(10));
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let ready_after = Duration::from_millis(600);
        let fake = fake_bridge(&config.url, "fake-bridge", Some(ready_after), stop.clone());
        let mut lcm = Lcm::new(&config.url).unwrap();
        let (_, requests) = lcm.inbox::<TaskRequest>(channels::TASK_REQUEST).unwrap();
        let req = TaskRequest {
            request_id: 5,
            ..Default::default()
        };
        let mut lines = Vec::new();
        let t = Instant::now();
        let watch = Watch::new(req.clone(), Vec::new());
        // Nobody answers the task: the run ends in its (short) timeout.
        let r = run(&config, req, watch, &AtomicBool::new(false), &mut |l| {
            lines.push(format!("{:.2} {l}", t.elapsed().as_secs_f64()))
        })
        .unwrap();
        stop.store(true, Ordering::Relaxed);
        fake.join().unwrap();
        lcm.handle_for(Duration::from_millis(100)).unwrap();
        let sent: Vec<_> = requests.try_iter().collect();
        assert_eq!(r.state, "timeout", "{:?}", r.error);
        assert_eq!(sent.len(), 1);
        assert_eq!(sent[0].msg.request_id, 5);
        assert_eq!(lines.len(), 3, "{lines:?}");
        assert!(lines[0].ends_with(" waiting for fake-bridge: waiting: x"));
        assert!(lines[1].ends_with(" every bridge is ready: fake-bridge"));
        assert!(lines[2].contains(" every process is up (fake-bridge); sending task 5"));
        let ready_at: f64 = lines[1].split(' ').next().unwrap().parse().unwrap();
        assert!(
            ready_at >= ready_after.as_secs_f64(),
            "sent at {ready_at} s, before the bridge was ready"
        );
    }

    #[test]
    fn a_missing_process_is_named_after_the_ready_timeout() {
        let config = RunConfig {
            launch: Vec::new(),
            expect: vec!["nobody-here".into()],
            ready: Vec::new(),
            url: "memq://".into(),
            sim: true,
            ready_timeout: Duration::from_millis(300),
            timeout: Duration::from_secs(1),
            ..bridge_config("memq://".into(), Duration::ZERO)
        };
        let req = TaskRequest {
            request_id: 3,
            ..Default::default()
        };
        let watch = Watch::new(req.clone(), Vec::new());
        let t = Instant::now();
        let r = run(&config, req, watch, &AtomicBool::new(false), &mut |_| {}).unwrap();
        assert!(t.elapsed() < Duration::from_secs(5));
        assert_eq!(r.state, "not_ready");
        let e = r.error.unwrap();
        assert!(
            e.contains("nobody-here (no heartbeat)") && e.contains("CELL_STATE"),
            "{e}"
        );
    }
}
