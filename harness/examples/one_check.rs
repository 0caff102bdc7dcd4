//! Run one check at one level and print its results: `cargo run --release -p icepic-harness
//! --example one_check -- stress_ratio quick`.
use icepic_harness::check::render_summary;
use icepic_harness::check::runner::Level;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let level = match args.get(1).map(String::as_str) {
        Some("test") => Level::Test,
        Some("standard") => Level::Standard,
        Some("full") => Level::Full,
        _ => Level::Quick,
    };
    let clock = std::time::Instant::now();
    let name = args.first().map(String::as_str).unwrap_or("");
    let check = icepic_harness::check::suite::CHECKS.iter().find(|c| c.name == name).expect("a check name");
    let results = (check.run)(level);
    for r in &results {
        println!("{} [{}] {}\n{}", r.id, r.verdict.label(), r.notes.join("; "), r.evidence.render());
        if !r.metrics.is_empty() {
            println!("  metrics {:?}", r.metrics);
        }
    }
    print!("{}", render_summary(&results));
    eprintln!("wall {:.1} s", clock.elapsed().as_secs_f64());
}
