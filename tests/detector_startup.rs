//! The detector at start-up, sensor noise on, fault-free: detector noise seeds whose first
//! LVDT samples lie ≈ 3σ off (69, 171 238, 2 595 394 228) raise no alarm in the first 10 s,
//! passive and with the excitation (the auto-zero's gate, docs/design/detector.md §2).

#[path = "common/closed_loop.rs"]
mod closed_loop;

use hydropitch::model::sim::Wind;

#[test]
fn seeds_with_outlying_first_lvdt_samples_give_no_start_up_alarm() {
    for seed in [69_u64, 171_238, 2_595_394_228] {
        for excited in [false, true] {
            let json = format!(
                r#"{{"detector": {{"seed": {seed}, "excitation": {{"enabled": {excited}}}}}}}"#
            );
            let r = closed_loop::run(&json, &Wind::Steady(17.0), 10.0, "startup-test");
            let mut max = 0.0_f64;
            for row in &r.rows {
                for (b, d) in row.detector.unwrap().iter().enumerate() {
                    assert_eq!(
                        d.alarm,
                        0,
                        "seed {seed}, excitation {excited}: blade {} alarmed at {} s",
                        b + 1,
                        row.time_s
                    );
                    max = max.max(d.stat_fraction);
                }
            }
            println!(
                "seed {seed}, excitation {excited}: largest statistic {max:.3} of the threshold"
            );
        }
    }
}
