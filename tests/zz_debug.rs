use cagecheck::scenario::Scenario;
use cagecheck::sim::plan::Selection;
use cagecheck::sim::Mode;
use cagecheck::validation;
#[test]
fn debug_guided() {
    let name = std::env::var("SC").unwrap_or("i-beam".into());
    let path = format!("scenarios/{name}.toml");
    let s = Scenario::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let object = s.object(|p| std::fs::read(std::path::Path::new("scenarios").join(p)).map_err(|e| e.to_string())).unwrap();
    let mut settings = s.validation_settings();
    settings.trials.modes = vec![Mode::Guided];
    settings.trials.uniform = 0;
    settings.trials.per_placement = 1;
    settings.trials.sweep_sets = 1;
    settings.trials.record = Selection::All;
    settings.trials.record_every = 24;
    let run = validation::run(&name, &object, &settings, &|_| {}).unwrap();
    let (_, traces) = run.recorded.unwrap();
    for t in &traces {
        let d = t.critical_distance.unwrap_or(f64::NAN);
        println!("trial {} d/δ* {:.3} {:?}", t.trial, t.separation / d, t.outcome);
        if (t.separation / d - 1.1).abs() < 0.08 {
            for f in &t.frames {
                let [a, b] = f.fingers_local;
                let sep = ((a[0]-b[0]).powi(2)+(a[1]-b[1]).powi(2)+(a[2]-b[2]).powi(2)).sqrt();
                println!("  t {:.2} obj ({:.3},{:.3},{:.3}) q {:.3} a ({:.3},{:.3},{:.3}) b ({:.3},{:.3},{:.3}) sep {:.3} push ({:.2},{:.2},{:.2}) contacts {}", f.time, f.object.0[0], f.object.0[1], f.object.0[2], f.object.1[2], a[0],a[1],a[2],b[0],b[1],b[2], sep, f.push[0], f.push[1], f.push[2], f.contacts.len());
            }
        }
    }
}
