//! Wall time of the RV-1 study, three times in a row, without file output. Run from the repository root:
//! `cargo run --release -p clusterflex --example study_timing`.

fn main() {
    let text = std::fs::read_to_string("examples/rv1.toml").expect("run from the repository root");
    let vehicle = clusterflex::model::parse_vehicle(&text, "rv1.toml").expect("RV-1 is valid");
    for _ in 0..3 {
        let start = std::time::Instant::now();
        clusterflex::study::run_study(&vehicle, &|_, _| {}).expect("the study runs");
        println!("study {:?}", start.elapsed());
    }
}
