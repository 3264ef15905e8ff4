//! `prefsched import jsp|taillard`: job-shop benchmark files become instances that solve to
//! their known optima on every backend, the portfolio included; bad files are bad input
//! (exit 2) naming the line, with nothing written.

mod common;

use common::{assert_bad_input, run, text};
use prefsched_model::{check, load_problem, Schedule};
use prefsched_testkit::{data, read_json};

fn import(file: &str, dir: &std::path::Path) -> std::path::PathBuf {
    let out = dir.join(format!("{file}.json"));
    let src = data(&format!("jobshop/{file}.txt"));
    let r = run(&[
        "import",
        "jsp",
        src.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert!(text(&r.stderr).contains("wrote"), "{}", text(&r.stderr));
    out
}

#[test]
fn imported_shops_solve_to_their_known_optima() {
    let optima = read_json("jobshop/optima.json");
    let dir = tempfile::tempdir().unwrap();
    // The small ones: proven in well under a second by every backend.
    for name in ["ft06", "la01", "la05"] {
        let file = import(name, dir.path());
        let problem = load_problem(&file).unwrap();
        let optimum = optima[name]["optimum"].as_i64().unwrap();
        for backend in ["cpsat", "pumpkin", "portfolio", "auto"] {
            let json = dir.path().join(format!("{name}-{backend}.out.json"));
            let r = run(&[
                "solve",
                file.to_str().unwrap(),
                "--backend",
                backend,
                "--workers",
                "2",
                "--time-limit",
                "60",
                "--json",
                json.to_str().unwrap(),
            ]);
            assert!(r.status.success(), "{name} {backend}: {}", text(&r.stderr));
            let doc: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
            assert_eq!(doc["status"], "optimal", "{name} {backend}");
            let s: Schedule = serde_json::from_value(doc).unwrap();
            assert_eq!(s.makespan, optimum, "{name} {backend}");
            assert!(check(&problem, &s, None).is_empty());
        }
    }
}

#[test]
fn taillard_and_stdout() {
    let src = data("jobshop/ta01.txt");
    let a = run(&[
        "import",
        "taillard",
        src.to_str().unwrap(),
        "--name",
        "ta01",
    ]);
    let b = run(&["import", "jsp", src.to_str().unwrap(), "--name", "ta01"]);
    assert!(a.status.success(), "{}", text(&a.stderr));
    assert_eq!(a.stdout, b.stdout, "auto-detects Taillard's format");
    let doc: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(doc["name"], "ta01");
    assert_eq!(doc["tasks"].as_array().unwrap().len(), 225);
    assert_eq!(doc["agents"].as_array().unwrap().len(), 15);
    assert_eq!(doc["tasks"][0]["features"]["job"], 0);
    // Read as OR-Library, a Taillard file is refused, naming the line.
    assert_bad_input(
        &["import", "jsp", src.to_str().unwrap(), "--format", "orlib"],
        &["ta01.txt:1:"],
    );
}

#[test]
fn bad_job_shop_files_are_bad_input_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.txt");
    std::fs::write(&bad, "2 2\n0 3 1 4\n1 2 0\n").unwrap();
    let out = dir.path().join("out.json");
    assert_bad_input(
        &[
            "import",
            "jsp",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &["bad.txt:3:", "this job line has 3 numbers, expected 4"],
    );
    assert!(!out.exists());
    assert_bad_input(
        &["import", "jsp", "/nonexistent/shop.txt"],
        &["/nonexistent/shop.txt"],
    );
    assert_bad_input(
        &["import", "jsp", bad.to_str().unwrap(), "--format", "excel"],
        &["excel"],
    );
    let good = dir.path().join("good.txt");
    std::fs::write(&good, "2 2\n0 3 1 4\n1 2 0 5\n").unwrap();
    assert_bad_input(
        &[
            "import",
            "jsp",
            good.to_str().unwrap(),
            "--name",
            " ",
            "--out",
            out.to_str().unwrap(),
        ],
        &["--name must not be empty"],
    );
    assert!(!out.exists());
}
