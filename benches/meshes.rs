//! Real-mesh benchmark: every stage of a full solve (squeezing and
//! stretching, point fingers) on the corpus of real meshes, each mesh in a
//! child process so that its peak RSS is its own, under a time cap and a
//! memory cap. Prints two Markdown tables: sizes, wall seconds per stage
//! and peak RSS; CPU seconds per stage (both threads). A mesh stopped at a
//! cap is listed with the stage it was in.
//!
//! The corpus is the torus of `tests/data/meshes` and the meshes that
//! `scripts/fetch-meshes.sh` puts in `$CAGECHECK_MESHES` (default
//! `~/.cache/cagecheck/meshes`); missing ones are listed as such.
//!
//! `cargo bench --no-default-features --bench meshes [-- [--cap SECS]
//! [--memory-cap GB] [NAME ...]]` (defaults: 300 s, 8 GB; NAME filters by
//! substring).

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use cagecheck::free_space::FreeSpace;
use cagecheck::object::mesh_format::parse_by_extension;
use cagecheck::object::space::PolyhedralObject;
use cagecheck::solve::{solve_spatial_with_progress, MemoryEstimate, Progress, Stage};

/// The corpus: file name, where it lives, what it is.
const CORPUS: &[(&str, bool, &str)] = &[
    ("torus_textured.obj", true, "torus, closed manifold"),
    (
        "franka_link6_collision.obj",
        false,
        "Panda link 6 collision hull",
    ),
    (
        "xarm6_link4_vhacd.obj",
        false,
        "xArm6 link 4, 5 V-HACD hulls",
    ),
    ("bicycle_frame.stl", false, "bicycle frame"),
    ("bicycle_wheel.stl", false, "bicycle wheel"),
    (
        "franka_link1_visual.obj",
        false,
        "Panda link 1 visual, soup",
    ),
];

fn cache_dir() -> PathBuf {
    std::env::var_os("CAGECHECK_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_default())
                .join(".cache/cagecheck/meshes")
        })
}

fn path_of(name: &str, in_tests: bool) -> PathBuf {
    if in_tests {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/meshes")
            .join(name)
    } else {
        cache_dir().join(name)
    }
}

/// A `/proc/<pid>/status` field in MB.
fn status_mb(pid: &str, key: &str) -> Option<f64> {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()?
        .lines()
        .find(|l| l.starts_with(key))?
        .split_whitespace()
        .nth(1)?
        .parse::<f64>()
        .ok()
        .map(|kb| kb / 1024.0)
}

/// CPU seconds of this process so far, all threads (user and system;
/// `/proc` counts in USER_HZ = 100 ticks a second).
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // Fields after the command name (which ends with the last ')').
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
        })
        .unwrap_or(f64::NAN)
}

/// The child: solves one mesh, printing `key value` lines as it goes.
fn child(path: &str) {
    let out = std::io::stdout();
    let say = |line: String| {
        let mut o = out.lock();
        let _ = writeln!(o, "{line}");
        let _ = o.flush();
    };
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let raw = parse_by_extension(path, &bytes).unwrap_or_else(|e| panic!("{path}: {e}"));
    say(format!("triangles {}", raw.faces.len()));
    say("stage repair".into());
    let clock = Instant::now();
    let (object, _) = PolyhedralObject::repaired(&raw).unwrap_or_else(|e| panic!("{path}: {e}"));
    say(format!("time repair {}", clock.elapsed().as_secs_f64()));
    let r = object.repairs();
    let mut kinds = Vec::new();
    if r.welded_vertices > 0 {
        kinds.push(format!("{} welded", r.welded_vertices));
    }
    if !r.degenerate_faces.is_empty() {
        kinds.push(format!("{} degenerate", r.degenerate_faces.len()));
    }
    if !r.repeated_faces.is_empty() {
        kinds.push(format!("{} repeated", r.repeated_faces.len()));
    }
    if r.open_edges > 0 {
        kinds.push(format!("{} open edges", r.open_edges));
    }
    if r.intersecting_faces > 0 {
        kinds.push(format!("{} crossing pairs", r.intersecting_faces));
    }
    if r.winding_solid {
        kinds.push("winding solid".into());
    }
    say(format!(
        "repairs {}",
        if kinds.is_empty() {
            "none".into()
        } else {
            kinds.join(", ")
        }
    ));
    let cpu_solve = cpu_seconds();
    let cpu_start = std::sync::Mutex::new(cpu_solve);
    fn lock<T>(m: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
        m.lock().unwrap_or_else(|e| e.into_inner())
    }
    // Time and CPU seconds per stage, summed over the passes that run it
    // (an exact attempt over the memory limit, the inner and the outer
    // approximation), as the solution's timings sum them.
    let spent = std::sync::Mutex::new(std::collections::HashMap::<&str, (f64, f64)>::new());
    let hook = |p: Progress| match p {
        Progress::Started { stage, work, .. } => {
            *lock(&cpu_start) = cpu_seconds();
            say(format!("stage {}", key(stage)));
            // The sizes, known before the stages that take long.
            if let (Stage::Graph, Some(edges)) = (stage, work) {
                say(format!("edges {edges}"));
            }
            if let (Stage::CageSets, Some(nodes)) = (stage, work) {
                say(format!("nodes {nodes}"));
            }
        }
        Progress::Running { .. } => {}
        Progress::Finished {
            stage,
            elapsed,
            count,
            ..
        } => {
            let mut spent = lock(&spent);
            let (time, cpu) = spent.entry(key(stage)).or_default();
            *time += elapsed.as_secs_f64();
            *cpu += cpu_seconds() - *lock(&cpu_start);
            say(format!("time {} {time}", key(stage)));
            say(format!("cpu {} {cpu}", key(stage)));
            if let (Stage::Decompose, Some(c)) = (stage, count) {
                say(format!("cells {c}"));
                say(format!("nodes {}", c * (c + 1) / 2));
            }
        }
    };
    let s = solve_spatial_with_progress(&object, 0.0, &Default::default(), &hook)
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    say(format!("cpu total {}", cpu_seconds() - cpu_solve));
    say(format!("time total {}", s.timings.total().as_secs_f64()));
    let space = s.map.space();
    match &s.over_memory {
        Some(e) => {
            say(format!("estimate_gb {:.2}", e.bytes / 1e9));
            let k = s.simplification.as_ref().map_or(0, |x| x.budget);
            say(format!("answer simplified, K = {k}"));
        }
        None => {
            let e = MemoryEstimate::of(space, 0.0);
            say(format!("estimate_gb {:.2}", e.bytes / 1e9));
            say("answer exact".into());
        }
    }
    say(format!("cells {}", space.cell_count()));
    say(format!("portals {}", space.portals().len()));
    say(format!("nodes {}", s.map.graph().node_count()));
    say(format!("edges {}", s.map.graph().edge_count()));
    say(format!("cage_sets {}", s.map.cage_sets().len()));
    say(format!(
        "stretching_sets {}",
        s.stretch.stretching_sets().len()
    ));
    say(format!("components {}", space.stats().components));
    say("stage done".into());
}

fn key(s: Stage) -> &'static str {
    match s {
        Stage::Simplify => "simplify",
        Stage::Grow => "grow",
        Stage::Decompose => "decompose",
        Stage::Graph => "preprocess",
        Stage::Search => "search",
        Stage::CageSets => "cage_sets",
        Stage::Stretch => "stretch",
    }
}

/// What the parent learnt of one child.
#[derive(Default)]
struct Run {
    values: std::collections::HashMap<String, String>,
    stage: String,
    peak_mb: f64,
    outcome: Option<String>,
}

impl Run {
    fn get(&self, k: &str) -> String {
        self.values.get(k).cloned().unwrap_or_else(|| "–".into())
    }

    fn secs(&self, k: &str) -> String {
        self.seconds("time", k)
    }

    fn seconds(&self, kind: &str, k: &str) -> String {
        self.values
            .get(&format!("{kind} {k}"))
            .and_then(|v| v.parse::<f64>().ok())
            .map_or("–".into(), |t| format!("{t:.2}"))
    }
}

fn run_child(path: &Path, cap: Duration, memory_cap_mb: f64) -> Run {
    let exe = std::env::current_exe().expect("the bench knows its own path");
    let mut c = Command::new(exe)
        .arg("--child")
        .arg(path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the bench can start itself");
    let pid = c.id().to_string();
    let (tx, rx) = mpsc::channel();
    let stdout = c.stdout.take().expect("piped");
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut run = Run::default();
    let start = Instant::now();
    let record = |line: String, run: &mut Run| {
        if let Some(s) = line.strip_prefix("stage ") {
            run.stage = s.to_string();
        } else if let Some(rest) = line.strip_prefix("time ") {
            if let Some((k, v)) = rest.split_once(' ') {
                run.values.insert(format!("time {k}"), v.to_string());
            }
        } else if let Some(rest) = line.strip_prefix("cpu ") {
            if let Some((k, v)) = rest.split_once(' ') {
                run.values.insert(format!("cpu {k}"), v.to_string());
            }
        } else if let Some((k, v)) = line.split_once(' ') {
            run.values.insert(k.to_string(), v.to_string());
        }
    };
    loop {
        while let Ok(line) = rx.try_recv() {
            record(line, &mut run);
        }
        if let Some(peak) = status_mb(&pid, "VmHWM:") {
            run.peak_mb = run.peak_mb.max(peak);
        }
        match c.try_wait() {
            Ok(Some(status)) => {
                while let Ok(line) = rx.recv_timeout(Duration::from_millis(200)) {
                    record(line, &mut run);
                }
                if !status.success() || run.stage != "done" {
                    let mut err = String::new();
                    if let Some(mut e) = c.stderr.take() {
                        let _ = std::io::Read::read_to_string(&mut e, &mut err);
                    }
                    let last = err.lines().rev().find(|l| !l.trim().is_empty());
                    run.outcome = Some(format!(
                        "failed in {}: {}",
                        run.stage,
                        last.unwrap_or("no message")
                    ));
                }
                return run;
            }
            Ok(None) => {}
            Err(e) => {
                run.outcome = Some(format!("lost: {e}"));
                return run;
            }
        }
        let over = if start.elapsed() > cap {
            Some(format!("over the {} s cap", cap.as_secs()))
        } else if run.peak_mb > memory_cap_mb {
            Some(format!(
                "over the {:.0} GB memory cap",
                memory_cap_mb / 1024.0
            ))
        } else {
            None
        };
        if let Some(why) = over {
            let _ = c.kill();
            let _ = c.wait();
            while let Ok(line) = rx.try_recv() {
                record(line, &mut run);
            }
            run.outcome = Some(format!(
                "{why}, in {} after {:.0} s",
                run.stage,
                start.elapsed().as_secs_f64()
            ));
            return run;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--child") {
        child(args.get(i + 1).expect("--child takes a mesh path"));
        return;
    }
    let mut cap = Duration::from_secs(300);
    let mut memory_cap_mb = 8.0 * 1024.0;
    let mut names = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--bench" => {}
            "--cap" => {
                cap = Duration::from_secs_f64(
                    it.next()
                        .and_then(|v| v.parse().ok())
                        .expect("--cap takes seconds"),
                )
            }
            "--memory-cap" => {
                memory_cap_mb = 1024.0
                    * it.next()
                        .and_then(|v| v.parse::<f64>().ok())
                        .expect("--memory-cap takes GB")
            }
            name => names.push(name.to_string()),
        }
    }
    println!(
        "Point fingers, full solve (squeezing and stretching); cap {} s, {:.0} GB.\n",
        cap.as_secs(),
        memory_cap_mb / 1024.0
    );
    println!(
        "| mesh | triangles | repairs | estimate GB | answer | cells | portals | nodes | edges | cage sets | stretching sets | repair s | grow s | decompose s | preprocess s | search s | cage sets s | stretch s | total s | peak RSS MB |"
    );
    println!(
        "|---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut notes = Vec::new();
    let mut cpu_rows = Vec::new();
    for &(name, in_tests, what) in CORPUS {
        if !names.is_empty() && !names.iter().any(|n| name.contains(n.as_str())) {
            continue;
        }
        let path = path_of(name, in_tests);
        if !path.exists() {
            notes.push(format!(
                "{name}: missing (run scripts/fetch-meshes.sh; looked in {})",
                path.display()
            ));
            continue;
        }
        let mut run = run_child(&path, cap, memory_cap_mb);
        // Edges are portals × cells, known when the edge weights start.
        let count = |k: &str| run.values.get(k).and_then(|v| v.parse::<usize>().ok());
        if let (None, Some(e), Some(c)) = (count("portals"), count("edges"), count("cells")) {
            let estimate = MemoryEstimate::new(c, e / c.max(1), 0.0);
            run.values
                .insert("portals".into(), (e / c.max(1)).to_string());
            run.values
                .entry("estimate_gb".into())
                .or_insert_with(|| format!("{:.2}", estimate.bytes / 1e9));
        }
        let total = match &run.outcome {
            Some(why) => {
                notes.push(format!("{name}: {why}"));
                if why.starts_with("over") {
                    format!("> {}", cap.as_secs())
                } else {
                    "failed".into()
                }
            }
            None => run.secs("total"),
        };
        println!(
            "| {name} ({what}) | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} |",
            run.get("triangles"),
            run.get("repairs"),
            run.get("estimate_gb"),
            run.get("answer"),
            run.get("cells"),
            run.get("portals"),
            run.get("nodes"),
            run.get("edges"),
            run.get("cage_sets"),
            run.get("stretching_sets"),
            run.secs("repair"),
            run.secs("grow"),
            run.secs("decompose"),
            run.secs("preprocess"),
            run.secs("search"),
            run.secs("cage_sets"),
            run.secs("stretch"),
            total,
            run.peak_mb,
        );
        let cpu = |k: &str| run.seconds("cpu", k);
        cpu_rows.push(format!(
            "| {name} | {} | {} | {} | {} | {} | {} |",
            cpu("decompose"),
            cpu("preprocess"),
            cpu("search"),
            cpu("cage_sets"),
            cpu("stretch"),
            cpu("total"),
        ));
    }
    println!(
        "\nCPU seconds (both threads), less sensitive than wall time to other load on the machine:\n"
    );
    println!("| mesh | decompose | preprocess | search | cage sets | stretch | total |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for r in cpu_rows {
        println!("{r}");
    }
    if !notes.is_empty() {
        println!();
        for n in notes {
            println!("- {n}");
        }
    }
}
