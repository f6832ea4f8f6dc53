//! Wall-clock and CPU seconds of `uavsim bound` on paper.toml for all three schemes: the
//! certified bounds with the default search (`uavsim::bound::default_options`), the planning
//! with the mission's method included, as the command runs it. Target: within 60 s on 2 cores.
//!
//! `cargo bench --no-default-features --bench bound`

use std::time::Instant;
use uavsim::bound::default_options;
use uavsim::bound::report::bound_plans;
use uavsim::mission::Mission;
use uavsim::plan::plan_schemes;
use uavsim::Scheme;

/// CPU seconds of this process (user + system), from /proc/self/stat; `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit(')').next()?.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // The kernel's USER_HZ is 100 on every Linux this runs on.
    Some(ticks / 100.0)
}

fn main() {
    let m = Mission::paper();
    let (wall, cpu) = (Instant::now(), cpu_seconds());
    let plans = plan_schemes(&m, Scheme::all(), m.planner.method).expect("paper.toml plans");
    let report = bound_plans(&m, &plans, &default_options());
    let seconds = wall.elapsed().as_secs_f64();
    print!("{}", report.to_text());
    let cpu = cpu.zip(cpu_seconds()).map(|(a, b)| b - a);
    println!(
        "uavsim bound, paper.toml, all schemes: {seconds:.1} s wall, {} CPU on {} threads (target: 60 s on 2 cores)",
        cpu.map_or("(unknown)".into(), |c| format!("{c:.1} s")),
        rayon::current_num_threads()
    );
}
