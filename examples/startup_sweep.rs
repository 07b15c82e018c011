//! Fault-free start-ups of the closed loop on the built-in rotor, each with its own detector
//! noise seed (`detector.seed`): counts the runs in which any blade alarmed and reports the
//! largest detector statistic as a fraction of its threshold (`Stat<b>` over all calls).
//!
//! cargo run --release --example startup_sweep -- [--start-ups N] [--first-seed S]
//!     [--duration-s T] [--wind-mps V] [--excitation]
//!
//! Defaults: 10 000 start-ups, seeds 1 …, 10 s each (the auto-zero's running-mean phase),
//! steady 17 m/s, passive detector. Prints the seeds that alarmed.

use std::path::Path;

use hydropitch::config::Config;
use hydropitch::model::sim::Wind;
use hydropitch::tools::harness::simulate::{simulate, SimSpec};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |k: &str, d: f64| -> f64 {
        args.iter()
            .position(|a| a == k)
            .map(|i| {
                args.get(i + 1)
                    .and_then(|v| v.parse().ok())
                    .unwrap_or_else(|| panic!("{k} needs a number"))
            })
            .unwrap_or(d)
    };
    let n = value("--start-ups", 10_000.0) as u64;
    let first = value("--first-seed", 1.0) as u64;
    let duration_s = value("--duration-s", 10.0);
    let wind_mps = value("--wind-mps", 17.0);
    let excited = args.iter().any(|a| a == "--excitation");
    let wind = Wind::Steady(wind_mps);
    let t0 = std::time::Instant::now();
    let (mut alarmed, mut max_frac, mut max_seed) = (Vec::new(), 0.0_f64, first);
    for seed in first..first + n {
        let json = format!(
            r#"{{"detector": {{"seed": {seed}, "excitation": {{"enabled": {excited}}}}}}}"#
        );
        let mut c = Config::from_json(&json, Path::new("t.json")).unwrap();
        c.log.enabled = false;
        let r = simulate(
            c.resolve(Path::new("t.json")).unwrap(),
            &SimSpec {
                wind: &wind,
                duration_s,
                outname: "startup-sweep",
                config_file: Path::new("t.json"),
                floating: None,
            },
            &mut |_| {},
        )
        .unwrap();
        let mut first_alarm = None;
        for row in &r.rows {
            for (b, d) in row.detector.unwrap().iter().enumerate() {
                if d.alarm == 0 && d.stat_fraction > max_frac {
                    max_frac = d.stat_fraction;
                    max_seed = seed;
                }
                if d.alarm != 0 && first_alarm.is_none() {
                    first_alarm = Some((b + 1, row.time_s));
                }
            }
        }
        if let Some((b, t)) = first_alarm {
            println!("seed {seed}: blade {b} alarmed at {t:.4} s");
            alarmed.push(seed);
        }
    }
    println!(
        "{n} start-ups (seeds {first}..{}), {duration_s} s each, steady {wind_mps} m/s, excitation {}: {} false alarms; largest statistic {max_frac:.3} of the threshold (seed {max_seed}); {:.1} s wall",
        first + n - 1,
        if excited { "continuous" } else { "off" },
        alarmed.len(),
        t0.elapsed().as_secs_f64()
    );
}
